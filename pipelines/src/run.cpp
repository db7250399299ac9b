// runScene: one scene from what the camera sees to an executable grasp (run.hpp).
#include "eigengrasp/pipelines/run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <numbers>
#include <tuple>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/gltf.hpp"
#include "eigengrasp/perception/objects.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/localize_cloud.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "support.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

const char* toString(RunStage s) {
  switch (s) {
    case RunStage::Load:
      return "load";
    case RunStage::Localize:
      return "localize";
    case RunStage::Select:
      return "select";
    case RunStage::Plan:
      return "plan";
    case RunStage::Reach:
      return "reach";
  }
  return "?";
}
const char* toString(StageStatus s) {
  switch (s) {
    case StageStatus::NotRun:
      return "not_run";
    case StageStatus::Ok:
      return "ok";
    case StageStatus::Failed:
      return "failed";
    case StageStatus::BadInput:
      return "bad_input";
    case StageStatus::Stopped:
      return "stopped";
  }
  return "?";
}
const char* toString(RunOutcome o) {
  switch (o) {
    case RunOutcome::Reached:
      return "ok";
    case RunOutcome::BadInput:
      return "bad_input";
    case RunOutcome::NoTable:
      return "no_table";
    case RunOutcome::NothingInView:
      return "nothing_in_view";
    case RunOutcome::TargetNotInView:
      return "target_not_in_view";
    case RunOutcome::OutOfReach:
      return "out_of_reach";
    case RunOutcome::NoGrasp:
      return "no_grasp";
    case RunOutcome::NoneApproachable:
      return "none_approachable";
    case RunOutcome::NoneHeld:
      return "none_held";
    case RunOutcome::NoneReachable:
      return "none_reachable";
    case RunOutcome::Stopped:
      return "stopped";
  }
  return "?";
}

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The run's bookkeeping: each stage's report, and the one outcome when a stage ends the run.
struct Runner {
  RunResult r;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  Runner() {
    for (RunStage s : {RunStage::Load, RunStage::Localize, RunStage::Select, RunStage::Plan, RunStage::Reach})
      r.stages.push_back({s, StageStatus::NotRun, "", 0.0});
  }
  StageReport& stage(RunStage s) { return r.stages[static_cast<std::size_t>(s)]; }
  RunResult end(RunStage s, RunOutcome o, std::string why) {
    StageReport& st = stage(s);
    st.status = o == RunOutcome::BadInput  ? StageStatus::BadInput
                : o == RunOutcome::Stopped ? StageStatus::Stopped
                                           : StageStatus::Failed;
    st.reason = why;
    r.outcome = o;
    r.reason = std::move(why);
    r.seconds = since(t0);
    return std::move(r);
  }
  template <class F>
  void timed(RunStage s, F&& f) {
    const auto t = std::chrono::steady_clock::now();
    f();
    stage(s).seconds += since(t);
  }
};
}  // namespace

RunResult runScene(const RunScene& sc, const RunOptions& options, const TerminationCondition& stop) {
  Runner run;
  RunResult& r = run.r;
  r.T_world_camera = sc.T_world_camera;
  const bool use_cloud = sc.fromCloud();

  // 1. Load: the camera, the image or cloud, the arm and hand (the scene's values were checked by
  // loadRunScene). The arm, its hand and the robot's collision trees load on a thread of their own while
  // the image or cloud is read and localized; the run waits for them after localizing (the Load stage's
  // time is its own reading and that wait).
  PinholeCamera camera;
  TagRegistry registry;
  GrayImage image;
  PointCloud cloud;
  std::vector<CloudModel> models;
  std::future<std::pair<std::shared_ptr<const ArmModel>, std::shared_ptr<const CollisionWorld>>> robot =
      std::async(std::launch::async, [&sc] {
        std::error_code ec;
        const fs::path arm_rel = sc.file.parent_path() / sc.arm;
        auto a = std::make_shared<const ArmModel>(
            ArmModel::load(fs::is_regular_file(arm_rel, ec) ? arm_rel : resolveArmFile(sc.arm), sc.hand));
        return std::make_pair(a, std::make_shared<const CollisionWorld>(a));
      });
  try {
    run.timed(RunStage::Load, [&] {
      r.table = sc.table;
      if (use_cloud) {
        cloud = loadPointCloud(sc.cloud);
        if (!sc.models.empty()) models = loadCloudModels(sc.models.string());
      } else {
        camera = loadCamera(sc.camera);
        image = loadGrayImage(sc.image);
        camera.requireImageSize(image.width, image.height, sc.image.string());
        registry = TagRegistry::load(sc.registry);
      }
    });
  } catch (const Error& e) {
    return run.end(RunStage::Load, RunOutcome::BadInput, e.what());
  }
  run.stage(RunStage::Load).status = StageStatus::Ok;
  run.stage(RunStage::Load).reason = use_cloud ? "the cloud and its models read (the arm still loading)"
                                               : "the camera, image and registry read (the arm still loading)";

  // 2. Localize: the registry's objects seen by their tags, or the cloud's clusters registered to the
  // known models (the rest as convex hulls). A cloud without a table in the scene gives the table as a
  // box under its segmented plane.
  bool no_plane = false;
  std::string no_plane_reason;
  StopReason localize_stopped = StopReason::None;
  try {
    run.timed(RunStage::Localize, [&] {
      if (use_cloud) {
        CloudObjects found = localizeCloud(cloud, models, sc.unknown_as_hull, {}, stop);
        if (found.seg.status == TabletopResult::Status::NoPlane) {
          no_plane = true, no_plane_reason = found.seg.reason;
          return;
        }
        localize_stopped = found.stopped;  // some clusters untried: no object list to plan among
        r.objects = std::move(found.objects);
        for (auto& o : r.objects)
          if (o.reconstructed) o.name = "unknown_" + std::to_string(o.cluster);
        if (!r.table) {
          std::vector<Vec3> pts;
          for (int i : found.seg.sample) pts.push_back(cloud.points[static_cast<std::size_t>(i)]);
          r.table = tableFromPlane(found.seg.plane.normal, found.seg.plane.d, pts, sc.T_world_camera);
          r.table_from_plane = true;
        }
        return;
      }
      TagDetectorOptions dopt = sc.detector;
      dopt.family = registry.family;
      r.objects = localizeTags(TagDetector(dopt).detect(image), camera, registry);
    });
  } catch (const Error& e) {
    return run.end(RunStage::Localize, RunOutcome::BadInput, e.what());
  }
  std::shared_ptr<const ArmModel> arm;
  std::shared_ptr<const CollisionWorld> robot_world;
  try {
    run.timed(RunStage::Load, [&] { std::tie(arm, robot_world) = robot.get(); });
  } catch (const Error& e) {
    return run.end(RunStage::Load, RunOutcome::BadInput, e.what());
  }
  run.stage(RunStage::Load).reason = "arm " + arm->name() + " with hand " + arm->hand().name();
  r.arm = arm->name();
  r.hand = arm->hand().name();
  if (no_plane) return run.end(RunStage::Localize, RunOutcome::NoTable, "no table: " + no_plane_reason);
  if (localize_stopped != StopReason::None)
    return run.end(RunStage::Localize, RunOutcome::Stopped,
                   std::string("stopped (") + toString(localize_stopped) + ") before every cluster was tried");
  if (r.objects.empty())
    return run.end(RunStage::Localize, RunOutcome::NothingInView,
                   use_cloud ? "no object on the table (no cluster, or none registered)"
                             : "no object of the registry in view (no tag of it detected)");
  for (const auto& o : r.objects)
    if (!o.mesh)
      return run.end(RunStage::Localize, RunOutcome::BadInput, "object '" + o.name + "': its mesh could not be loaded");
  run.stage(RunStage::Localize).status = StageStatus::Ok;
  run.stage(RunStage::Localize).reason =
      std::to_string(r.objects.size()) + (use_cloud ? " object(s) from the cloud" : " object(s) from their tags");

  // 3. Select the target: by name, by tag id, or the object nearest a point (world frame).
  int target = -1;
  {
    const auto t0 = std::chrono::steady_clock::now();
    const auto& objs = r.objects;
    if (!sc.target_name.empty()) {
      for (std::size_t i = 0; i < objs.size(); ++i)
        if (objs[i].name == sc.target_name) target = static_cast<int>(i);
      if (target < 0)
        return run.end(RunStage::Select, RunOutcome::TargetNotInView,
                       "the target '" + sc.target_name + "' is not in view");
    } else if (sc.target_tag) {
      for (std::size_t i = 0; i < objs.size(); ++i)
        if (std::find(objs[i].tags.begin(), objs[i].tags.end(), *sc.target_tag) != objs[i].tags.end())
          target = static_cast<int>(i);
      if (target < 0)
        return run.end(RunStage::Select, RunOutcome::TargetNotInView,
                       "no object seen by tag " + std::to_string(*sc.target_tag));
    } else {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < objs.size(); ++i) {
        const Bounds b = objs[i].mesh->bounds();  // its middle: a model's frame may be far from its points
        const double dd =
            (sc.T_world_camera * objs[i].T_camera_object * (0.5 * (b.min + b.max)) - *sc.target_nearest).norm();
        if (dd < best) best = dd, target = static_cast<int>(i);
      }
    }
    run.stage(RunStage::Select).seconds = since(t0);
  }
  const LocalizedObject& tgt = r.objects[static_cast<std::size_t>(target)];
  r.target = tgt.name;
  run.stage(RunStage::Select).status = StageStatus::Ok;
  run.stage(RunStage::Select).reason = tgt.name;

  // 4–5. Plan grasps on the target (its frame), biased by the intent, then rank them by reachability and
  // plan the reach among the table and every localized object. The table top is the planner's support
  // plane, and each force-closure grasp must pass the reach's approach test (IK of the pre-grasp, the
  // straight approach and the closing, free of collision) before it counts; its approach goes on to the
  // reach. Most grasps come from directions the arm cannot take: when none of a round is reachable,
  // another round is planned with the next seed.
  ReachScene rs;
  std::shared_ptr<const CollisionWorld> world;
  try {
    run.timed(RunStage::Reach, [&] {
      rs = ReachScene::fromLocalized(arm, r.objects, sc.T_world_camera, r.table, tgt.name);
      world = std::make_shared<const CollisionWorld>(rs.world(*robot_world));
    });
  } catch (const Error& e) {
    return run.end(RunStage::Reach, RunOutcome::BadInput, e.what());
  }
  r.scene = rs;
  const Transform T_world_target = rs.T_world_target();
  const int target_index = world->objectIndex(rs.target);
  if (const double gap =
          (T_world_target * tgt.mesh->centerOfMass()).norm() - tgt.mesh->maxRadius();  // world = the arm's base
      gap > arm->reach() + arm->handExtent()) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "the target is %.2f m from the arm's base, and the arm with the hand reaches at most %.2f m", gap,
                  arm->reach() + arm->handExtent());
    return run.end(RunStage::Reach, RunOutcome::OutOfReach, why);
  }
  PlannerOptions popt = sc.planner;
  if (options.seed) popt.seed = *options.seed;
  const PlanProfile profile = planProfile(sc.plan_for, arm->hand(), sc.plan);
  applyPlanProfile(profile, popt);
  r.profile = profile;
  // The target's convex decomposition, made once for what needs it: planning on it, and the simulation.
  PlanningObject object;
  try {
    object = planningObject(tgt.mesh, profile.plan_on, sc.simulate.has_value());
  } catch (const Error& e) {
    return run.end(RunStage::Plan, RunOutcome::BadInput, e.what());
  }
  if (const auto plane = tableSupport(rs)) popt.support_planes.push_back(*plane);
  // The arm's side stands in for an operator who does not aim the approach: with a target on θ or φ, the
  // operator's trust region bounds the approach instead.
  const bool aimed = std::any_of(sc.intent.begin(), sc.intent.end(),
                                 [](const PlannerTarget& t) { return t.variable == "theta" || t.variable == "phi"; });
  if (sc.approach_cone < std::numbers::pi && !aimed) popt.approach_cone = approachConeFrom(rs, sc.approach_cone);
  if (sc.prefilter) popt.accept = approachTest(world, rs, sc.reach);
  std::shared_ptr<std::atomic<long>> not_held;
  if (sc.simulate) {  // physics first (it is the cheaper test), then the approach
    try {
      SimSettings ss;
      ss.protocol = *sc.simulate;
      auto pool = std::make_shared<SimulationDataPool>(
          std::make_shared<const SimulationModel>(arm->hand(), *object.pieces, ss, tgt.name));
      not_held = std::make_shared<std::atomic<long>>(0);
      auto held = heldInSimulation(pool, popt.accept);
      popt.accept = [held, not_held](const PlannedGrasp& g) {
        GraspVerdict v = held(g);
        if (!v.keep && v.detail.type() == typeid(SimResult)) ++*not_held;
        return v;
      };
    } catch (const Error& e) {
      return run.end(RunStage::Plan, RunOutcome::BadInput, e.what());
    }
  }
  Ranking ranking;
  int round = 0;
  long rejected = 0;  // force-closure grasps the approach test dropped
  std::string last_rejection;
  bool stopped = false;
  for (; round < sc.rounds && ranking.reachable.empty() && !stopped; ++round) {
    PlanResult planned;
    try {
      run.timed(RunStage::Plan, [&] {
        popt.seed = popt.seed + static_cast<std::uint64_t>(round > 0);
        const GraspPlanner planner(arm->hand(), object.shape, popt);
        if (!r.space) r.space = planner.searchSpace();
        TerminationCondition until =
            TerminationCondition::timeBudget(sc.budget) || TerminationCondition::solutions(popt.max_grasps) || stop;
        if (sc.max_steps > 0) until = until || TerminationCondition::stepLimit(sc.max_steps);
        if (sc.settle > 0.0) until = until || TerminationCondition::settle(sc.settle);
        planned = planner.plan(sc.intent, until);
      });
    } catch (const Error& e) {
      return run.end(RunStage::Plan, RunOutcome::BadInput, e.what());
    }
    r.rounds.push_back({round, popt.seed, planned.status, planned.reason, planned.grasps.size(), planned.steps,
                        planned.rejected, planned.candidates, planned.candidates_colliding, planned.candidates_open,
                        planned.candidates_self_colliding, planned.candidates_weak, planned.first_found});
    rejected += planned.rejected;
    if (planned.rejected > 0) last_rejection = planned.last_rejection;
    stopped = stop({0, 0});
    if (planned.grasps.empty()) continue;
    run.stage(RunStage::Plan).status = StageStatus::Ok;
    try {
      run.timed(RunStage::Reach, [&] {
        std::vector<ReachGoal> goals;
        for (const auto& g : planned.grasps) goals.push_back(reachGoal(rs, g));
        ranking = rankByReachability(*world, rs.start, goals, target_index, sc.count, sc.reach, stop);
      });
    } catch (const Error& e) {
      return run.end(RunStage::Reach, RunOutcome::BadInput, e.what());
    }
    const int offset = static_cast<int>(r.grasps.size());
    for (auto& g : planned.grasps) r.grasps.push_back(std::move(g));
    for (auto* list : {&ranking.reachable, &ranking.failed})
      for (auto& g : *list) {
        g.index += offset;
        r.tried.push_back({g.index, round, g.result.status, g.result.reason, g.result.seconds});
      }
    stopped = stopped || ranking.stopped != StopReason::None;
  }
  if (not_held) r.not_held = not_held->load();
  if (r.grasps.empty() && stopped)
    return run.end(RunStage::Plan, RunOutcome::Stopped,
                   "stopped after " + std::to_string(round) + " round(s), before any grasp");
  if (r.grasps.empty() && rejected > 0 && r.not_held == rejected)
    return run.end(RunStage::Plan, RunOutcome::NoneHeld,
                   "none of the " + std::to_string(rejected) + " force-closure grasps found in " +
                       std::to_string(round) + " round(s) held in simulation; the last: " + last_rejection);
  if (r.grasps.empty() && rejected > 0)
    return run.end(RunStage::Reach, RunOutcome::NoneApproachable,
                   "none of the " + std::to_string(rejected) + " force-closure grasps found in " +
                       std::to_string(round) + " round(s) can be approached by the arm; the last: " + last_rejection);
  if (r.grasps.empty())
    return run.end(
        RunStage::Plan, RunOutcome::NoGrasp,
        "no form-closure grasp in " + std::to_string(round) + " round(s) of " + std::to_string(sc.budget) + " s");
  run.stage(RunStage::Plan).reason =
      std::to_string(r.grasps.size()) + " grasps in " + std::to_string(round) + " round(s)";
  if (ranking.reachable.empty())
    return run.end(RunStage::Reach, stopped ? RunOutcome::Stopped : RunOutcome::NoneReachable,
                   "none of the " + std::to_string(r.grasps.size()) + " grasps of " + std::to_string(round) +
                       " round(s) is reachable; the last: " +
                       (ranking.failed.empty() ? std::string("-") : ranking.failed.back().result.reason));
  RankedGrasp& best = ranking.reachable.front();
  r.chosen = best.index;
  r.reach = std::move(best.result);
  run.stage(RunStage::Reach).status = StageStatus::Ok;
  run.stage(RunStage::Reach).reason = "grasp " + std::to_string(best.index) + " reached: " + r.reach.reason;
  r.outcome = RunOutcome::Reached;
  r.reason = run.stage(RunStage::Reach).reason;
  r.seconds = since(run.t0);
  return std::move(r);
}

RunResult runScene(const fs::path& file, RunScene& scene, const RunOptions& options, const TerminationCondition& stop) {
  try {
    scene = loadRunScene(file);
  } catch (const Error& e) {
    scene.file = file;
    Runner run;
    return run.end(RunStage::Load, RunOutcome::BadInput, e.what());
  }
  return runScene(scene, options, stop);
}

std::string runResultJson(const RunResult& r, const RunScene& sc) {
  using io::poseJson;
  ojson out;
  out["format"] = "eigengrasp.run/1";
  out["frame"] = "world = the arm's base (metres, radians, seconds)";
  out["scene"] = sc.file.string();
  if (!r.arm.empty()) {
    out["arm"] = r.arm;
    out["hand"] = r.hand;
    out["T_world_camera"] = poseJson(r.T_world_camera);
  }
  if (r.table && r.table_from_plane)
    out["table"] = {{"from", "the segmented plane"},
                    {"size", {r.table->size.x(), r.table->size.y(), r.table->size.z()}},
                    {"T_world_table", poseJson(r.table->T_base_object)}};
  if (r.stage(RunStage::Localize).status != StageStatus::NotRun || !r.objects.empty()) {
    out["objects"] = ojson::array();
    for (const auto& o : r.objects) {
      ojson j = {{"name", o.name},
                 {"tags", o.tags},
                 {"source", o.source},
                 {"T_camera_object", poseJson(o.T_camera_object)},
                 {"T_world_object", poseJson(r.T_world_camera * o.T_camera_object)},
                 {"mesh", o.mesh_path.string()}};
      if (!std::isnan(o.reprojection_error)) j["reprojection_error_px"] = o.reprojection_error;
      out["objects"].push_back(std::move(j));
    }
  }
  if (!r.target.empty()) out["target"] = r.target;
  if (r.profile)  // what the grasps were planned for, and with what
    out["plan_for"] = {{"purpose", toString(sc.plan_for)},
                       {"closure_friction", r.profile->closure_friction},
                       {"min_epsilon", r.profile->min_epsilon},
                       {"min_margin_n", r.profile->min_margin},
                       {"plan_on", toString(r.profile->plan_on)}};
  if (r.stage(RunStage::Plan).status != StageStatus::NotRun || !r.rounds.empty()) {
    out["tried"] = ojson::array();
    for (const auto& t : r.tried)
      out["tried"].push_back({{"grasp", t.grasp},
                              {"round", t.round},
                              {"status", toString(t.status)},
                              {"reason", t.reason},
                              {"seconds", t.seconds}});
    out["planned"] = ojson::array();
    for (const auto& p : r.rounds)
      out["planned"].push_back({{"round", p.round},
                                {"seed", p.seed},
                                {"status", toString(p.status)},
                                {"reason", p.reason},
                                {"grasps", p.grasps},
                                {"steps", p.steps},
                                {"dropped_unreachable", p.dropped_unreachable},
                                {"candidates",
                                 {{"tried", p.candidates},
                                  {"started_in_collision", p.colliding},
                                  {"not_closed", p.open},
                                  {"self_colliding", p.self_colliding},
                                  {"weak", p.weak}}},  // as in `plan --out`
                                {"first_seconds", p.first_seconds ? ojson(*p.first_seconds) : ojson(nullptr)}});
  }
  if (sc.simulate)
    out["simulation"] = {{"protocol", toString(*sc.simulate)},
                         {"not_held", r.not_held},
                         {"chosen_held", r.ok()}};  // a reached grasp passed the simulation while planning
  if (r.ok() && r.scene) {
    const ArmModel& arm = *r.scene->arm;
    const PlannedGrasp& g = *r.chosenGrasp();
    ojson chosen = io::graspJson(arm.hand(), *r.space, g);
    chosen["index"] = r.chosen;
    chosen["T_world_palm"] = poseJson(r.scene->T_world_target() * g.T_object_palm);
    out["grasp"] = std::move(chosen);
    out["trajectory"] = io::trajectoryValue(arm, r.reach);
  }
  out["status"] = r.ok() ? "ok" : r.outcome == RunOutcome::BadInput ? "bad_input" : "no_grasp";
  out["outcome"] = toString(r.outcome);
  out["reason"] = r.reason;
  out["stages"] = ojson::array();
  for (const auto& s : r.stages)
    out["stages"].push_back(
        {{"name", toString(s.stage)}, {"status", toString(s.status)}, {"reason", s.reason}, {"seconds", s.seconds}});
  out["seconds"] = r.seconds;
  out["exit_code"] = r.ok() ? 0 : r.outcome == RunOutcome::BadInput ? 2 : 1;
  return out.dump(2) + "\n";
}

std::vector<fs::path> saveRunOutputs(const RunResult& r, const RunScene& sc, const fs::path& dir, int picture_size) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, dir.string(), "cannot create the output folder: " + ec.message());
  std::vector<fs::path> wrote;
  io::writeFile(dir / "result.json", runResultJson(r, sc));
  wrote.push_back(dir / "result.json");
  if (!r.ok() || !r.scene) return wrote;
  const ArmModel& arm = *r.scene->arm;
  saveTrajectory(dir / "trajectory.json", arm, r.reach);
  wrote.push_back(dir / "trajectory.json");
  const PlannedGrasp& g = *r.chosenGrasp();
  MoveItGraspOptions mo;
  mo.frame_id = arm.tree().links().front().name;  // the arm's base link: the world of the run
  mo.T_frame_object = r.scene->T_world_target();
  mo.approach_desired = sc.reach.standoff;
  mo.approach_min = 0.5 * sc.reach.standoff;
  saveMoveItGrasps(dir / "grasp.moveit.json", moveItGraspsJson(arm.hand(), {g}, r.target, mo));
  wrote.push_back(dir / "grasp.moveit.json");
  if (picture_size > 0) {
    renderReachPicture(*r.scene, r.reach.q_pre_grasp, r.reach.q_grasp, (dir / "reach.png").string(), picture_size);
    wrote.push_back(dir / "reach.png");
  }
  saveGltf(reachGltf(*r.scene, r.reach), dir / "scene.gltf");
  wrote.push_back(dir / "scene.gltf");
  return wrote;
}

}  // namespace eigengrasp
