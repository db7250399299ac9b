#pragma once
// Pieces the CLI's commands share: JSON of vectors and the picture of a grasp.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eigengrasp/hand/auto_grasp.hpp"

namespace eigengrasp::cli {

nlohmann::json vec(const Eigen::VectorXd& v);
nlohmann::json vec(const Vec3& v);

/// Renders the hand (visual meshes) in `state` on the object, contacts as red dots, four views to a PNG.
void renderGrasp(const HandModel& hand, const HandState& state, std::shared_ptr<const Mesh> object,
                 const std::vector<GraspContact>& contacts, const std::string& path, int tile_size);

}  // namespace eigengrasp::cli
