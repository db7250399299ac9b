// libFuzzer harness: hand.yaml through HandModel::load, next to real descriptions (the Barrett URDF with
// its meshes, the human hand's URDF), so that well-formed inputs go on to load a tree and build geometry.
#include "eigengrasp/hand/hand_model.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = eigengrasp::fuzz::workDir() / "hand";
    fs::create_directories(d);
    fs::copy(eigengrasp::fuzz::datasets() / "hands/barrett", d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    fs::copy_file(eigengrasp::fuzz::datasets() / "hands/human20/human20.urdf", d / "human20.urdf", fs::copy_options::overwrite_existing);
    return d;
  }();
  const auto path = eigengrasp::fuzz::inputFile(data, size, "hand.yaml", dir);
  eigengrasp::fuzz::read([&] { eigengrasp::HandModel::load(path); });
  return 0;
}
