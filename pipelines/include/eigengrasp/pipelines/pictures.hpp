#pragma once
/// \file pictures.hpp
/// Pictures a person would rather look at than read: a grasp in four views.
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/hand/auto_grasp.hpp"

namespace eigengrasp {

/// Renders the hand (visual meshes) in `state` on the object, contacts as red dots, four views to a PNG.
void renderGrasp(const HandModel& hand, const HandState& state, std::shared_ptr<const Mesh> object, const std::vector<GraspContact>& contacts,
                 const std::string& path, int tile_size);

}  // namespace eigengrasp
