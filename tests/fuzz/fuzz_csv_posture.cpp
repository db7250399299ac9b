// libFuzzer harness: recorded postures (CSV) through readPostureCsv.
#include "fuzz_support.hpp"
#include "eigengrasp/hand/posture_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "postures.csv");
  eigengrasp::fuzz::read([&] { eigengrasp::readPostureCsv(path); });
  return 0;
}
