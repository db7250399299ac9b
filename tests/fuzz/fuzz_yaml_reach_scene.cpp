// libFuzzer harness: reach scenes through ReachScene::load (the arm and hand by name from the shipped
// datasets, boxes and meshes), and then the collision world built from it.
#include "fuzz_support.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = eigengrasp::fuzz::inputFile(data, size, "scene.yaml");
  eigengrasp::fuzz::read([&] { eigengrasp::ReachScene::load(path, "panda_gripper").world(); });
  return 0;
}
