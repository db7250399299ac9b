#pragma once
// Pieces the CLI's commands share: JSON of vectors and the picture of a grasp.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp::cli {

/// Writes a text file; throws InvalidArgument if it cannot.
void writeFile(const std::filesystem::path& p, const std::string& text);
/// Runs gnuplot on a script; throws Internal if it fails.
void runGnuplot(const std::filesystem::path& script);
/// A progress line on stderr: done/total, what, elapsed and ETA.
struct Progress {
  int total;
  int done = 0;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  void tick(const std::string& what);
};

nlohmann::json vec(const Eigen::VectorXd& v);
nlohmann::json vec(const Vec3& v);
/// Writes `j` (indented) to `path`, unless empty, and says so; throws InvalidArgument if it cannot.
void writeJsonFile(const nlohmann::ordered_json& j, const std::string& path);
/// T_world_camera from "--camera-pose x,y,z,qw,qx,qy,qz" (7 numbers; the quaternion is normalised).
Transform cameraPoseFrom(const std::vector<double>& v);
/// Adds "T_world_object" to every object of `out["objects"]` and names the world frame, if `pose` is given.
void addWorldPoses(nlohmann::ordered_json& out, const std::vector<double>& pose);
/// {"translation": [x, y, z], "quaternion_wxyz": [w, x, y, z]}, metres.
nlohmann::ordered_json poseJson(const Transform& T);

/// A grasp's search variables and its distance to the targets, as the grasps JSON and the on-line events
/// write them: `variables` {name: value}, `target_distance` {name: |value − target| / range} for the
/// targeted ones, `intent_distance` {answers, worst[, orientation_rad][, position_m]} (docs/FORMATS.md).
template <class Json>
void writeIntent(Json& j, const GraspSearchSpace& space, const PlannedGrasp& g) {
  j["variables"] = Json::object();
  j["target_distance"] = Json::object();
  for (std::size_t i = 0; i < g.values.size(); ++i) {
    const std::string& name = space.variables()[i].name;
    j["variables"][name] = g.values[i];
    if (!std::isnan(g.intent.variable[i])) j["target_distance"][name] = g.intent.variable[i];
  }
  j["intent_distance"] = {{"answers", g.intent.answers}, {"worst", g.intent.worst}};
  if (std::isfinite(g.intent.orientation)) j["intent_distance"]["orientation_rad"] = g.intent.orientation;
  if (std::isfinite(g.intent.position)) j["intent_distance"]["position_m"] = g.intent.position;
}

/// A number from the command line; throws InvalidArgument naming `what` if it is not one, or not finite.
double parseNumber(const std::string& text, const std::string& what);
/// A time budget: "1s", "250ms", "2.5" (seconds), in (0, 86400] s.
double parseBudget(std::string text);

/// One planned grasp as in `eigengrasp plan --out` (docs/FORMATS.md, planned grasps).
nlohmann::json graspJson(const HandModel& hand, const GraspSearchSpace& space, const PlannedGrasp& g);

/// Renders the hand (visual meshes) in `state` on the object, contacts as red dots, four views to a PNG.
void renderGrasp(const HandModel& hand, const HandState& state, std::shared_ptr<const Mesh> object,
                 const std::vector<GraspContact>& contacts, const std::string& path, int tile_size);

}  // namespace eigengrasp::cli
