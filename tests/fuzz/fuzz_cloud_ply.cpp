// libFuzzer harness: PLY point clouds through loadPointCloud.
#include "fuzz_support.hpp"
#include "eigengrasp/perception/point_cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "input.ply");
  eigengrasp::fuzz::read([&] { eigengrasp::loadPointCloud(path); });
  return 0;
}
