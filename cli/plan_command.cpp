#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <numbers>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp::cli {
using nlohmann::json;

namespace {

// "name=value:confidence"
PlannerTarget parseTarget(const std::string& text) {
  const auto eq = text.find('='), colon = text.rfind(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw Error(ErrorCode::InvalidArgument, "--target", "'" + text + "' is not name=value:confidence");
  return {text.substr(0, eq), parseNumber(text.substr(eq + 1, colon - eq - 1), "--target " + text),
          parseNumber(text.substr(colon + 1), "--target " + text)};
}

// A recorded posture {joint: rad} (and optionally wrist: {x, y, z, theta, phi, roll}) projected onto the
// eigengrasps, as the paper feeds recorded grasps to the planner.
std::vector<PlannerTarget> postureTargetsChecked(const HandModel& hand, const std::string& path, double confidence);
std::vector<PlannerTarget> postureTargets(const HandModel& hand, const std::string& path, double confidence) {
  return internal::guarded(path, [&] { return postureTargetsChecked(hand, path, confidence); });
}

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


int planCommand(const PlanArgs& args) {
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  const auto object = std::make_shared<const Mesh>(loadMesh(resolveObjectFile(args.object)).mesh);
  PlannerOptions options;
  options.threads = args.threads;
  options.chains = args.chains;
  options.seed = args.seed;
  options.max_grasps = args.max_grasps;
  options.energy = energyTypeFromString(args.energy);
  options.annealing = AnnealingParams::named(args.params);
  for (const auto& p : args.param) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw Error(ErrorCode::InvalidArgument, "--param", "'" + p + "' is not NAME=VALUE");
    options.annealing.set(p.substr(0, eq), parseNumber(p.substr(eq + 1), "--param " + p));
  }
  const double budget = parseBudget(args.budget);
  std::vector<PlannerTarget> targets;
  if (!args.target_posture.empty()) {
    if (!(args.confidence >= 0.0 && args.confidence <= 1.0))
      throw Error(ErrorCode::InvalidArgument, "--confidence", "σ must be in [0, 1]");
    targets = postureTargets(hand, args.target_posture, args.confidence);
  }
  for (const auto& t : args.targets) targets.push_back(parseTarget(t));

  const GraspPlanner planner(hand, object, options);
  std::mutex print;
  if (args.max_steps < 0) throw Error(ErrorCode::InvalidArgument, "--max-steps", "must be ≥ 0 (0: no step limit)");
  TerminationCondition stop = TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(args.max_grasps);
  if (args.max_steps > 0) stop = stop || TerminationCondition::stepLimit(args.max_steps);
  const PlanResult result = planner.plan(
      targets, stop,
      [&](const PlannedGrasp& g) {
        std::lock_guard<std::mutex> lock(print);
        if (std::isfinite(g.intent.orientation) || std::isfinite(g.intent.position))
          std::printf("grasp %zu contacts  eps %.4f  volume %.3g  at %.1f ms (chain %d)  from the intent: %.1f° %.1f mm\n", g.contacts.size(),
                      g.quality.epsilon, g.quality.volume, 1e3 * g.time_found, g.chain, g.intent.orientation * 180.0 / std::numbers::pi,
                      1e3 * g.intent.position);
        else
          std::printf("grasp %zu contacts  eps %.4f  volume %.3g  at %.1f ms (chain %d)\n", g.contacts.size(), g.quality.epsilon,
                      g.quality.volume, 1e3 * g.time_found, g.chain);
        std::fflush(stdout);
      });
  std::printf("%s: %s; %ld steps (%.0f steps/s), %ld moves, %ld pre-grasps tried (%ld started in collision, %ld not closed), %.2f s\n",
              toString(result.status), result.reason.c_str(), result.steps, result.steps / std::max(result.seconds, 1e-9),
              result.legal_steps, result.candidates, result.candidates_colliding, result.candidates_open, result.seconds);

  saveGrasps(args.out, hand, planner.searchSpace(), result, {hand.name(), args.object, targets});
  std::printf("wrote %s\n", args.out.c_str());

  if (!args.render.empty() && !result.grasps.empty()) {
    const PlannedGrasp& best = result.grasps.front();
    HandState state(hand);
    state.setPosture(best.posture);
    state.setPalmPose(best.T_object_palm);
    renderGrasp(hand, state, object, best.contacts, args.render, 320);
    std::printf("wrote %s (the best grasp, eps %.4f)\n", args.render.c_str(), best.quality.epsilon);
  }
  return result.status == PlanStatus::Found ? 0 : 1;
}

}  // namespace eigengrasp::cli
