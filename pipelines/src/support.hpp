#pragma once
// The pipelines' own helpers (not installed): files, gnuplot, progress, and the JSON pieces the file
// writers share. The CLI uses them too.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

namespace eigengrasp::io {

/// The number `text` is, all of it, when finite; none otherwise (empty, trailing characters, NaN, ±inf).
std::optional<double> finiteNumber(const std::string& text);
/// Writes a text file; throws InvalidArgument if it cannot.
void writeFile(const std::filesystem::path& p, const std::string& text);
/// Runs gnuplot on a script (paths in it absolute, or relative to the process's folder); throws if it fails.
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

/// A JSON file, parsed; throws FileNotFound ("no such <what> file") or ParseError naming it.
nlohmann::json readJson(const std::filesystem::path& path, const char* what = "grasps");
/// Throws ParseError naming the file and `path`.key for a key of `j` not in `allowed` (a typo or another format).
void requireKnownJsonKeys(const nlohmann::json& j, const std::string& file, const std::string& path,
                          std::initializer_list<std::string_view> allowed);
/// A finite number, or ParseError naming the file and the key.
double finiteJson(const nlohmann::json& v, const std::string& file, const std::string& key);

/// A reach's trajectory as `trajectoryJson` writes it, as a JSON value (for the files that embed it).
nlohmann::ordered_json trajectoryValue(const ArmModel& arm, const ReachResult& reach);
/// One planned grasp as in `eigengrasp plan --out` (docs/FORMATS.md, planned grasps).
nlohmann::json graspJson(const HandModel& hand, const GraspSearchSpace& space, const PlannedGrasp& g);
/// A grasp's squeeze block as there (recipe, force_plan, pre_grasp, posture, torques, forces_n, grip_n,
/// margin_n, clamped); null when the plan's postures do not fit the hand.
nlohmann::json squeezeJson(const HandModel& hand, const SqueezePlan& squeeze);

}  // namespace eigengrasp::io
