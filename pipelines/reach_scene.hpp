#pragma once
// Reach scenes (YAML: the arm, its hand, the table and the objects, in the arm's base frame) and planned
// grasps (JSON from `eigengrasp plan`) read for `eigengrasp reach`. Formats in docs/FORMATS.md.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <memory>
#include <string>
#include <vector>

#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp::cli {

struct SceneObject {
  std::string name;
  std::shared_ptr<const Mesh> mesh;  ///< a box's mesh too (for pictures)
  bool box = false;
  Vec3 size{Vec3::Zero()};           ///< a box's full extents, m
  Transform T_base_object{Transform::Identity()};
};

/// The table as a box for the collision world, from a segmented support plane: its top face in the plane,
/// spanning the table points' extent along their principal directions (plus `margin` each side), `thickness`
/// deep below it; `T_base_cloud` takes the cloud's frame to the arm's base. Points farther than
/// `band` from the plane are ignored. Throws InvalidArgument when fewer than 3 points are on the plane.
SceneObject tableFromPlane(const Vec3& normal, double d, const std::vector<Vec3>& points, const Transform& T_base_cloud,
                           double band = 0.01, double thickness = 0.02, double margin = 0.0);

/// A YAML file; throws FileNotFound ("no such <what> file") or ParseError naming the file.
YAML::Node loadYamlFile(const std::filesystem::path& path, const std::string& what);
/// A pose: {translation: [x, y, z], rpy: [r, p, y]} or {translation, quaternion_wxyz: [w, x, y, z]}; m,
/// rad; a missing node is the identity. Throws ParseError naming the file and key.
Transform yamlPose(const YAML::Node& node, const std::string& file, const std::string& key);
/// {name, mesh: name-or-path | box: [x, y, z], pose} (mesh paths relative to `scene`'s folder).
SceneObject sceneObjectFromYaml(const YAML::Node& node, const std::filesystem::path& scene, const std::string& key);

struct ReachScene {
  std::shared_ptr<const ArmModel> arm;
  std::vector<SceneObject> objects;  ///< the table first, when there is one
  std::string target;                ///< the object being grasped
  Eigen::VectorXd start;             ///< full configuration
  CollisionWorld world() const;
  const SceneObject& targetObject() const;
};

/// `hand_hint`: the hand to mount when the scene names none (the grasps' hand). Throws Error naming the
/// file, the key and the problem.
ReachScene loadReachScene(const std::filesystem::path& path, const std::string& hand_hint = "");

/// Every DOF's name of the arm + hand tree, in configuration order (the trajectories' "joint_names").
std::vector<std::string> dofNames(const ArmModel& arm);
/// A trajectory's waypoints as JSON: [{t, segment, q}].
nlohmann::ordered_json waypointsJson(const std::vector<Waypoint>& trajectory);

/// A picture of three tiles: the arm at the pre-grasp, at the grasp, and the grasp close up (PNG).
void renderReachPicture(const ReachScene& scene, const Eigen::VectorXd& q_pre, const Eigen::VectorXd& q_grasp, const std::string& path, int size);
/// The scene with the arm at q (objects, then every link's visual shapes, collision shapes where it has none).
Scene sceneWithArm(const ReachScene& scene, const Eigen::VectorXd& q);

/// The planner's view of a table top through `point` (world) with upward normal `up`, in the frame of an
/// object at T_world_object.
SupportPlane supportPlane(const Transform& T_world_object, const Vec3& up, const Vec3& point);
/// PlannerOptions::accept for grasps of the world's object `target` (at T_world_object): the reach's
/// approach test (planApproach) from `start`; empty when it passes, else its reason.
std::function<std::string(const PlannedGrasp&)> approachTest(const CollisionWorld& world, const Eigen::VectorXd& start, const Transform& T_world_object,
                                                             int target, const ReachOptions& options);

struct PlannedGrasps {
  std::string hand, object;
  std::vector<Transform> T_object_palm;
  std::vector<Eigen::VectorXd> pre_grasp, grasp;  ///< hand postures, in the hand's posture-joint order
  std::vector<double> epsilon;
};
/// Reads `eigengrasp plan --out`. Throws for a malformed file or postures that do not fit `hand`.
PlannedGrasps loadPlannedGrasps(const std::filesystem::path& path, const HandModel& hand);
/// Only the file's "hand" field (to choose the hand before loading the arm).
std::string plannedGraspsHand(const std::filesystem::path& path);

}  // namespace eigengrasp::cli
