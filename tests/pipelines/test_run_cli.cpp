#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/run.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
const fs::path kScene = fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/tabletop";

nlohmann::json result(const fs::path& dir) {
  std::ifstream f(dir / "result.json");
  return nlohmann::json::parse(f);
}

// The tabletop's run.yaml with some keys replaced, written beside copies of its files.
fs::path variant(const std::string& name, const std::function<void(YAML::Node&)>& edit) {
  const fs::path dir = test::tempDir("run_" + name);
  for (const char* f : {"image.png", "camera.yaml", "tags.yaml"})
    fs::copy_file(kScene / f, dir / f, fs::copy_options::overwrite_existing);
  std::string tags;
  {
    std::ifstream in(kScene / "tags.yaml");
    tags.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string rel = "../../objects/";
  for (std::size_t p = tags.find(rel); p != std::string::npos; p = tags.find(rel))
    tags.replace(p, rel.size(), (fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/objects/").string());
  std::ofstream(dir / "tags.yaml") << tags;
  YAML::Node root = YAML::LoadFile((kScene / "run.yaml").string());
  edit(root);
  std::ofstream(dir / "run.yaml") << root;
  return dir / "run.yaml";
}
}  // namespace

TEST(RunCli, the_bundled_tabletop_runs_every_stage_to_a_reached_grasp) {
  cli::RunArgs a;
  a.scene = (kScene / "run.yaml").string();
  a.out = test::tempDir("run_ok").string();
  a.size = 96;
  ASSERT_EQ(cli::runCommand(a), 0);
  const auto j = result(a.out);
  EXPECT_EQ(j["status"], "ok");
  for (const auto& s : j["stages"]) EXPECT_EQ(s["status"], "ok") << s["name"] << ": " << s["reason"];
  EXPECT_EQ(j["target"], "mug");
  // Every object where the ground truth puts it (the scene was rendered from it): ≤ 5 mm, ≤ 2°.
  const YAML::Node truth = YAML::LoadFile((kScene / "truth.yaml").string());
  ASSERT_EQ(j["objects"].size(), 2u);
  for (const auto& o : j["objects"]) {
    const YAML::Node t = truth["objects"][o["name"].get<std::string>()];
    ASSERT_TRUE(t) << o["name"];
    const auto& p = o["T_world_object"];
    const Vec3 got(p["translation"][0], p["translation"][1], p["translation"][2]);
    const Vec3 want(t["translation"][0].as<double>(), t["translation"][1].as<double>(),
                    t["translation"][2].as<double>());
    EXPECT_LT((got - want).norm(), 0.005) << o["name"];
    const Eigen::Quaterniond qg(p["quaternion_wxyz"][0], p["quaternion_wxyz"][1], p["quaternion_wxyz"][2],
                                p["quaternion_wxyz"][3]);
    const Eigen::Quaterniond qw(t["quaternion_wxyz"][0].as<double>(), t["quaternion_wxyz"][1].as<double>(),
                                t["quaternion_wxyz"][2].as<double>(), t["quaternion_wxyz"][3].as<double>());
    EXPECT_LT(qg.angularDistance(qw) * 180 / M_PI, 2.0) << o["name"];
  }
  EXPECT_GT(j["grasp"]["epsilon"].get<double>(), 0.0);
  EXPECT_EQ(j["outcome"], "ok");
  // Planned for physics, the default: the simulation's friction on its shape; the grasp closes with it.
  EXPECT_EQ(j["plan_for"]["purpose"], "physics");
  EXPECT_EQ(j["plan_for"]["closure_friction"].get<double>(), 0.6);
  EXPECT_EQ(j["plan_for"]["plan_on"], "hulls");
  for (const auto& c : j["grasp"]["contacts"]) EXPECT_EQ(c["mu"].get<double>(), 0.6);
  const auto& tr = j["trajectory"];
  // The trajectory ends pressing the object: the closing, then the grasp's own squeeze.
  EXPECT_EQ(tr["waypoints"].back()["segment"], "squeeze");
  ASSERT_TRUE(j["grasp"].contains("squeeze"));
  const auto& hand_names = tr["hand"]["joint_names"];
  const auto& hand_last = tr["hand"]["points"].back()["positions"];
  int matched = 0;
  for (const auto& [name, value] : j["grasp"]["squeeze"]["posture"].items())
    for (std::size_t k = 0; k < hand_names.size(); ++k)
      if (hand_names[k] == name) {
        EXPECT_NEAR(hand_last[k].get<double>(), value.get<double>(), 1e-9) << name;
        ++matched;
      }
  EXPECT_GT(matched, 0);
  EXPECT_EQ(tr["arm"]["joint_names"].size() + tr["hand"]["joint_names"].size(), tr["waypoints"][0]["q"].size());
  EXPECT_EQ(tr["arm"]["points"].size(), tr["hand"]["points"].size());
  EXPECT_GT(fs::file_size(fs::path(a.out) / "reach.png"), 1000u);
  // trajectory.json is the same trajectory, alone.
  const TimedTrajectory back = loadTrajectory(fs::path(a.out) / "trajectory.json");
  EXPECT_EQ(back.arm.points.size(), tr["arm"]["points"].size());
  EXPECT_NEAR(back.duration, tr["duration_s"].get<double>(), 1e-9);
  // The MoveIt grasp: the palm in the arm's base frame, where result.json puts it, with its postures.
  std::ifstream mf(fs::path(a.out) / "grasp.moveit.json");
  const auto mg = nlohmann::json::parse(mf)["grasps"][0];
  EXPECT_EQ(mg["grasp_pose"]["header"]["frame_id"], "panda_link0");
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mg["grasp_pose"]["pose"]["position"][std::string(1, "xyz"[k])].get<double>(),
                j["grasp"]["T_world_palm"]["translation"][k].get<double>(), 1e-9);
  EXPECT_EQ(mg["grasp_posture"]["joint_names"].size(), mg["grasp_posture"]["points"][0]["positions"].size());
  ASSERT_EQ(mg["grasp_posture"]["points"].size(), 2u);  // touching, then the squeeze with its efforts
  EXPECT_EQ(mg["grasp_posture"]["points"][1]["effort"].size(), mg["grasp_posture"]["joint_names"].size());
  EXPECT_NEAR(mg["grasp_quality"].get<double>(), j["grasp"]["epsilon"].get<double>(), 1e-12);
  EXPECT_GT(mg["pre_grasp_approach"]["desired_distance"].get<double>(), 0.0);
  // The glTF: Y-up root, the arm nested as its tree, the reach animated.
  std::ifstream g(fs::path(a.out) / "scene.gltf");
  const auto gltf = nlohmann::json::parse(g);
  EXPECT_GT(gltf["nodes"].size(), 10u);  // table, 2 objects, arm and hand links
  EXPECT_EQ(gltf["nodes"][0]["name"], "z_up_to_y_up");
  int depth = 0;  // how deep the tree goes: the arm's chain nests, not flat
  std::function<void(int, int)> walk = [&](int n, int d) {
    depth = std::max(depth, d);
    if (gltf["nodes"][n].contains("children"))
      for (const auto& c : gltf["nodes"][n]["children"]) walk(c.get<int>(), d + 1);
  };
  walk(0, 0);
  EXPECT_GE(depth, 9) << "the Panda's 8 links and its hand nest below the root";
  ASSERT_EQ(gltf["animations"].size(), 1u);
  EXPECT_GE(gltf["animations"][0]["channels"].size(), 14u);  // 7 arm joints (+ the hand's), translation and rotation
}

TEST(RunCli, each_stage_that_fails_says_so_with_its_exit_code) {
  auto run = [](const fs::path& scene, const std::string& name) {
    cli::RunArgs a;
    a.scene = scene.string();
    a.out = test::tempDir("run_out_" + name).string();
    a.no_render = true;
    const int code = cli::runCommand(a);  // before reading its result (argument order is unspecified)
    return std::make_pair(code, result(a.out));
  };
  auto failed = [](const nlohmann::json& j) {
    for (const auto& s : j["stages"])  // the stage that failed (a later one may fail before an earlier has run)
      if (s["status"] == "failed" || s["status"] == "bad_input") return s;
    return nlohmann::json();
  };
  {  // a missing file: bad input, at load
    const auto [code, j] = run(variant("missing", [](YAML::Node& r) { r["image"] = "nothere.png"; }), "missing");
    EXPECT_EQ(code, 2);
    EXPECT_EQ(failed(j)["name"], "load");
    EXPECT_NE(failed(j)["reason"].get<std::string>().find("nothere.png"), std::string::npos) << failed(j)["reason"];
  }
  {  // an unknown hand
    const auto [code, j] = run(variant("hand", [](YAML::Node& r) { r["hand"] = "tentacle"; }), "hand");
    EXPECT_EQ(code, 2);
    EXPECT_NE(failed(j)["reason"].get<std::string>().find("no such hand"), std::string::npos);
  }
  {  // planning values out of range, named by their keys
    for (const auto& [key, value] :
         {std::pair<std::string, double>{"settle", -1.0}, {"approach_cone", 0.0}, {"approach_cone", 4.0}}) {
      const auto [code, j] = run(variant("plan_" + key, [&](YAML::Node& r) { r["plan"][key] = value; }), "plan_" + key);
      EXPECT_EQ(code, 2);
      EXPECT_EQ(failed(j)["name"], "load");
      EXPECT_NE(failed(j)["reason"].get<std::string>().find("plan." + key), std::string::npos) << failed(j)["reason"];
    }
  }
  {  // the target not in view: no grasp possible
    const auto [code, j] = run(variant("target", [](YAML::Node& r) { r["target"]["name"] = "banana"; }), "target");
    EXPECT_EQ(code, 1);
    EXPECT_EQ(failed(j)["name"], "select");
  }
  {  // no object in view: the registry knows other tags only
    const fs::path scene = variant("noview", [](YAML::Node&) {});
    std::ofstream(scene.parent_path() / "tags.yaml")
        << "objects:\n  - {name: ghost, mesh: "
        << (fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/objects/mug/mesh.obj").string()
        << ", tag_size: 0.05, tags: [{id: 40}]}\n";
    const auto [code, j] = run(scene, "noview");
    EXPECT_EQ(code, 1);
    EXPECT_EQ(failed(j)["name"], "localize");
  }
  {  // the arm far from the table (the camera, and so the objects, 3 m away): nothing reachable
    const auto [code, j] = run(variant("far",
                                       [](YAML::Node& r) {
                                         r["T_world_camera"]["translation"][0] =
                                             r["T_world_camera"]["translation"][0].as<double>() + 3.0;
                                       }),
                               "far");
    EXPECT_EQ(code, 1);
    EXPECT_EQ(failed(j)["name"], "reach");
    EXPECT_EQ(j["status"], "no_grasp");
  }
  {  // beyond the arm's 0.85 m but within the reach bound: the planner's grasps are all dropped by the approach test
    const auto [code, j] =
        run(variant("beyond",
                    [](YAML::Node& r) {
                      r["T_world_camera"]["translation"][0] = r["T_world_camera"]["translation"][0].as<double>() + 0.6;
                      r["plan"]["budget"] = 300;  // a step limit, not the clock, ends each round
                      r["plan"]["max_steps"] = 3000;
                      r["plan"]["threads"] = 1;
                      r["plan"]["plan_for"] = "geometry";  // the hand's frictions: force-closure grasps within the
                                                           // steps, for the approach test to drop
                    }),
            "beyond");
    EXPECT_EQ(code, 1);
    EXPECT_EQ(failed(j)["name"], "reach");
    EXPECT_NE(failed(j)["reason"].get<std::string>().find("can be approached"), std::string::npos)
        << failed(j)["reason"];
    EXPECT_GT(j["planned"][0]["dropped_unreachable"].get<int>(), 0);
    // What became of the pre-grasps: every force-closure grasp the approach test dropped was one of them,
    // and no grasp was kept, so the round has no first one.
    const auto& c = j["planned"][0]["candidates"];
    EXPECT_GE(c["tried"].get<long>(), c["started_in_collision"].get<long>() + c["not_closed"].get<long>() +
                                          c["self_colliding"].get<long>() + c["weak"].get<long>() +
                                          j["planned"][0]["dropped_unreachable"].get<long>());
    EXPECT_TRUE(j["planned"][0]["first_seconds"].is_null());
  }
  {  // a malformed target
    const auto [code, j] = run(variant("badtarget", [](YAML::Node& r) { r["target"] = "mug"; }), "badtarget");
    EXPECT_EQ(code, 2);
  }
}

TEST(RunCli, the_kinect_scene_registers_the_milk_and_reaches_it_over_the_segmented_table) {
  // The scene as shipped, but its planning bounded by steps on one thread, not by its clock budget and
  // settle: the same grasps on any machine, however slow.
  const fs::path shipped = fs::path(EIGENGRASP_SOURCE_DIR) / "datasets/scenes/kinect_milk";
  YAML::Node root = YAML::LoadFile((shipped / "run.yaml").string());
  root["cloud"] = (shipped / root["cloud"].as<std::string>()).string();
  root["models"] = (shipped / root["models"].as<std::string>()).string();
  root["plan"].remove("settle");
  root["plan"]["budget"] = 300;
  root["plan"]["max_steps"] = 12000;  // planned for physics (μ 0.6): most closings of the carton do not close at first
  root["plan"]["threads"] = 1;
  const fs::path dir = test::tempDir("run_kinect_scene");
  std::ofstream(dir / "run.yaml") << root;
  cli::RunArgs a;
  a.scene = (dir / "run.yaml").string();
  a.out = test::tempDir("run_kinect").string();
  a.no_render = true;
  a.seed = 4;  // --seed replaces the scene's plan.seed (1)
  ASSERT_EQ(cli::runCommand(a), 0);
  const auto j = result(a.out);
  EXPECT_EQ(j["planned"][0]["seed"], 4);
  EXPECT_GE(j["grasp"]["epsilon"].get<double>(), 0.01);  // the scene's plan.min_epsilon
  for (const auto& s : j["stages"]) EXPECT_EQ(s["status"], "ok") << s["name"] << ": " << s["reason"];
  // The round's first kept grasp came within its search, and from one of the pre-grasps it closed.
  const auto& round = j["planned"][0];
  ASSERT_TRUE(round["first_seconds"].is_number());
  EXPECT_GT(round["first_seconds"].get<double>(), 0.0);
  for (const auto& s : j["stages"]) {
    if (s["name"] == "plan") {
      EXPECT_LE(round["first_seconds"].get<double>(), s["seconds"].get<double>());
    }
  }
  EXPECT_GT(round["candidates"]["tried"].get<long>(),
            round["candidates"]["not_closed"].get<long>() + round["candidates"]["started_in_collision"].get<long>());
  EXPECT_EQ(j["target"], "milk");
  EXPECT_TRUE(j.contains("table"));  // from the plane
  bool milk = false;
  for (const auto& o : j["objects"]) {
    if (o["name"] != "milk") continue;
    milk = true;
    EXPECT_EQ(o["source"], "registration");
    // The model was cut from this very frame: its true pose in the camera frame is the identity.
    const auto& p = o["T_camera_object"];
    EXPECT_LT(Vec3(p["translation"][0], p["translation"][1], p["translation"][2]).norm(), 0.005);
    EXPECT_GT(std::abs(p["quaternion_wxyz"][0].get<double>()), std::cos(1.5 * M_PI / 180));  // within 3°
  }
  EXPECT_TRUE(milk);
  EXPECT_GE(j["objects"].size(), 3u);  // the milk and the other clusters as hulls (obstacles)
}
