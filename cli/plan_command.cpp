#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/dexgraspbench.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/plan_for.hpp"
#include "eigengrasp/pipelines/targets.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/simulation/convex_decomposition.hpp"
#include "eigengrasp/simulation/validate.hpp"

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

}  // namespace

int planCommand(const PlanArgs& args) {
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  PlanProfileOverrides overrides{args.closure_friction, args.min_epsilon, args.min_margin, std::nullopt};
  if (!args.plan_on.empty()) {
    overrides.plan_on = parsePlanOn(args.plan_on);
    if (!overrides.plan_on)
      throw Error(ErrorCode::InvalidArgument, "--plan-on", "'" + args.plan_on + "' is not mesh or hulls");
  }
  const PlanProfile profile = planProfile(args.for_physics ? PlanFor::Physics : PlanFor::Geometry, hand, overrides);
  std::optional<SimProtocol> validate;
  if (!args.validate.empty()) {
    validate = parseSimProtocol(args.validate);
    if (!validate)
      throw Error(ErrorCode::InvalidArgument, "--validate", "'" + args.validate + "' is not force or tabletop");
  }
  const auto mesh = std::make_shared<const Mesh>(loadMesh(resolveObjectFile(args.object)).mesh);
  // The decomposition once, for both the shape planned on and the simulation that validates.
  const PlanningObject planned_on = planningObject(mesh, profile.plan_on, validate.has_value());
  const std::shared_ptr<const Mesh>& object = planned_on.shape;
  PlannerOptions options;
  options.threads = args.threads;
  options.chains = args.chains;
  options.seed = args.seed;
  options.max_grasps = args.max_grasps;
  options.energy = energyTypeFromString(args.energy);
  applyPlanProfile(profile, options);
  if (validate) {  // only grasps that hold in MuJoCo, each tried with gentler squeezes when it drops
    SimSettings ss;
    ss.protocol = *validate;
    options.accept =
        heldInSimulation(std::make_shared<const SimulationModel>(hand, *planned_on.pieces, ss, args.object));
  }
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
  TerminationCondition stop =
      TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(args.max_grasps);
  if (args.max_steps > 0) stop = stop || TerminationCondition::stepLimit(args.max_steps);
  const PlanResult result = planner.plan(targets, stop, [&](const PlannedGrasp& g) {
    std::lock_guard<std::mutex> lock(print);
    if (std::isfinite(g.intent.orientation) || std::isfinite(g.intent.position))
      std::printf("grasp %zu contacts  eps %.4f  volume %.3g  at %.1f ms (chain %d)  from the intent: %.1f° %.1f mm\n",
                  g.contacts.size(), g.quality.epsilon, g.quality.volume, 1e3 * g.time_found, g.chain,
                  g.intent.orientation * 180.0 / std::numbers::pi, 1e3 * g.intent.position);
    else
      std::printf("grasp %zu contacts  eps %.4f  volume %.3g  at %.1f ms (chain %d)\n", g.contacts.size(),
                  g.quality.epsilon, g.quality.volume, 1e3 * g.time_found, g.chain);
    std::fflush(stdout);
  });
  std::printf(
      "%s: %s; %ld steps (%.0f steps/s), %ld moves, %ld pre-grasps tried (%ld started in collision, %ld not closed), "
      "%.2f s\n",
      toString(result.status), result.reason.c_str(), result.steps, result.steps / std::max(result.seconds, 1e-9),
      result.legal_steps, result.candidates, result.candidates_colliding, result.candidates_open, result.seconds);
  if (validate)
    std::printf("validated in MuJoCo (%s): %ld force-closure grasps did not hold and were dropped\n",
                toString(*validate), result.rejected);

  saveGrasps(args.out, hand, planner.searchSpace(), result, {hand.name(), args.object, targets});
  std::printf("wrote %s\n", args.out.c_str());
  if (!args.moveit.empty()) {
    MoveItGraspOptions mo;
    mo.frame_id = args.object;  // the object's frame
    saveMoveItGrasps(args.moveit, moveItGraspsJson(hand, result.grasps, args.object, mo));
    std::printf("wrote %s (moveit_msgs/Grasp)\n", args.moveit.c_str());
  }

  if (!args.dexgraspbench.empty()) {
    std::vector<SimGrasp> sg;
    for (const auto& g : result.grasps) sg.push_back(simGrasp(g));
    saveDexGraspBench(args.dexgraspbench, dexGraspBenchJson(hand, sg));
    std::printf("wrote %s (DexGraspBench's layout)\n", args.dexgraspbench.c_str());
  }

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
