#pragma once
/// \file run_scene.hpp
/// The run scene (docs/FORMATS.md): every value read and checked before anything runs. Reading it loads
/// no camera, image, cloud or arm (those are the load stage's); only a mesh table is read with it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/perception/apriltag.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"
#include "reach_scene.hpp"

namespace eigengrasp::cli {

struct RunScene {
  std::filesystem::path file;   ///< the scene file; relative paths are relative to its folder
  // Tags: camera, image and registry; or a point cloud and its models.
  std::filesystem::path camera, image, registry;
  std::filesystem::path cloud, models;  ///< empty when absent
  bool unknown_as_hull = true;
  Transform T_world_camera = Transform::Identity();
  TagDetectorOptions detector;
  std::string arm = "panda", hand;      ///< names or paths (relative to the scene); hand empty: the arm's
  std::optional<SceneObject> table;
  // The target: exactly one of these.
  std::string target_name;
  std::optional<int> target_tag;
  std::optional<Vec3> target_nearest;   ///< world
  std::vector<PlannerTarget> intent;
  // Planning, per round.
  double budget = 1.0;                  ///< s
  long max_steps = 0;                   ///< 0: none
  PlannerOptions planner;
  // Reach.
  ReachOptions reach;
  int count = 1, rounds = 3;
  bool prefilter = true;

  bool fromCloud() const { return !cloud.empty(); }
};

/// Reads and checks a run scene. Throws Error naming the file and the key: an unknown key (with the keys
/// allowed there), a value of the wrong type or out of its range, a missing part.
RunScene loadRunScene(const std::filesystem::path& path);

}  // namespace eigengrasp::cli
