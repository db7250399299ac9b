// eigengrasp reach: planned grasps (object frame) → the first reachable ones, with a joint trajectory.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"

namespace eigengrasp::cli {

int reachCommand(const ReachArgs& a) {
  const std::string hand_hint = plannedGraspsHand(a.grasps);
  ReachOptions o;
  o.planner = a.planner;
  o.plan_time = a.plan_time;
  o.standoff = a.standoff;
  o.resolution = a.resolution;
  o.time_parameterize = !a.no_timing;
  o.seed = static_cast<unsigned>(a.seed);
  o.ik.seed = static_cast<unsigned>(a.seed);
  validateReachOptions(o, "reach options");  // bad input before any file is read
  const ReachScene scene = ReachScene::load(a.scene, hand_hint);
  const ArmModel& arm = *scene.arm;
  const PlannedGrasps planned = loadPlannedGrasps(a.grasps, arm.hand());
  if (planned.T_object_palm.empty()) throw Error(ErrorCode::InvalidArgument, a.grasps, "the file holds no grasp");
  const CollisionWorld world = scene.world();
  const int target = world.objectIndex(scene.target);
  const std::vector<ReachGoal> goals = reachGoals(scene, planned);
  std::fprintf(stderr, "reach: %zu grasps of %s for %s on %s, target %s\n", goals.size(), arm.hand().name().c_str(),
               planned.object.c_str(), arm.name().c_str(), scene.target.c_str());
  // IK ends on its restarts (50), not the clock: the same grasps are reached on a slow machine; only
  // --budget bounds the ranking by time.
  const Ranking ranking =
      rankByReachability(world, scene.start, goals, target, a.count, o, TerminationCondition::timeBudget(a.budget));

  nlohmann::ordered_json out;
  out["format"] = "eigengrasp.reach/1";
  out["frame"] = "arm base (metres, radians, seconds)";
  out["arm"] = arm.name();
  out["hand"] = arm.hand().name();
  out["object"] = planned.object;
  out["target"] = scene.target;
  out["joint_names"] = dofNames(arm);
  out["start"] = vec(scene.start);
  out["status"] = ranking.reachable.empty() ? "no_reachable_grasp" : "reached";
  out["untried"] = ranking.untried;  // grasps left when --budget ran out
  out["tried"] = nlohmann::ordered_json::array();
  std::vector<std::pair<int, const ReachResult*>> all;
  for (const auto& g : ranking.reachable) all.emplace_back(g.index, &g.result);
  for (const auto& g : ranking.failed) all.emplace_back(g.index, &g.result);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [i, r] : all)
    out["tried"].push_back({{"grasp", i},
                            {"epsilon", planned.epsilon[static_cast<std::size_t>(i)]},
                            {"status", toString(r->status)},
                            {"reason", r->reason},
                            {"seconds", r->seconds},
                            {"ik_seconds", r->ik_seconds},
                            {"plan_seconds", r->plan_seconds}});
  out["reachable"] = nlohmann::ordered_json::array();
  KinematicData d = arm.tree().makeData();
  for (const auto& g : ranking.reachable) {
    nlohmann::ordered_json t;
    t["grasp"] = g.index;
    t["epsilon"] = planned.epsilon[static_cast<std::size_t>(g.index)];
    t["duration_s"] = g.result.trajectory.back().t;
    t["pre_grasp"] = {{"q", vec(g.result.q_pre_grasp)},
                      {"T_base_palm", poseJson(arm.T_base_palm(g.result.q_pre_grasp, d))}};
    t["grasp_pose"] = {{"q", vec(g.result.q_grasp)}, {"T_base_palm", poseJson(arm.T_base_palm(g.result.q_grasp, d))}};
    t["trajectory"] = trajectoryValue(arm, g.result);
    out["reachable"].push_back(std::move(t));
  }
  writeJsonFile(out, a.out);
  if (ranking.reachable.empty()) {
    std::fprintf(stderr, "reach: no reachable grasp among %zu tried", ranking.failed.size());
    if (ranking.untried > 0)
      std::fprintf(stderr, " (%d left untried: the %.1f s budget ran out)", ranking.untried, a.budget);
    if (!ranking.failed.empty())
      std::fprintf(stderr, "; the best: %s (%s)", toString(ranking.failed.front().result.status),
                   ranking.failed.front().result.reason.c_str());
    std::fprintf(stderr, "\n");
    return 1;
  }
  const auto& best = ranking.reachable.front();
  std::printf("reached grasp %d (ε %.3f) after %zu tried: %zu waypoints, %.2f s of motion, planned in %.1f ms\n",
              best.index, planned.epsilon[static_cast<std::size_t>(best.index)], all.size(),
              best.result.trajectory.size(), best.result.trajectory.back().t, 1e3 * best.result.seconds);
  if (!a.render.empty()) {
    renderReachPicture(scene, best.result.q_pre_grasp, best.result.q_grasp, a.render, a.size);
    std::printf("wrote %s\n", a.render.c_str());
  }
  return 0;
}

}  // namespace eigengrasp::cli
