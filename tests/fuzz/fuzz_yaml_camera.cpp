// libFuzzer harness: OpenCV calibration files (YAML) through loadCamera.
#include "fuzz_support.hpp"
#include "eigengrasp/perception/camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "camera.yaml");
  eigengrasp::fuzz::read([&] { eigengrasp::loadCamera(path); });
  return 0;
}
