#include "eigengrasp/pipelines/targets.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"

namespace eigengrasp {

// A recorded posture {joint: rad} (and optionally wrist: {x, y, z, theta, phi, roll}) projected onto the
// eigengrasps, as the paper feeds recorded grasps to the planner.

namespace {
std::vector<PlannerTarget> postureTargetsChecked(const HandModel& hand, const std::string& path, double confidence) {
  const YAML::Node root = internal::loadYaml(path, "posture");
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, path, "expected a map {joint: angle} or {joints: {...}, wrist: {...}}");
  if (root["joints"]) internal::requireKnownKeys(root, path, "", {"joints", "wrist"});
  internal::requireKnownKeys(root["wrist"], path, "wrist", {"x", "y", "z", "theta", "phi", "roll"});
  const YAML::Node joints = root["joints"] ? root["joints"] : root;
  if (!joints.IsMap()) throw Error(ErrorCode::ParseError, path, "expected a map {joint: angle}");
  Eigen::VectorXd p = hand.eigengrasps().origin();
  for (const auto& kv : joints) {
    const std::string name = kv.first.Scalar();
    if (name == "wrist") continue;
    const auto& pj = hand.postureJoints();
    const auto it = std::find(pj.begin(), pj.end(), name);
    if (it == pj.end()) throw Error(ErrorCode::InvalidArgument, path, "unknown joint '" + name + "' for hand " + hand.name());
    p[it - pj.begin()] = internal::number(kv.second, path, name);
  }
  const Eigen::VectorXd a = hand.eigengrasps().project(p);
  std::vector<PlannerTarget> out;
  for (int i = 0; i < a.size(); ++i) {
    const double lo = hand.eigengrasps().amplitudeMin()[i], hi = hand.eigengrasps().amplitudeMax()[i];
    out.push_back({"a" + std::to_string(i + 1), std::clamp(a[i], lo, hi), confidence});
  }
  if (root["wrist"]) {
    if (!root["wrist"].IsMap()) throw Error(ErrorCode::ParseError, path, "wrist: expected {x, y, z, theta, phi, roll}");
    for (const auto& kv : root["wrist"])
      out.push_back({kv.first.Scalar(), internal::number(kv.second, path, "wrist." + kv.first.Scalar()), confidence});
  }
  return out;
}

}  // namespace

std::vector<PlannerTarget> postureTargets(const HandModel& hand, const std::filesystem::path& file, double confidence) {
  if (!(confidence >= 0.0 && confidence <= 1.0)) throw Error(ErrorCode::InvalidArgument, file.string(), "σ must be in [0, 1]");
  const std::string path = file.string();
  return internal::guarded(file, [&] { return postureTargetsChecked(hand, path, confidence); });
}

}  // namespace eigengrasp
