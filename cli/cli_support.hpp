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
#include "eigengrasp/pipelines/pictures.hpp"
#include "support.hpp"

namespace eigengrasp::cli {
using namespace ::eigengrasp::io;  // the pipelines' writers' helpers

/// Writes `j` (indented) to `path`, unless empty, and says so; throws InvalidArgument if it cannot.
void writeJsonFile(const nlohmann::ordered_json& j, const std::string& path);
/// T_world_camera from "--camera-pose x,y,z,qw,qx,qy,qz" (7 numbers; the quaternion is normalised).
Transform cameraPoseFrom(const std::vector<double>& v);
/// Adds "T_world_object" to every object of `out["objects"]` and names the world frame, if `pose` is given.
void addWorldPoses(nlohmann::ordered_json& out, const std::vector<double>& pose);


/// A number from the command line; throws InvalidArgument naming `what` if it is not one, or not finite.
double parseNumber(const std::string& text, const std::string& what);
/// A time budget: "1s", "250ms", "2.5" (seconds), in (0, 86400] s.
double parseBudget(std::string text);



}  // namespace eigengrasp::cli
