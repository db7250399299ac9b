// libFuzzer harness: tag registries through TagRegistry::load, beside a mesh file they may name (a.obj).
#include "eigengrasp/perception/objects.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool made = [] {
    std::ofstream(eigengrasp::fuzz::workDir() / "a.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    return true;
  }();
  (void)made;
  const auto path = eigengrasp::fuzz::inputFile(data, size, "tags.yaml");
  eigengrasp::fuzz::read([&] { eigengrasp::TagRegistry::load(path); });
  return 0;
}
