// libFuzzer harness: a grasps file (the output of `plan --out`) through loadPlannedGrasps, for the Panda
// gripper (one posture joint) and the human hand (twenty).
#include "fuzz_support.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const eigengrasp::HandModel gripper = eigengrasp::HandModel::load(eigengrasp::fuzz::datasets() / "hands/panda_gripper/hand.yaml");
  static const eigengrasp::HandModel human = eigengrasp::HandModel::load(eigengrasp::fuzz::datasets() / "hands/human20/hand.yaml");
  const auto path = eigengrasp::fuzz::inputFile(data, size, "grasps.json");
  eigengrasp::fuzz::read([&] { eigengrasp::loadPlannedGrasps(path, gripper); });
  eigengrasp::fuzz::read([&] { eigengrasp::loadPlannedGrasps(path, human); });
  return 0;
}
