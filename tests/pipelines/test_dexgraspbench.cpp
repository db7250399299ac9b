// DexGraspBench's layout in and out: our grasps written in it read back as the same grasps, hold as they
// are given, and drop with the palm 3 cm back or without their squeeze (the protocol's controls); bad
// files name the key.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/dexgraspbench.hpp"
#include "eigengrasp/pipelines/simulate.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "test_support.hpp"

namespace eigengrasp {
namespace {

// Allegro: an MJCF hand, whose root frame is its description's world frame. (Barrett's power grasps of
// the can are cages that still hold 3 cm back: the control is meant for grasps that press with their
// fingertips, as DexGraspBench's.)
const HandModel& hand() {
  static const HandModel h = HandModel::load(test::datasets() / "hands/allegro/hand.yaml");
  return h;
}
const Mesh& can() {
  static const Mesh m = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  return m;
}

// The planner's grasps of the can (ten: a wrap with the thumb still cages now and then 3 cm back), planned
// on the simulation's shape with the protocol's friction.
const std::vector<SimGrasp>& planned() {
  static const std::vector<SimGrasp> grasps = [] {
    PlannerOptions po;
    po.seed = 1;
    po.max_grasps = 10;
    po.closure_friction = 0.6;
    po.min_epsilon = 0.05;
    auto shape = std::make_shared<const Mesh>(simulatedShape(decomposeConvexCached(can())));
    const PlanResult r =
        GraspPlanner(hand(), shape, po)
            .plan({}, TerminationCondition::solutions(10) || TerminationCondition::stepLimit(test::kTestSteps));
    std::vector<SimGrasp> out;
    for (const PlannedGrasp& g : r.grasps) out.push_back(simGrasp(g));
    return out;
  }();
  return grasps;
}

SimulateReport simulateText(const std::string& text) {
  return simulateDexGraspBench(hand(), can(), "soup_can", parseDexGraspBench(text, "test.json"), "test.json", {});
}

TEST(DexGraspBench, our_grasps_in_their_layout_read_back_as_the_same_grasps) {
  ASSERT_GE(planned().size(), 2u);
  const std::string text = dexGraspBenchJson(hand(), planned());
  const nlohmann::json j = nlohmann::json::parse(text);
  // Every moving joint of the tree, and 7 root values before them.
  ASSERT_EQ(j["grasps"].size(), planned().size());
  EXPECT_EQ(j["grasps"][0]["grasp_qpos"].size(), 7 + j["joint_names"].size());
  const std::vector<SimGrasp> back = dexGraspBenchSimGrasps(parseDexGraspBench(text, "test.json"), hand(), "test.json");
  ASSERT_EQ(back.size(), planned().size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_LT((back[i].T_object_palm.matrix() - planned()[i].T_object_palm.matrix()).cwiseAbs().maxCoeff(), 1e-9) << i;
    EXPECT_LT((back[i].grasp - planned()[i].grasp).cwiseAbs().maxCoeff(), 1e-9) << i;
    EXPECT_LT((back[i].pre_grasp - planned()[i].pre_grasp).cwiseAbs().maxCoeff(), 1e-9) << i;
    EXPECT_LT((back[i].squeeze - planned()[i].squeeze).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  // The batched top-level form (their NumPy dict's) reads as the listed one.
  nlohmann::json batched = {{"joint_names", j["joint_names"]}};
  for (const char* k : {"pregrasp_qpos", "grasp_qpos", "squeeze_qpos", "obj_scale", "obj_pose"}) {
    batched[k] = nlohmann::json::array();
    for (const auto& g : j["grasps"]) batched[k].push_back(g[k]);
  }
  const std::vector<SimGrasp> b =
      dexGraspBenchSimGrasps(parseDexGraspBench(batched.dump(), "batched.json"), hand(), "batched.json");
  ASSERT_EQ(b.size(), back.size());
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_EQ(b[i].squeeze, back[i].squeeze);
}

TEST(DexGraspBench, grasps_hold_as_given_and_drop_three_centimetres_back_or_without_their_squeeze) {
  ASSERT_GE(planned().size(), 2u);
  nlohmann::json j = nlohmann::json::parse(dexGraspBenchJson(hand(), planned()));
  const SimulateReport given = simulateText(j.dump());
  ASSERT_GT(given.held, 0) << "none of the planned grasps held as given";
  for (const SimResult& r : given.results) EXPECT_EQ(r.squeeze_recipe, SqueezeRecipe::Given);
  // The controls, on the grasps that held: the palm 3 cm back along its approach, and no squeeze
  // (pre-grasp = squeeze = grasp).
  nlohmann::json back = j, bare = j;
  back["grasps"] = bare["grasps"] = nlohmann::json::array();
  std::vector<std::size_t> held;
  for (std::size_t i = 0; i < given.results.size(); ++i) {
    if (!given.results[i].held()) continue;
    held.push_back(i);
    const Vec3 approach = (planned()[i].T_object_palm.linear() * hand().T_palm_approach().linear()).col(2);
    nlohmann::json moved = j["grasps"][i];
    for (const char* k : {"pregrasp_qpos", "grasp_qpos", "squeeze_qpos"})
      for (int a = 0; a < 3; ++a) moved[k][a] = moved[k][a].get<double>() - 0.03 * approach[a];
    back["grasps"].push_back(moved);
    nlohmann::json flat = j["grasps"][i];
    flat["pregrasp_qpos"] = flat["squeeze_qpos"] = flat["grasp_qpos"];
    bare["grasps"].push_back(flat);
  }
  const SimulateReport moved = simulateText(back.dump()), unsqueezed = simulateText(bare.dump());
  // Without its squeeze no grasp holds: servos at contact press with no force.
  for (std::size_t k = 0; k < held.size(); ++k)
    EXPECT_FALSE(unsqueezed.results[k].held()) << "grasp " << held[k] << " held without its squeeze";
  // 3 cm back, most drop: a finger that closes on air, or meets the object off its planned contact. (A
  // wrap of the can by all four fingers still cages it 3 cm back now and then: DexGraspBench's figure for
  // BODex's fingertip grasps is 2-3 % held.)
  std::printf("%zu of %zu grasps held as given; 3 cm back %d held, without the squeeze %d\n", held.size(),
              given.results.size(), moved.held, unsqueezed.held);
  EXPECT_LE(3 * moved.held, static_cast<int>(held.size())) << moved.held << " of " << held.size() << " held 3 cm back";
}

TEST(DexGraspBench, bad_files_name_the_key) {
  ASSERT_FALSE(planned().empty());
  const nlohmann::json good = nlohmann::json::parse(dexGraspBenchJson(hand(), {planned()[0]}));
  auto message = [](const nlohmann::json& j) -> std::string {
    try {
      dexGraspBenchSimGrasps(parseDexGraspBench(j.dump(), "bad.json"), hand(), "bad.json");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(good), "");
  nlohmann::json j = good;
  j["grasps"][0]["grasp_qpos"].erase(0);
  EXPECT_NE(message(j).find("grasps[0].grasp_qpos"), std::string::npos) << message(j);
  j = good;
  j["joint_names"][1] = "no_such_joint";
  EXPECT_NE(message(j).find("joint_names[1]"), std::string::npos) << message(j);
  j = good;
  j["grasps"][0]["squeeze_qpos"][3] = 2.0;  // |q| = √5
  EXPECT_NE(message(j).find("squeeze_qpos"), std::string::npos) << message(j);
  j = good;
  j["grasps"][0]["pregrasp_qpos"][0] = 10.0;  // the root 10 m from the object
  EXPECT_NE(message(j).find("pregrasp_qpos"), std::string::npos) << message(j);
  j = good;
  j["grasps"][0]["squeze_qpos"] = j["grasps"][0]["squeeze_qpos"];
  EXPECT_NE(message(j).find("squeze_qpos"), std::string::npos) << message(j);
  j = good;
  j["grasps"][0]["obj_scale"] = -1.0;
  EXPECT_NE(message(j).find("obj_scale"), std::string::npos) << message(j);
  j = good;
  j["grasps"][0].erase("squeeze_qpos");
  EXPECT_NE(message(j).find("squeeze_qpos: missing"), std::string::npos) << message(j);
  // Our writer refuses a grasp without its three postures.
  SimGrasp bare = planned()[0];
  bare.squeeze.resize(0);
  EXPECT_THROW(dexGraspBenchJson(hand(), {bare}), Error);
}

}  // namespace
}  // namespace eigengrasp
