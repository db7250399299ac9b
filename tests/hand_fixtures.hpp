#pragma once
// Shared fixtures for tests that link the hand module: the human hand and the YCB mug, loaded once.
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "test_support.hpp"

namespace eigengrasp::test {

inline const HandModel& human() {
  static const HandModel hand = HandModel::load(datasets() / "hands/human20/hand.yaml");
  return hand;
}

inline std::shared_ptr<const Mesh> mug() {
  static const auto m = std::make_shared<const Mesh>(loadMesh(datasets() / "objects/mug/mesh.obj").mesh);
  return m;
}

}  // namespace eigengrasp::test
