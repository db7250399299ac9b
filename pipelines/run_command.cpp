// eigengrasp run: one scene from what the camera sees to an executable grasp — localize the objects
// (AprilTags), pick the target, plan grasps (biased by an optional intent), rank them by reachability,
// plan the reach — with a status, a reason and a time per stage in result.json, and pictures.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/gltf.hpp"
#include "eigengrasp/perception/objects.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "localize_cloud.hpp"
#include "reach_scene.hpp"
#include "run_scene.hpp"

namespace eigengrasp::cli {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {
struct Stage {
  std::string name, status = "not_run", reason;
  double seconds = 0.0;
};

}  // namespace

// Exit codes: 0 a grasp and its reach; 1 no grasp possible (nothing in view, no grasp found, none
// reachable); 2 bad input.
int runCommand(const RunArgs& args) {
  const auto t_all = std::chrono::steady_clock::now();
  const fs::path scene_path(args.scene);
  const std::string file = scene_path.string();
  std::error_code ec;
  ojson out;
  out["format"] = "eigengrasp.run/1";
  out["frame"] = "world = the arm's base (metres, radians, seconds)";
  out["scene"] = file;
  std::vector<Stage> stages;
  for (const char* n : {"load", "localize", "select", "plan", "reach"}) stages.push_back({n, "not_run", "", 0.0});
  auto stage = [&](const char* name) -> Stage& {
    for (auto& s : stages)
      if (s.name == name) return s;
    return stages.front();
  };
  const fs::path dir(args.out);
  auto finish = [&](int code) {
    out["stages"] = ojson::array();
    for (const auto& s : stages) out["stages"].push_back({{"name", s.name}, {"status", s.status}, {"reason", s.reason}, {"seconds", s.seconds}});
    out["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
    out["exit_code"] = code;
    fs::create_directories(dir, ec);
    std::ofstream f(dir / "result.json");
    f << out.dump(2) << "\n";
    std::printf("wrote %s\n", (dir / "result.json").c_str());
    return code;
  };
  auto fail = [&](Stage& s, int code, const std::string& why) {
    s.status = code == 2 ? "bad_input" : "failed";
    s.reason = why;
    out["status"] = code == 2 ? "bad_input" : "no_grasp";
    std::fprintf(stderr, "eigengrasp run: %s: %s\n", s.name.c_str(), why.c_str());
    return finish(code);
  };
  auto timed = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  // 1. Load the scene: every value checked first (loadRunScene), then the camera, the image or cloud, the
  // arm and hand.
  RunScene sc;
  PinholeCamera camera;
  std::shared_ptr<const ArmModel> arm;
  std::optional<SceneObject> table;
  TagRegistry registry;
  GrayImage image;
  PointCloud cloud;                 // the other form: a point cloud and known models
  std::vector<CloudModel> models;
  try {
    stage("load").seconds = timed([&] {
      sc = loadRunScene(scene_path);
      table = sc.table;
      if (sc.fromCloud()) {
        cloud = loadPointCloud(sc.cloud);
        if (!sc.models.empty()) models = loadCloudModels(sc.models.string());
      } else {
        camera = loadCamera(sc.camera);
        image = loadGrayImage(sc.image);
        camera.requireImageSize(image.width, image.height, sc.image.string());
        registry = TagRegistry::load(sc.registry);
      }
      const fs::path arm_rel = scene_path.parent_path() / sc.arm;
      arm = std::make_shared<const ArmModel>(ArmModel::load(fs::is_regular_file(arm_rel, ec) ? arm_rel : resolveArmFile(sc.arm), sc.hand));
    });
  } catch (const Error& e) {
    return fail(stage("load"), 2, e.what());
  }
  const Transform& T_world_camera = sc.T_world_camera;
  const bool use_cloud = sc.fromCloud();
  stage("load").status = "ok";
  stage("load").reason = "arm " + arm->name() + " with hand " + arm->hand().name();
  out["arm"] = arm->name();
  out["hand"] = arm->hand().name();
  out["T_world_camera"] = poseJson(T_world_camera);

  // 2. Localize: the registry's objects seen by their tags, or the cloud's clusters registered to the
  // known models (the rest as convex hulls), in the world. A cloud without a table in the scene file
  // gives the table as a box under its segmented plane.
  std::vector<LocalizedObject> objects;
  std::string no_table;  // a cloud without a table plane: an outcome (exit 1), not bad input
  try {
    stage("localize").seconds = timed([&] {
      if (use_cloud) {
        CloudObjects found = localizeCloud(cloud, models, sc.unknown_as_hull);
        if (found.seg.status == TabletopResult::Status::NoPlane) {
          no_table = "no table: " + found.seg.reason;
          return;
        }
        objects = std::move(found.objects);
        for (std::size_t i = 0; i < objects.size(); ++i)
          if (objects[i].reconstructed) objects[i].name = "unknown_" + std::to_string(objects[i].cluster);
        if (!table) {
          std::vector<Vec3> pts;
          for (int i : found.seg.sample) pts.push_back(cloud.points[static_cast<std::size_t>(i)]);
          table = tableFromPlane(found.seg.plane.normal, found.seg.plane.d, pts, T_world_camera);
          out["table"] = {{"from", "the segmented plane"}, {"size", {table->size.x(), table->size.y(), table->size.z()}}, {"T_world_table", poseJson(table->T_base_object)}};
        }
        return;
      }
      TagDetectorOptions dopt = sc.detector;
      dopt.family = registry.family;
      objects = localizeTags(TagDetector(dopt).detect(image), camera, registry);
    });
  } catch (const Error& e) {
    return fail(stage("localize"), 2, e.what());
  }
  if (!no_table.empty()) return fail(stage("localize"), 1, no_table);
  out["objects"] = ojson::array();
  for (const auto& o : objects) {
    ojson j = {{"name", o.name}, {"tags", o.tags}, {"source", o.source}, {"T_camera_object", poseJson(o.T_camera_object)},
               {"T_world_object", poseJson(T_world_camera * o.T_camera_object)}, {"mesh", o.mesh_path.string()}};
    if (!std::isnan(o.reprojection_error)) j["reprojection_error_px"] = o.reprojection_error;
    out["objects"].push_back(std::move(j));
  }
  if (objects.empty())
    return fail(stage("localize"), 1, use_cloud ? "no object on the table (no cluster, or none registered)" : "no object of the registry in view (no tag of it detected)");
  for (const auto& o : objects)
    if (!o.mesh) return fail(stage("localize"), 2, "object '" + o.name + "': its mesh could not be loaded");
  stage("localize").status = "ok";
  stage("localize").reason = std::to_string(objects.size()) + (use_cloud ? " object(s) from the cloud" : " object(s) from their tags");

  // 3. Select the target: by name, by tag id, or the object nearest a point (world frame).
  int target = -1;
  {
    const auto t0 = std::chrono::steady_clock::now();
    if (!sc.target_name.empty()) {
      for (std::size_t i = 0; i < objects.size(); ++i)
        if (objects[i].name == sc.target_name) target = static_cast<int>(i);
      if (target < 0) return fail(stage("select"), 1, "the target '" + sc.target_name + "' is not in view");
    } else if (sc.target_tag) {
      for (std::size_t i = 0; i < objects.size(); ++i)
        if (std::find(objects[i].tags.begin(), objects[i].tags.end(), *sc.target_tag) != objects[i].tags.end()) target = static_cast<int>(i);
      if (target < 0) return fail(stage("select"), 1, "no object seen by tag " + std::to_string(*sc.target_tag));
    } else {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < objects.size(); ++i) {
        const Bounds b = objects[i].mesh->bounds();  // its middle: a model's frame may be far from its points
        const double dd = (T_world_camera * objects[i].T_camera_object * (0.5 * (b.min + b.max)) - *sc.target_nearest).norm();
        if (dd < best) best = dd, target = static_cast<int>(i);
      }
    }
    stage("select").seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const LocalizedObject& tgt = objects[static_cast<std::size_t>(target)];
  const Transform T_world_target = T_world_camera * tgt.T_camera_object;
  stage("select").status = "ok";
  stage("select").reason = tgt.name;
  out["target"] = tgt.name;

  // 4. Plan grasps on the target (object frame), biased by the intent's targets if any.
  PlannerOptions popt = sc.planner;
  const double budget = sc.budget;
  const long max_steps = sc.max_steps;
  const std::vector<PlannerTarget>& targets = sc.intent;
  // 4–5. Plan grasps, then rank them by reachability and plan the reach among the table and every
  // localized object. Most planned grasps come from directions the arm cannot take (under the table,
  // through a neighbour): when none of a round is reachable, plan another round with the next seed.
  ReachScene rs;
  rs.arm = arm;
  if (table) rs.objects.push_back(*table);
  for (const auto& o : objects) rs.objects.push_back({o.name, o.mesh, false, Vec3::Zero(), T_world_camera * o.T_camera_object});
  rs.target = tgt.name;
  rs.start = arm->home();
  const ReachOptions& ropt = sc.reach;
  const int count = sc.count, rounds = sc.rounds;
  const bool prefilter = sc.prefilter;
  std::vector<PlannedGrasp> grasps;  // every round's, in the order tried
  std::unique_ptr<GraspPlanner> planner;
  Ranking ranking;
  std::optional<CollisionWorld> world;
  out["tried"] = ojson::array();
  out["planned"] = ojson::array();
  // The planner works in the target's frame: the table top becomes its support plane (the hand stays
  // above it), and each force-closure grasp must pass the reach's approach test (IK of the pre-grasp, the
  // straight approach and the closing, free of collision) before it counts; only OMPL is left for later.
  stage("reach").seconds += timed([&] { world.emplace(rs.world()); });
  if (table && table->box)  // a box's top face (a mesh table is left to the reach's collision checks)
    popt.support_planes.push_back(
        supportPlane(T_world_target, table->T_base_object.linear().col(2), table->T_base_object * Vec3(0.0, 0.0, 0.5 * table->size.z())));
  const int target_index = world->objectIndex(rs.target);
  // Out of the arm's reach altogether? Then no grasp can be: say so before planning.
  if (const double gap = (T_world_target * tgt.mesh->centerOfMass()).norm() - tgt.mesh->maxRadius();  // world = the arm's base
      gap > arm->reach() + arm->handExtent()) {
    char why[200];
    std::snprintf(why, sizeof why, "the target is %.2f m from the arm's base, and the arm with the hand reaches at most %.2f m", gap, arm->reach() + arm->handExtent());
    return fail(stage("reach"), 1, why);
  }
  if (prefilter) popt.accept = approachTest(*world, rs.start, T_world_target, target_index, ropt);
  int round = 0;
  long rejected = 0;  // force-closure grasps the approach test dropped
  std::string last_rejection;
  for (; round < rounds && ranking.reachable.empty(); ++round) {
    PlanResult planned;
    try {
      stage("plan").seconds += timed([&] {
        popt.seed = popt.seed + static_cast<std::uint64_t>(round > 0);
        planner = std::make_unique<GraspPlanner>(arm->hand(), tgt.mesh, popt);
        TerminationCondition stop = TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(popt.max_grasps);
        if (max_steps > 0) stop = stop || TerminationCondition::stepLimit(max_steps);
        planned = planner->plan(targets, stop);
      });
    } catch (const Error& e) {
      return fail(stage("plan"), 2, e.what());
    }
    out["planned"].push_back({{"round", round}, {"seed", popt.seed}, {"status", toString(planned.status)}, {"reason", planned.reason},
                              {"grasps", planned.grasps.size()}, {"steps", planned.steps}, {"dropped_unreachable", planned.rejected}});
    rejected += planned.rejected;
    if (planned.rejected > 0) last_rejection = planned.last_rejection;
    if (planned.grasps.empty()) continue;
    stage("plan").status = "ok";
    try {
      stage("reach").seconds += timed([&] {
        std::vector<ReachGoal> goals;
        for (const auto& g : planned.grasps) goals.push_back({T_world_target * g.T_object_palm, g.pre_grasp, g.posture});
        ranking = rankByReachability(*world, rs.start, goals, target_index, count, ropt);
      });
    } catch (const Error& e) {
      return fail(stage("reach"), 2, e.what());
    }
    const int offset = static_cast<int>(grasps.size());
    for (auto& g : planned.grasps) grasps.push_back(std::move(g));
    for (auto* list : {&ranking.reachable, &ranking.failed})
      for (auto& g : *list) {
        g.index += offset;
        out["tried"].push_back({{"grasp", g.index}, {"round", round}, {"status", toString(g.result.status)}, {"reason", g.result.reason}, {"seconds", g.result.seconds}});
      }
  }
  if (grasps.empty() && rejected > 0)
    return fail(stage("reach"), 1, "none of the " + std::to_string(rejected) + " force-closure grasps found in " + std::to_string(round) +
                                       " round(s) can be approached by the arm; the last: " + last_rejection);
  if (grasps.empty()) return fail(stage("plan"), 1, "no form-closure grasp in " + std::to_string(round) + " round(s) of " + std::to_string(budget) + " s");
  stage("plan").reason = std::to_string(grasps.size()) + " grasps in " + std::to_string(round) + " round(s)";
  if (ranking.reachable.empty())
    return fail(stage("reach"), 1, "none of the " + std::to_string(grasps.size()) + " grasps of " + std::to_string(round) +
                                       " round(s) is reachable; the last: " + (ranking.failed.empty() ? std::string("-") : ranking.failed.back().result.reason));
  const RankedGrasp& best = ranking.reachable.front();
  const PlannedGrasp& g = grasps[static_cast<std::size_t>(best.index)];
  stage("reach").status = "ok";
  stage("reach").reason = "grasp " + std::to_string(best.index) + " reached: " + best.result.reason;
  ojson chosen = graspJson(arm->hand(), planner->searchSpace(), g);
  chosen["index"] = best.index;
  chosen["T_world_palm"] = poseJson(T_world_target * g.T_object_palm);
  out["grasp"] = std::move(chosen);
  out["trajectory"] = {{"joint_names", dofNames(*arm)}, {"duration_s", best.result.trajectory.back().t}, {"waypoints", waypointsJson(best.result.trajectory)}};
  out["status"] = "ok";

  // Pictures and the glTF scene (the arm at the grasp).
  fs::create_directories(dir, ec);
  if (!args.no_render) {
    renderReachPicture(rs, best.result.q_pre_grasp, best.result.q_grasp, (dir / "reach.png").string(), args.size);
    std::printf("wrote %s\n", (dir / "reach.png").c_str());
  }
  saveGltf(sceneWithArm(rs, best.result.q_grasp), dir / "scene.gltf");
  std::printf("wrote %s\n", (dir / "scene.gltf").c_str());
  std::printf("run: %s, grasp %d (ε %.3f) reached; localize %.1f ms, plan %.1f ms, reach %.1f ms\n", tgt.name.c_str(), best.index, g.quality.epsilon,
              1e3 * stage("localize").seconds, 1e3 * stage("plan").seconds, 1e3 * stage("reach").seconds);
  return finish(0);
}

}  // namespace eigengrasp::cli
