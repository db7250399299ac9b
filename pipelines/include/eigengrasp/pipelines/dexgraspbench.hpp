#pragma once
/// \file dexgraspbench.hpp
/// DexGraspBench's grasp layout in and out (docs/FORMATS.md, "DexGraspBench grasps"), so that grasps of
/// BODex, DexGraspNet or Dexonomy are evaluated here as their authors meant them, and ours there.
///
/// Each grasp is three hand configurations, `pregrasp_qpos`, `grasp_qpos` and `squeeze_qpos`: 7 root
/// values (x y z, quaternion w x y z: where the hand description's root frame stands in the world; for
/// an MJCF its world frame, for a URDF its root link), then one value per name of `joint_names`; and
/// the object, the mesh scaled by `obj_scale` and placed at `obj_pose` (x y z, w x y z; identity when
/// absent). The JSON form here holds the same fields as their NumPy dicts (eigengrasp.load_dexgraspbench_npy
/// converts those, in Python): per grasp in a "grasps" list, or batched at the top level.
#include <filesystem>
#include <string>
#include <vector>

#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/simulation/grasp_simulation.hpp"

namespace eigengrasp {

struct DexGraspBenchGrasp {
  Eigen::VectorXd pregrasp_qpos, grasp_qpos, squeeze_qpos;  ///< 7 root values, then joint_names' values
  double obj_scale = 1.0;
  Transform T_world_object{Transform::Identity()};  ///< obj_pose
};

struct DexGraspBenchGrasps {
  std::vector<std::string> joint_names;
  std::vector<DexGraspBenchGrasp> grasps;
};

/// Reads the JSON form. Throws ParseError / InvalidArgument naming the file and the key: a missing or
/// unknown key, a qpos of the wrong length, a non-finite value, a quaternion not of unit length (1e-3),
/// a scale that is not positive.
DexGraspBenchGrasps loadDexGraspBench(const std::filesystem::path& path);
DexGraspBenchGrasps parseDexGraspBench(const std::string& json_text, const std::string& where);

/// The grasps as the simulation's, for `hand` (each qpos's joints mapped onto its posture joints; a
/// mimic joint's value follows its leader's). Throws InvalidArgument naming `where` and the key: a name
/// that is no joint of the hand, a posture joint without a value, a joint the simulation holds at rest
/// set elsewhere (more than 1e-3), a root more than `max_root_distance` from the object.
std::vector<SimGrasp> dexGraspBenchSimGrasps(const DexGraspBenchGrasps& grasps, const HandModel& hand,
                                             const std::string& where, double max_root_distance = 1.0);

/// Our grasps in that layout: their pre-grasp, grasp and squeeze (each SimGrasp must carry all three:
/// simGrasp() of a planned grasp does), every moving joint of the hand's tree in order, the object at
/// the origin at scale `obj_scale`. Throws InvalidArgument for a grasp without its three postures.
std::string dexGraspBenchJson(const HandModel& hand, const std::vector<SimGrasp>& grasps, double obj_scale = 1.0);
void saveDexGraspBench(const std::filesystem::path& path, const std::string& json_text);

}  // namespace eigengrasp
