#pragma once
/// \file hand_scene.hpp
/// An object and a hand in one Embree scene, for closing, contact queries and rendering.
#include <memory>
#include <vector>

#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/hand/hand_state.hpp"

namespace eigengrasp {

struct HandScene {
  Scene scene;
  int object = -1;                 ///< body index of the object (-1 if none)
  std::vector<int> link_bodies;    ///< body index per link (-1 for links without geometry)

  /// Builds the scene: the object at T_world_object and one body per link with geometry
  /// (visual meshes if `visual`, else collision meshes).
  static HandScene build(const HandModel& hand, std::shared_ptr<const Mesh> object, const Transform& T_world_object,
                         bool visual);
  /// Moves the link bodies to the state's link poses and commits.
  void update(const HandState& state);
};

}  // namespace eigengrasp
