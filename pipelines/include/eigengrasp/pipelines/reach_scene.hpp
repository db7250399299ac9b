#pragma once
/// \file reach_scene.hpp
/// What the arm works among: one value type, `ReachScene` (the arm with its hand, the objects in the arm's
/// base frame, the target and the start), with its builders (a YAML file, localized objects, an object
/// standing on a table), and the glue between the grasp planner and the reach: the table top as the
/// planner's support plane and the reach's approach test as its accept filter, whose result travels with
/// each grasp to the reach (never computed twice). Formats in docs/FORMATS.md.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/core/gltf.hpp"
#include "eigengrasp/core/mesh.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/perception/objects.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp {

struct SceneObject {
  std::string name;
  std::shared_ptr<const Mesh> mesh;  ///< a box's mesh too (for pictures)
  bool box = false;
  Vec3 size{Vec3::Zero()};  ///< a box's full extents, m
  Transform T_base_object{Transform::Identity()};
};

/// The table as a box for the collision world, from a segmented support plane: its top face in the plane,
/// spanning the table points' extent along their principal directions (plus `margin` each side), `thickness`
/// deep below it; `T_base_cloud` takes the cloud's frame to the arm's base. Points farther than
/// `band` from the plane are ignored. Throws InvalidArgument when fewer than 3 points are on the plane.
SceneObject tableFromPlane(const Vec3& normal, double d, const std::vector<Vec3>& points, const Transform& T_base_cloud,
                           double band = 0.01, double thickness = 0.02, double margin = 0.0);

struct ReachScene {
  std::shared_ptr<const ArmModel> arm;
  std::vector<SceneObject> objects;  ///< the table first, when there is one
  std::string target;                ///< the object being grasped
  Eigen::VectorXd start;             ///< full configuration

  /// A reach scene file (YAML). `hand_hint`: the hand to mount when the scene names none (the grasps'
  /// hand). Throws Error naming the file, the key and the problem.
  static ReachScene load(const std::filesystem::path& path, const std::string& hand_hint = "");
  /// Localized objects (camera frame, each with its mesh) seen from T_world_camera, with the table when
  /// known; the arm at home. Throws InvalidArgument for an object without a mesh or an unknown target.
  static ReachScene fromLocalized(std::shared_ptr<const ArmModel> arm, const std::vector<LocalizedObject>& objects,
                                  const Transform& T_world_camera, const std::optional<SceneObject>& table,
                                  const std::string& target);
  /// One object standing with its lowest point at `place` (the table top is at place.z), turned by `yaw`
  /// about the vertical, on a box table of `table_size` whose top is centred `table_offset` from the place.
  static ReachScene objectOnTable(std::shared_ptr<const ArmModel> arm, const std::string& name,
                                  std::shared_ptr<const Mesh> mesh, const Vec3& place, double yaw = 0.0,
                                  const Vec3& table_size = Vec3(1.6, 1.2, 0.04),
                                  const Vec3& table_offset = Vec3(-0.2, 0.0, 0.0));

  CollisionWorld world() const;
  /// The scene's objects added to `robot`, a world of this scene's arm (CollisionWorld(arm), built once
  /// and copied: its trees are shared, not fitted again). Throws InvalidArgument for another arm's.
  CollisionWorld world(CollisionWorld robot) const;
  const SceneObject& targetObject() const;
  const SceneObject* table() const;  ///< the object named "table", if any
  Transform T_world_target() const { return targetObject().T_base_object; }
};

/// Every DOF's name of the arm + hand tree, in configuration order.
std::vector<std::string> dofNames(const ArmModel& arm);

/// A picture of three tiles: the arm at the pre-grasp, at the grasp, and the grasp close up (PNG).
void renderReachPicture(const ReachScene& scene, const Eigen::VectorXd& q_pre, const Eigen::VectorXd& q_grasp,
                        const std::string& path, int size);
/// The scene with the arm at q (objects, then every link's visual shapes, collision shapes where it has none).
Scene sceneWithArm(const ReachScene& scene, const Eigen::VectorXd& q);

/// The scene as glTF: the objects, the arm's links nested as its kinematic tree (each link's shapes
/// below it), posed at the reach's start, and the reach's timed trajectory as an animation sampled at
/// `fps` (and at every knot). Without a timed trajectory, the arm stands at `q`.
GltfDocument reachGltf(const ReachScene& scene, const ReachResult& reach, double fps = 30.0);
GltfDocument reachGltf(const ReachScene& scene, const Eigen::VectorXd& q);

/// The planner's view of a table top through `point` (world) with upward normal `up`, in the frame of an
/// object at T_world_object.
SupportPlane supportPlane(const Transform& T_world_object, const Vec3& up, const Vec3& point);
/// The planner's support plane of the scene's table (a box's top face) in the target's frame; none
/// without a box table.
std::optional<SupportPlane> tableSupport(const ReachScene& scene);
/// The planner's approach cone for the scene's target, in its frame: the directions within `half_angle`
/// of the line from the arm's shoulder to the target's centre of mass (ArmModel::shoulder). An arm takes
/// an object from its own side; approaching back towards the shoulder needs the wrist folded past the
/// object. Throws InvalidArgument for a half angle outside (0, π].
ApproachCone approachConeFrom(const ReachScene& scene, double half_angle);

/// PlannerOptions::accept for grasps of the scene's target: the reach's approach test (planApproach) from
/// the scene's start. A kept grasp carries the approach (PlannedGrasp::accepted, a
/// std::shared_ptr<const ReachResult>), which reachGoal passes on to the reach. The filter owns the world.
std::function<GraspVerdict(const PlannedGrasp&)> approachTest(std::shared_ptr<const CollisionWorld> world,
                                                              const ReachScene& scene, const ReachOptions& options);
/// The reach's goal for a grasp of the scene's target (with its approach, when the filter found it).
ReachGoal reachGoal(const ReachScene& scene, const PlannedGrasp& grasp);
struct PlannedGrasps;
/// The reach's goals for a grasps file's grasps of the scene's target (with their squeezes, when the file
/// gives them).
std::vector<ReachGoal> reachGoals(const ReachScene& scene, const PlannedGrasps& grasps);

}  // namespace eigengrasp
