#pragma once
/// \file grasp_io.hpp
/// Grasps and trajectories in and out (docs/FORMATS.md): the planner's grasps file
/// (eigengrasp.grasps/1), grasps as moveit_msgs/Grasp-like JSON, and a reach's trajectory with one
/// trajectory_msgs/JointTrajectory-like group for the arm and one for the hand (eigengrasp.trajectory/2).
#include <filesystem>
#include <string>
#include <vector>

#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp {

/// What a grasps file says besides its grasps.
struct GraspsHeader {
  std::string hand, object;
  std::vector<PlannerTarget> targets;
};

/// Writes `eigengrasp plan --out`'s file: the result's status and counts, the targets, every grasp.
/// Throws InvalidArgument if it cannot write.
void saveGrasps(const std::filesystem::path& path, const HandModel& hand, const GraspSearchSpace& space,
                const PlanResult& result, const GraspsHeader& header);
/// The same as text.
std::string graspsJson(const HandModel& hand, const GraspSearchSpace& space, const PlanResult& result,
                       const GraspsHeader& header);

/// A grasps file read back: per grasp the palm, the postures (posture-joint order of `hand`) and ε.
struct PlannedGrasps {
  std::string hand, object;
  std::vector<Transform> T_object_palm;
  std::vector<Eigen::VectorXd> pre_grasp, grasp;  ///< hand postures, in the hand's posture-joint order
  /// Per grasp, its physics when the file gives them (its "squeeze" block; empty otherwise): where the
  /// closing starts and the squeeze's servo targets.
  std::vector<Eigen::VectorXd> closing_start, squeeze;
  std::vector<double> epsilon;
  std::vector<std::vector<GraspContact>> contacts;  ///< per grasp (empty when the file has none)
  std::size_t size() const { return T_object_palm.size(); }
};
/// Reads a grasps file. Throws for a malformed file (an unknown key, a non-finite value, a quaternion
/// not of unit length) or postures that do not fit `hand`, naming the file and the key.
PlannedGrasps loadPlannedGrasps(const std::filesystem::path& path, const HandModel& hand);
/// Only the file's "hand" field (to choose the hand before loading the arm); empty when absent.
std::string plannedGraspsHand(const std::filesystem::path& path);

/// moveit_msgs/Grasp as JSON: where the grasp is and how to approach and leave it.
struct MoveItGraspOptions {
  std::string frame_id = "object";                      ///< grasp_pose.header.frame_id (the frame of T_frame_object)
  Transform T_frame_object{Transform::Identity()};      ///< the object in that frame
  double approach_desired = 0.10, approach_min = 0.05;  ///< m, along the hand's approach direction
  double retreat_desired = 0.10, retreat_min = 0.05;    ///< m, along retreat_direction
  Vec3 retreat_direction{0.0, 0.0, 1.0};                ///< in frame_id (up: lift the object)
  /// N; 0: the squeeze's largest planned contact force × force_allowance, or no limit (MoveIt's 0) when
  /// the squeeze planned none.
  double max_contact_force = 0.0;
  double force_allowance = 2.0;
  double stage_duration = 0.4;  ///< s: pre-grasp → grasp, and grasp → squeeze (DexGraspBench's stages)
};
/// {format, grasps: [{id, grasp_pose {header {frame_id}, pose {position, orientation}}, pre_grasp_posture
/// (JointTrajectory, one point: the approach posture), grasp_posture (JointTrajectory: the touching
/// posture at stage_duration, then the squeeze's servo targets with their efforts K·Δq at twice that),
/// pre_grasp_approach, post_grasp_retreat (GripperTranslation: direction {header, vector},
/// desired_distance, min_distance), grasp_quality (ε), max_contact_force, allowed_touch_objects}]}. The
/// pose is the palm's (the hand's frame, as MoveIt's end-effector link). Throws InvalidArgument for
/// postures that do not fit the hand or options out of range.
std::string moveItGraspsJson(const HandModel& hand, const std::vector<PlannedGrasp>& grasps, const std::string& object,
                             const MoveItGraspOptions& options = {});
void saveMoveItGrasps(const std::filesystem::path& path, const std::string& json_text);

/// A reach's trajectory file: the arm's and hand's JointTrajectory groups (positions, velocities,
/// accelerations, time_from_start), and the waypoints with their segments.
std::string trajectoryJson(const ArmModel& arm, const ReachResult& reach);
void saveTrajectory(const std::filesystem::path& path, const ArmModel& arm, const ReachResult& reach);
/// Reads a trajectory file's groups back. Throws ParseError naming the file and the key.
TimedTrajectory loadTrajectory(const std::filesystem::path& path);

}  // namespace eigengrasp
