// libFuzzer harness: evaluation datasets through loadEvalDataset (objects by name from the shipped
// datasets or by path).
#include "eigengrasp/pipelines/eval.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "dataset.yaml");
  eigengrasp::fuzz::read([&] { eigengrasp::loadEvalDataset(path); });
  return 0;
}
