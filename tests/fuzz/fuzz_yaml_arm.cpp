// libFuzzer harness: arm.yaml through ArmModel::load, next to the Panda's URDF, SRDF and meshes; the hand
// is the shipped panda_gripper (or any hand the input names).
#include "eigengrasp/reach/arm_model.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = eigengrasp::fuzz::workDir() / "arm";
    fs::create_directories(d);
    fs::copy(eigengrasp::fuzz::datasets() / "arms/panda", d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return d;
  }();
  const auto path = eigengrasp::fuzz::inputFile(data, size, "arm.yaml", dir);
  eigengrasp::fuzz::read([&] { eigengrasp::ArmModel::load(path); });
  return 0;
}
