// eigengrasp reach: planned grasps (object frame) → the first reachable ones, with a joint trajectory.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/renderer.hpp"
#include "reach_scene.hpp"

namespace eigengrasp::cli {

namespace {
// The scene with the arm at q: objects, then every link's visual shapes (collision shapes where it has
// none). The target is orange, the table brown, the arm grey, the hand skin-coloured.
Scene sceneAt(const ReachScene& s, const Eigen::VectorXd& q) {
  Scene scene;
  for (const auto& o : s.objects) {
    const int b = scene.addBody(o.mesh, o.T_base_object, o.name);
    scene.setColor(b, o.name == s.target ? Vec3(0.95, 0.55, 0.15) : o.name == "table" ? Vec3(0.6, 0.45, 0.3) : Vec3(0.45, 0.6, 0.8));
  }
  const ArmModel& arm = *s.arm;
  KinematicData d = arm.tree().makeData();
  arm.tree().forwardKinematics(q, d);
  for (std::size_t l = 0; l < arm.tree().links().size(); ++l) {
    const Link& link = arm.tree().links()[l];
    const auto& shapes = link.visuals.empty() ? link.collisions : link.visuals;
    for (const Geometry& g : shapes) {
      if (!g.mesh) continue;
      const int b = scene.addBody(g.mesh, d.T_root_link[l] * g.T_link_geometry, link.name);
      scene.setColor(b, arm.isHandLink(static_cast<int>(l)) ? Vec3(0.85, 0.7, 0.6) : Vec3(0.82, 0.82, 0.85));
    }
  }
  scene.commit();
  return scene;
}

Image hstack(const std::vector<Image>& tiles) {
  Image out;
  out.height = tiles.front().height;
  for (const auto& t : tiles) out.width += t.width;
  out.rgb.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3, 0);
  int x0 = 0;
  for (const auto& t : tiles) {
    for (int y = 0; y < t.height; ++y)
      std::copy_n(t.rgb.begin() + static_cast<std::ptrdiff_t>(y) * t.width * 3, t.width * 3,
                  out.rgb.begin() + (static_cast<std::ptrdiff_t>(y) * out.width + x0) * 3);
    x0 += t.width;
  }
  return out;
}

// Three tiles: the arm at the pre-grasp, at the grasp, and the grasp close up.
void renderReach(const ReachScene& s, const Eigen::VectorXd& q_pre, const Eigen::VectorXd& q_grasp, const std::string& path, int size) {
  const Vec3 target = s.targetObject().T_base_object.translation();
  // From in front of the arm (it faces +x of its base), a little to the side and above.
  Camera wide;
  wide.target = 0.5 * target + Vec3(0, 0, 0.3);
  wide.eye = wide.target + Vec3(1.6, 0.5, 0.7);
  wide.fov_y = 0.75;
  wide.width = wide.height = size;
  Camera close = wide;
  close.target = target + Vec3(0, 0, 0.05);
  close.eye = close.target + 0.45 * (wide.eye - wide.target).normalized() + Vec3(0, 0, 0.15);
  close.fov_y = 0.7;
  const Scene pre = sceneAt(s, q_pre), grasp = sceneAt(s, q_grasp);
  savePng(hstack({render(pre, wide), render(grasp, wide), render(grasp, close)}), path);
}

nlohmann::ordered_json qJson(const Eigen::VectorXd& q) { return vec(q); }
}  // namespace

int reachCommand(const ReachArgs& a) {
  const std::string hand_hint = plannedGraspsHand(a.grasps);
  const ReachScene scene = loadReachScene(a.scene, hand_hint);
  const ArmModel& arm = *scene.arm;
  const PlannedGrasps planned = loadPlannedGrasps(a.grasps, arm.hand());
  if (planned.T_object_palm.empty()) throw Error(ErrorCode::InvalidArgument, a.grasps, "the file holds no grasp");
  const CollisionWorld world = scene.world();
  const int target = world.objectIndex(scene.target);
  const Transform T_base_object = scene.targetObject().T_base_object;
  std::vector<ReachGoal> goals;
  for (std::size_t k = 0; k < planned.T_object_palm.size(); ++k) goals.push_back({T_base_object * planned.T_object_palm[k], planned.pre_grasp[k], planned.grasp[k]});
  ReachOptions o;
  o.planner = a.planner;
  o.plan_time = a.plan_time;
  o.standoff = a.standoff;
  o.resolution = a.resolution;
  o.time_parameterize = !a.no_timing;
  o.seed = static_cast<unsigned>(a.seed);
  o.ik.seed = static_cast<unsigned>(a.seed);
  std::fprintf(stderr, "reach: %zu grasps of %s for %s on %s, target %s\n", goals.size(), arm.hand().name().c_str(), planned.object.c_str(), arm.name().c_str(),
               scene.target.c_str());
  const Ranking ranking = rankByReachability(world, scene.start, goals, target, a.count, o);

  nlohmann::ordered_json out;
  out["format"] = "eigengrasp.trajectory/1";
  out["frame"] = "arm base (metres, radians, seconds)";
  out["arm"] = arm.name();
  out["hand"] = arm.hand().name();
  out["object"] = planned.object;
  out["target"] = scene.target;
  std::vector<std::string> names;
  for (int d = 0; d < arm.tree().numDofs(); ++d) names.push_back(arm.tree().dofName(d));
  out["joint_names"] = names;
  out["start"] = qJson(scene.start);
  out["status"] = ranking.reachable.empty() ? "no_reachable_grasp" : "reached";
  out["tried"] = nlohmann::ordered_json::array();
  std::vector<std::pair<int, const ReachResult*>> all;
  for (const auto& g : ranking.reachable) all.emplace_back(g.index, &g.result);
  for (const auto& g : ranking.failed) all.emplace_back(g.index, &g.result);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [i, r] : all)
    out["tried"].push_back({{"grasp", i}, {"epsilon", planned.epsilon[static_cast<std::size_t>(i)]}, {"status", toString(r->status)}, {"reason", r->reason},
                            {"seconds", r->seconds}, {"ik_seconds", r->ik_seconds}, {"plan_seconds", r->plan_seconds}});
  out["reachable"] = nlohmann::ordered_json::array();
  KinematicData d = arm.tree().makeData();
  for (const auto& g : ranking.reachable) {
    nlohmann::ordered_json t;
    t["grasp"] = g.index;
    t["epsilon"] = planned.epsilon[static_cast<std::size_t>(g.index)];
    t["duration_s"] = g.result.trajectory.back().t;
    t["pre_grasp"] = {{"q", qJson(g.result.q_pre_grasp)}, {"T_base_palm", poseJson(arm.T_base_palm(g.result.q_pre_grasp, d))}};
    t["grasp_pose"] = {{"q", qJson(g.result.q_grasp)}, {"T_base_palm", poseJson(arm.T_base_palm(g.result.q_grasp, d))}};
    t["waypoints"] = nlohmann::ordered_json::array();
    for (const auto& w : g.result.trajectory) t["waypoints"].push_back({{"t", w.t}, {"segment", w.segment}, {"q", qJson(w.q)}});
    out["reachable"].push_back(std::move(t));
  }
  writeJsonFile(out, a.out);
  if (ranking.reachable.empty()) {
    std::fprintf(stderr, "reach: no reachable grasp among %zu tried", ranking.failed.size());
    if (!ranking.failed.empty()) std::fprintf(stderr, "; the best: %s (%s)", toString(ranking.failed.front().result.status), ranking.failed.front().result.reason.c_str());
    std::fprintf(stderr, "\n");
    return 1;
  }
  const auto& best = ranking.reachable.front();
  std::printf("reached grasp %d (ε %.3f) after %zu tried: %zu waypoints, %.2f s of motion, planned in %.1f ms\n", best.index,
              planned.epsilon[static_cast<std::size_t>(best.index)], all.size(), best.result.trajectory.size(), best.result.trajectory.back().t,
              1e3 * best.result.seconds);
  if (!a.render.empty()) {
    renderReach(scene, best.result.q_pre_grasp, best.result.q_grasp, a.render, a.size);
    std::printf("wrote %s\n", a.render.c_str());
  }
  return 0;
}

}  // namespace eigengrasp::cli
