// libFuzzer harness: one operator intent (a JSON line) through parseIntent, for the human hand.
#include "eigengrasp/core/data_paths.hpp"
#include "fuzz_support.hpp"
#include "intent_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const eigengrasp::HandModel hand = eigengrasp::HandModel::load(eigengrasp::fuzz::datasets() / "hands/human20/hand.yaml");
  const std::string line(reinterpret_cast<const char*>(data), size);
  eigengrasp::fuzz::read([&] { eigengrasp::cli::parseIntent(line, hand); });
  return 0;
}
