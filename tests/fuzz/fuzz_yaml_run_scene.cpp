// libFuzzer harness: run scenes through loadRunScene (every value read and checked; no other file loaded,
// but a mesh table).
#include "fuzz_support.hpp"
#include "eigengrasp/pipelines/run.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "run.yaml");
  eigengrasp::fuzz::read([&] { eigengrasp::loadRunScene(path); });
  return 0;
}
