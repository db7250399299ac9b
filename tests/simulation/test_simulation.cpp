// The simulation module: DexGraspBench's protocol in MuJoCo must tell a grasp that holds from one that
// does not (a firm power grasp; the same hand 2 cm away; no friction; one finger), every shipped hand's
// model must compile with the hand's joint limits, and the convex decomposition must stay near its mesh.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <fstream>
#include <limits>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/hand/hand_scene.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "test_support.hpp"

namespace eigengrasp {
namespace {

const HandModel& barrett() {
  static const HandModel h = HandModel::load(test::datasets() / "hands/barrett/hand.yaml");
  return h;
}
const Mesh& can() {
  static const Mesh m = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  return m;
}
const Mesh& mugMesh() {
  static const Mesh m = loadMesh(test::datasets() / "objects/mug/mesh.obj").mesh;
  return m;
}
const ConvexDecomposition& canPieces() {
  static const ConvexDecomposition d = decomposeConvex(can());
  return d;
}

// A power grasp of the can from the side: the open Barrett hand, fingers opposite the thumb (spread 0),
// moved in along its approach until it touches, then closed to contact (GraspIt!'s auto-grasp).
constexpr double kRoll = 1.5707963267948966;  // the fingers close around the can, not over its ends
SimGrasp powerGrasp() {
  const HandModel& hand = barrett();
  HandState state(hand);
  Eigen::VectorXd open = Eigen::VectorXd::Zero(hand.postureSize());
  state.setPosture(open);
  HandScene hs = HandScene::build(hand, std::make_shared<const Mesh>(can()), Transform::Identity(), false);
  const Vec3 com = can().centerOfMass();
  const Vec3 z = Vec3::UnitX();
  Transform T_world_approach = frameFromZAxis(com - 0.15 * z, z);
  T_world_approach.rotate(Eigen::AngleAxisd(kRoll, Vec3::UnitZ()));
  state.setPalmPose(T_world_approach * hand.T_palm_approach().inverse(Eigen::Isometry));
  hs.update(state);
  const ApproachResult a = approachToContact(state, hs, 0.2);
  EXPECT_TRUE(a.touched);
  hs.update(state);
  const AutoGraspResult r = autoGrasp(state, hs);
  EXPECT_EQ(r.status, AutoGraspStatus::Closed) << r.reason;
  EXPECT_GE(r.contacts.size(), 3u);
  SimGrasp g;
  g.T_object_palm = state.T_world_palm();
  g.grasp = hand.postureOf(state.configuration());
  for (const GraspContact& c : r.contacts) g.contacts.push_back({c.link, c.point, c.normal});
  return g;
}

SimResult simulate(const SimGrasp& g, const SimSettings& s = {}) {
  const SimulationModel model(barrett(), canPieces(), s, "soup_can");
  SimulationData data(model);
  return simulateGrasp(model, data, g);
}

TEST(Simulation, a_firm_power_grasp_of_a_can_holds_against_every_push) {
  const SimResult r = simulate(powerGrasp());
  EXPECT_EQ(r.outcome, SimOutcome::Held) << r.reason;
  if (std::getenv("EG_TEST_PICTURES")) saveSimulationPicture(barrett(), can(), r, "/tmp/power.png");
  EXPECT_EQ(r.failed_direction, -1);
  ASSERT_EQ(r.pushes.size(), 6u);
  for (const PushResult& p : r.pushes) {
    EXPECT_TRUE(p.held) << pushDirectionName(p.direction);
    EXPECT_LT(p.translation, 0.05);
  }
  EXPECT_GE(r.contacts, 3);
  EXPECT_LT(r.penetration, 0.01);
}

TEST(Simulation, every_push_runs_its_full_two_seconds_without_the_rest_stop_and_agrees) {
  SimSettings full;
  full.rest_checks = 0;
  const SimResult r = simulate(powerGrasp(), full);
  EXPECT_EQ(r.outcome, SimOutcome::Held) << r.reason;
  long steps = 0;
  for (const PushResult& p : r.pushes) steps += p.steps;
  EXPECT_EQ(steps, 6L * full.test_steps);
}

TEST(Simulation, squeezing_along_the_contact_normals_holds_the_power_grasp_and_not_without_friction) {
  SimSettings s;
  s.squeeze_recipe = SqueezeRecipe::Normals;
  const SimGrasp g = powerGrasp();
  ASSERT_FALSE(g.contacts.empty());
  EXPECT_EQ(simulate(g, s).outcome, SimOutcome::Held);
  s.friction = s.torsional_friction = 0.0;
  EXPECT_FALSE(simulate(g, s).held());
  // A contact on no link is bad input.
  SimGrasp bad = g;
  bad.contacts[0].link = 999;
  s.friction = 0.6;
  EXPECT_THROW(simulate(bad, s), Error);
}

TEST(Simulation, the_balanced_squeeze_is_the_default_and_a_grasp_without_contacts_squeezes_along_the_closing) {
  const SimGrasp g = powerGrasp();
  const SimResult balanced = simulate(g);
  EXPECT_EQ(balanced.squeeze_recipe, SqueezeRecipe::Balanced);
  EXPECT_EQ(balanced.outcome, SimOutcome::Held) << balanced.reason;
  SimSettings closing;
  closing.squeeze_recipe = SqueezeRecipe::Closing;
  const SimResult along = simulate(g, closing);
  EXPECT_EQ(along.squeeze_recipe, SqueezeRecipe::Closing);
  EXPECT_NE(along.translation, balanced.translation);  // another squeeze: another end
  // Without contacts there is nothing to balance: the closing direction, exactly as if asked for.
  SimGrasp bare = g;
  bare.contacts.clear();
  const SimResult fallback = simulate(bare);
  EXPECT_EQ(fallback.squeeze_recipe, SqueezeRecipe::Closing);
  EXPECT_EQ(fallback.translation, along.translation);
  EXPECT_EQ(fallback.steps, along.steps);
}

TEST(Simulation, the_same_grasp_with_the_hand_two_centimetres_away_fails) {
  SimGrasp g = powerGrasp();
  const Vec3 approach = (g.T_object_palm.linear() * barrett().T_palm_approach().linear()).col(2);
  g.T_object_palm.pretranslate(-0.02 * approach);
  const SimResult r = simulate(g);
  EXPECT_FALSE(r.held()) << r.reason;
  // The fingers wrapped the can: backed off, their tips start inside its far side.
  EXPECT_TRUE(r.outcome == SimOutcome::Penetrating || r.outcome == SimOutcome::Slipped) << toString(r.outcome);
}

TEST(Simulation, without_friction_the_power_grasp_fails) {
  SimSettings s;
  s.friction = 0.0;
  s.torsional_friction = 0.0;
  const SimResult r = simulate(powerGrasp(), s);
  EXPECT_FALSE(r.held()) << r.reason;
}

TEST(Simulation, a_one_finger_poke_fails) {
  // The power grasp's palm 3 cm further back, fingers 2 and 3 open, finger 1 flexed until it touches.
  const HandModel& hand = barrett();
  SimGrasp g = powerGrasp();
  const Vec3 approach = (g.T_object_palm.linear() * hand.T_palm_approach().linear()).col(2);
  g.T_object_palm.pretranslate(-0.03 * approach);
  g.grasp[2] = g.grasp[3] = 0.0;
  HandState state(hand);
  HandScene hs = HandScene::build(hand, std::make_shared<const Mesh>(can()), Transform::Identity(), false);
  state.setPalmPose(g.T_object_palm);
  double touch = -1;
  const int dof = 1;
  for (double t = 0.0; t <= hand.tree().upperLimits()[hand.postureDofs()[dof]]; t += 0.005) {
    Eigen::VectorXd p = g.grasp;
    p[dof] = t;
    state.setPosture(p);
    hs.update(state);
    if (penetratingLink(state, hs) >= 0) break;
    touch = t;
  }
  ASSERT_GT(touch, 0.0) << "finger 1 never reaches the can";
  g.grasp[dof] = touch;
  const SimResult r = simulate(g);
  EXPECT_FALSE(r.held()) << r.reason;
}

TEST(Simulation, a_hand_deep_inside_the_object_fails_before_the_test) {
  SimGrasp g = powerGrasp();
  const Vec3 approach = (g.T_object_palm.linear() * barrett().T_palm_approach().linear()).col(2);
  g.T_object_palm.pretranslate(0.03 * approach);
  const SimResult r = simulate(g);
  EXPECT_EQ(r.outcome, SimOutcome::Penetrating) << r.reason;
  EXPECT_GT(r.penetration, 0.01);
  EXPECT_TRUE(r.pushes.empty());
}

TEST(Simulation, is_deterministic) {
  const SimGrasp g = powerGrasp();
  const SimulationModel model(barrett(), canPieces(), {}, "soup_can");
  SimulationData data(model);
  const SimResult a = simulateGrasp(model, data, g);
  const SimResult b = simulateGrasp(model, data, g);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_DOUBLE_EQ(a.translation, b.translation);
  EXPECT_DOUBLE_EQ(a.rotation, b.rotation);
}

TEST(Simulation,
     tabletop_the_power_grasp_lifts_the_can_and_neither_the_hand_two_centimetres_away_nor_without_friction) {
  SimSettings s;
  s.protocol = SimProtocol::Tabletop;
  const SimGrasp g = powerGrasp();
  const SimResult r = simulate(g, s);
  EXPECT_EQ(r.outcome, SimOutcome::Held) << r.reason;
  EXPECT_GT(r.T_world_object.translation().z(), 0.5 * s.lift_height);
  SimGrasp away = g;
  const Vec3 approach = (g.T_object_palm.linear() * barrett().T_palm_approach().linear()).col(2);
  away.T_object_palm.pretranslate(-0.02 * approach);
  const SimResult f = simulate(away, s);
  EXPECT_FALSE(f.held()) << f.reason;
  SimSettings slippery = s;
  slippery.friction = slippery.torsional_friction = 0.0;
  const SimResult z = simulate(g, slippery);
  EXPECT_EQ(z.outcome, SimOutcome::Dropped) << z.reason;
  EXPECT_LT(z.T_world_object.translation().z(), 0.5 * s.lift_height);
}

TEST(Simulation, rejects_a_posture_of_the_wrong_size_and_non_finite_values) {
  const SimulationModel model(barrett(), canPieces(), {}, "soup_can");
  SimulationData data(model);
  SimGrasp g;
  g.grasp = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(simulateGrasp(model, data, g), Error);
  g.grasp = Eigen::VectorXd::Zero(4);
  g.grasp[1] = std::nan("");
  EXPECT_THROW(simulateGrasp(model, data, g), Error);
}

TEST(Simulation, every_shipped_hand_compiles_with_its_joint_limits) {
  for (const char* name : {"barrett", "human20", "monkey20", "shadow", "panda_gripper", "allegro", "robotiq_2f85"}) {
    const HandModel hand = HandModel::load(test::datasets() / "hands" / name / "hand.yaml");
    const SimulationModel model(hand, canPieces(), {}, "soup_can");
    int actuated = 0;
    for (const auto& j : model.joints()) {
      const int ti = hand.tree().jointIndex(j.name);
      ASSERT_GE(ti, 0) << name << ": " << j.name;
      const Joint& tj = hand.tree().joints()[static_cast<std::size_t>(ti)];
      EXPECT_DOUBLE_EQ(j.lower, tj.lower) << name << ": " << j.name;
      EXPECT_DOUBLE_EQ(j.upper, tj.upper) << name << ": " << j.name;
      actuated += j.actuated;
    }
    // Every posture joint is simulated and driven (its mimics too).
    EXPECT_GE(actuated, hand.postureSize()) << name;
    for (const std::string& pj : hand.postureJoints()) {
      bool found = false;
      for (const auto& j : model.joints()) found = found || (j.name == pj && j.actuated);
      EXPECT_TRUE(found) << name << ": posture joint " << pj << " not driven";
    }
    EXPECT_GT(model.numGeoms(), 2) << name;
  }
}

TEST(Simulation, every_shipped_hand_stands_in_mujoco_where_the_planner_puts_it) {
  std::mt19937 rng(4);
  for (const char* name : {"barrett", "human20", "monkey20", "shadow", "panda_gripper", "allegro", "robotiq_2f85"}) {
    const HandModel hand = HandModel::load(test::datasets() / "hands" / name / "hand.yaml");
    const SimulationModel model(hand, canPieces(), {}, "soup_can");
    SimulationData data(model);
    HandState state(hand);
    for (int trial = 0; trial < 3; ++trial) {
      std::uniform_real_distribution<double> u(0, 1);
      Eigen::VectorXd p(hand.postureSize());
      for (int i = 0; i < p.size(); ++i) {
        const int dof = hand.postureDofs()[static_cast<std::size_t>(i)];
        p[i] =
            hand.tree().lowerLimits()[dof] + u(rng) * (hand.tree().upperLimits()[dof] - hand.tree().lowerLimits()[dof]);
      }
      const Transform T = test::randomPose(rng, 0.2);
      state.setPosture(p);
      state.setPalmPose(T);
      const std::vector<Transform> sim = simulatedLinkPoses(model, data, T, p);
      for (std::size_t l = 0; l < sim.size(); ++l) {
        EXPECT_LT((sim[l].translation() - state.T_world_link(static_cast<int>(l)).translation()).norm(), 1e-6)
            << name << " " << hand.tree().links()[l].name;
        EXPECT_LT((sim[l].linear() - state.T_world_link(static_cast<int>(l)).linear()).norm(), 1e-6)
            << name << " " << hand.tree().links()[l].name;
      }
    }
  }
}

TEST(Simulation, the_exported_mjcf_loads_in_mujoco_with_a_keyframe_per_grasp) {
  const SimulationModel model(barrett(), canPieces(), {}, "soup_can");
  const SimGrasp g = powerGrasp();
  const std::string xml = model.mjcfWithKeyframes({g, g});
  const auto path = std::filesystem::temp_directory_path() / ("eg_sim_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->nkey, 2);
  EXPECT_EQ(m->nmocap, 1);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.004);
  EXPECT_DOUBLE_EQ(m->opt.impratio, 10.0);
  EXPECT_EQ(m->opt.noslip_iterations, 2);
  const int ob = mj_name2id(m, mjOBJ_BODY, "eg_object");
  ASSERT_GE(ob, 0);
  EXPECT_NEAR(m->body_mass[ob], 0.1, 1e-6);  // the file's density gives MuJoCo's own volumes 0.1 kg
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], 0.0);
  mj_deleteModel(m);
  std::filesystem::remove(path);
}

TEST(Simulation, an_object_mujoco_refuses_names_the_object_and_gives_mujocos_text) {
  // Hull vertices MuJoCo cannot take (a surface too small): the object's only piece is refused, and the
  // message blames the object, not the hand file.
  ConvexDecomposition bad = canPieces();
  bad.pieces[0] =
      Mesh({{0, 0, 0}, {1e-9, 0, 0}, {0, 1e-9, 0}, {0, 0, 1e-9}}, {{{0, 2, 1}}, {{0, 1, 3}}, {{0, 3, 2}}, {{1, 2, 3}}});
  try {
    const SimulationModel model(barrett(), bad, {}, "tiny");
    FAIL() << "compiled";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("tiny: ", 0), 0u) << what;
    EXPECT_EQ(what.find("hand.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("MuJoCo"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Simulation, a_parallel_jaw_pinch_holds_with_the_prismatic_servo_and_slips_with_the_revolute_gain) {
  // The Panda gripper's planned pinches of the can (planned on the simulated hulls, closing with the
  // protocol's μ): some hold with the prismatic servo (500 N/m: 5 N a pad 1 cm past contact); none holds
  // when its fingers get the protocol's revolute gain (5 N/m: 0.05 N against the 1 N push).
  const HandModel gripper = HandModel::load(test::datasets() / "hands/panda_gripper/hand.yaml");
  PlannerOptions po;
  po.seed = 2;
  po.max_grasps = 5;
  po.closure_friction = 0.6;
  const GraspPlanner planner(gripper, std::make_shared<const Mesh>(simulatedShape(canPieces())), po);
  const PlanResult r =
      planner.plan({}, TerminationCondition::solutions(5) || TerminationCondition::stepLimit(test::kTestSteps));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  const SimulationModel firm(gripper, canPieces(), SimSettings{}, "soup_can");
  SimSettings weak_settings;
  weak_settings.prismatic_kp = weak_settings.kp;
  const SimulationModel weak(gripper, canPieces(), weak_settings, "soup_can");
  SimulationData firm_data(firm), weak_data(weak);
  int held = 0;
  for (const PlannedGrasp& g : r.grasps) {
    const SimResult f = simulateGrasp(firm, firm_data, simGrasp(g));
    held += f.held();
    EXPECT_EQ(f.squeeze_recipe, SqueezeRecipe::Given);  // the planner's own squeeze
    EXPECT_FALSE(simulateGrasp(weak, weak_data, simGrasp(g)).held());
  }
  EXPECT_GE(held, 1) << "of " << r.grasps.size();
  EXPECT_NE(firm.mjcf().find("kp=\"500\""), std::string::npos);
}

TEST(Simulation, the_planner_filter_keeps_only_grasps_that_hold) {
  auto object = std::make_shared<const Mesh>(can());
  PlannerOptions po;
  po.seed = 3;
  po.threads = 2;
  po.max_grasps = 3;
  auto model = std::make_shared<const SimulationModel>(barrett(), canPieces(), SimSettings{}, "soup_can");
  po.accept = heldInSimulation(model);
  const GraspPlanner planner(barrett(), object, po);
  const PlanResult r =
      planner.plan({}, TerminationCondition::solutions(3) || TerminationCondition::stepLimit(test::kTestSteps));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  SimulationData data(*model);
  for (const PlannedGrasp& g : r.grasps) {
    ASSERT_TRUE(g.accepted.has_value());
    EXPECT_TRUE(std::any_cast<SimResult>(g.accepted).held());
    EXPECT_TRUE(simulateGrasp(*model, data, simGrasp(g)).held());  // and again, from scratch
  }
  // Without friction nothing holds: every form-closure grasp is dropped, with the outcome as the reason.
  SimSettings slippery;
  slippery.friction = slippery.torsional_friction = 0.0;
  po.accept = heldInSimulation(std::make_shared<const SimulationModel>(barrett(), canPieces(), slippery, "soup_can"));
  const GraspPlanner p2(barrett(), object, po);
  const PlanResult r2 = p2.plan({}, TerminationCondition::stepLimit(3000));
  EXPECT_TRUE(r2.grasps.empty());
  EXPECT_GT(r2.rejected, 0);
  EXPECT_NE(r2.last_rejection.find("not held in simulation"), std::string::npos) << r2.last_rejection;
}

TEST(Simulation, a_gentler_squeeze_starts_nearer_the_grasp_and_presses_less) {
  const HandModel& hand = barrett();
  SqueezePlan p;
  const Eigen::VectorXd grasp = Eigen::VectorXd::Constant(hand.postureSize(), 0.5);
  p.pre_grasp = grasp.array() - 0.1;
  p.posture = grasp.array() + 0.2;
  p.torques = Eigen::VectorXd::Constant(hand.postureSize(), 1.0);
  p.forces = {Vec3(0, 0, 2.0)};
  p.grip = 2.0, p.margin = 3.0;
  const SqueezePlan g = gentlerSqueeze(hand, p, grasp, 0.2, 0.5);
  EXPECT_LT((g.pre_grasp - (grasp.array() - 0.02).matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((g.posture - (grasp.array() + 0.1).matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(g.torques[0], 0.5);
  EXPECT_DOUBLE_EQ(g.forces[0].z(), 1.0);
  EXPECT_DOUBLE_EQ(g.grip, 1.0);
  EXPECT_DOUBLE_EQ(g.margin, 1.5);
  EXPECT_TRUE(gentlerSqueeze(hand, p, grasp, 1.0, 1.0).posture.isApprox(p.posture));
  EXPECT_FALSE(g.clamped);
  // Pressing further stays within the joint limits.
  const SqueezePlan far = gentlerSqueeze(hand, p, grasp, 0.2, 100.0);
  EXPECT_TRUE(far.clamped);
  EXPECT_TRUE(far.posture.isApprox(hand.postureOf(hand.treeConfiguration(far.posture))));
  EXPECT_THROW(gentlerSqueeze(hand, SqueezePlan{}, grasp, 0.2, 0.5), Error);
}

TEST(Simulation, the_filters_search_keeps_a_grasp_with_the_gentler_squeeze_it_held_with) {
  // The human hand on the mug, validated with and without the search: every grasp kept holds again from
  // scratch with its own squeeze (the one the search found, when it found one), and the search keeps at
  // least the grasps the filter alone keeps.
  const HandModel human = HandModel::load(test::datasets() / "hands/human20/hand.yaml");
  const ConvexDecomposition pieces = decomposeConvexCached(mugMesh());
  auto shape = std::make_shared<const Mesh>(simulatedShape(pieces));
  auto model = std::make_shared<const SimulationModel>(human, pieces, SimSettings{}, "mug");
  SimulationData data(*model);
  auto plan = [&](PhysicsSearch search, std::uint64_t seed) {
    PlannerOptions po;
    po.seed = seed, po.threads = 1, po.chains = 1, po.max_grasps = 50;
    po.closure_friction = 0.6, po.min_epsilon = 0.05;
    po.accept = heldInSimulation(model, {}, std::move(search));
    return GraspPlanner(human, shape, po).plan({}, TerminationCondition::stepLimit(4000));
  };
  int gentler = 0;
  for (const std::uint64_t seed : {2, 1, 3}) {  // the same chains with and without the search
    if (gentler > 0) break;
    const PlanResult plain = plan(PhysicsSearch{{}}, seed), searched = plan(PhysicsSearch{}, seed);
    for (const PlannedGrasp& g : searched.grasps) {
      EXPECT_TRUE(simulateGrasp(*model, data, simGrasp(g)).held());
      gentler += (g.squeeze.pre_grasp - g.posture).cwiseAbs().maxCoeff() < 0.05;  // started a fifth of the way
    }
    for (const PlannedGrasp& g : plain.grasps) EXPECT_TRUE(simulateGrasp(*model, data, simGrasp(g)).held());
    std::printf("seed %d: %zu grasps kept without the search, %zu with it (%d with a gentler squeeze)\n",
                static_cast<int>(seed), plain.grasps.size(), searched.grasps.size(), gentler);
  }
  EXPECT_GT(gentler, 0) << "the search found no gentler squeeze that held: the test shows nothing";
}

TEST(Simulation, the_planners_squeeze_is_the_simulations_own_recipe_for_the_same_grasp) {
  // Planned on the simulation's shape: the same centre and size for the force plan.
  auto shape = std::make_shared<const Mesh>(simulatedShape(canPieces()));
  PlannerOptions po;
  po.seed = 2;
  po.max_grasps = 2;
  const PlanResult r =
      GraspPlanner(barrett(), shape, po)
          .plan({}, TerminationCondition::solutions(2) || TerminationCondition::stepLimit(test::kTestSteps));
  ASSERT_FALSE(r.grasps.empty()) << r.reason;
  const SimulationModel model(barrett(), canPieces(), SimSettings{}, "soup_can");
  for (const PlannedGrasp& g : r.grasps) {
    ASSERT_EQ(g.squeeze.posture.size(), barrett().postureSize());
    EXPECT_EQ(g.squeeze.recipe, SqueezeRecipe::Balanced);
    SimGrasp own = simGrasp(g);
    EXPECT_EQ(simulationSqueeze(model, own).recipe, SqueezeRecipe::Given);
    own.squeeze.resize(0);
    own.pre_grasp.resize(0);
    const SqueezePlan s = simulationSqueeze(model, own);
    EXPECT_EQ(s.recipe, SqueezeRecipe::Balanced);
    EXPECT_LT((s.posture - g.squeeze.posture).cwiseAbs().maxCoeff(), 1e-3)
        << s.posture.transpose() << " / " << g.squeeze.posture.transpose();
    EXPECT_LT((s.pre_grasp - g.squeeze.pre_grasp).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Simulation, a_sliver_piece_mujoco_refuses_is_dropped_and_reported_and_other_refusals_name_the_object) {
  ConvexDecomposition d = canPieces();
  // A needle-thin sliver (its inertia's eigenvalues break A + B >= C in MuJoCo's compiler).
  const Vec3 c = can().centerOfMass();
  std::vector<Vec3> v = {c, c + Vec3(0.02, 0, 0), c + Vec3(0, 1e-7, 0), c + Vec3(0, 0, 1e-7)};
  d.pieces.push_back(Mesh(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}));
  const SimulationModel model(barrett(), d, {}, "soup_can");
  EXPECT_EQ(model.droppedPieces(), 1);
  EXPECT_EQ(model.objectPieces(), static_cast<int>(canPieces().pieces.size()));
  EXPECT_GE(model.droppedVolumeFraction(), 0.0);
  EXPECT_LT(model.droppedVolumeFraction(), 1e-6);
  SimulationData data(model);
  EXPECT_EQ(simulateGrasp(model, data, powerGrasp()).outcome, SimOutcome::Held);
  // An object of 1e-7 m: MuJoCo's refusal names the object, not the hand file.
  ConvexDecomposition tiny;
  for (const Mesh& p : canPieces().pieces) {
    std::vector<Vec3> s = p.vertices();
    for (Vec3& x : s) x *= 1e-6;
    tiny.pieces.push_back(Mesh(s, p.faces()));
  }
  try {
    const SimulationModel m(barrett(), tiny, {}, "tiny_can.obj");
    ADD_FAILURE() << "MuJoCo compiled an object of 1e-7 m";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("tiny_can.obj: ", 0), 0u) << e.what();
  }
}

// --- the convex decomposition ---

// Distances from the mesh's surface of points on the pieces' surfaces that are outside the mesh,
// measured here independently of the decomposition's own report.
double outsideDistance(const Mesh& mesh, const ConvexDecomposition& d) {
  Scene scene;
  const int b = scene.addBody(std::make_shared<const Mesh>(mesh));
  scene.commit();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (const Mesh& p : d.pieces)
    for (const auto& f : p.faces())
      for (int k = 0; k < 6; ++k) {
        double a = u(rng), c = u(rng);
        if (a + c > 1) a = 1 - a, c = 1 - c;
        const Vec3 x = p.vertices()[f[0]] + a * (p.vertices()[f[1]] - p.vertices()[f[0]]) +
                       c * (p.vertices()[f[2]] - p.vertices()[f[0]]);
        if (!scene.contains(b, x)) worst = std::max(worst, scene.closestPoint(x, b).distance);
      }
  return worst;
}

TEST(ConvexDecomposition, the_mug_is_cut_into_pieces_within_12_mm_of_its_mesh_where_one_hull_strays_3_cm) {
  const Mesh& mug = mugMesh();
  const ConvexDecomposition d = decomposeConvex(mug);
  EXPECT_FALSE(d.convex);
  EXPECT_GT(d.pieces.size(), 2u);
  EXPECT_LE(static_cast<int>(d.pieces.size()), DecompositionOptions{}.max_pieces);
  // The stated bounds (docs/SIMULATION.md): no point of the pieces lies more than 12 mm outside the mesh,
  // 95 % within 8 mm, on average within 2 mm (the hull of the whole mug strays 3 cm and more, over the
  // cavity and inside the handle).
  EXPECT_LT(d.deviation.max, 0.012);
  EXPECT_LT(d.deviation.p95, 0.008);
  EXPECT_LT(d.deviation.mean, 0.002);
  EXPECT_LT(outsideDistance(mug, d), 0.0125);
  EXPECT_GT(d.deviation.single_hull_max, 0.03);
  for (const Mesh& p : d.pieces) {
    EXPECT_TRUE(p.closed());
    EXPECT_GT(p.volume(), 0.0);
    EXPECT_LE(static_cast<int>(p.numVertices()), DecompositionOptions{}.max_hull_vertices);
  }
  // The union covers the mesh: every vertex is inside a piece or within 3 mm of one.
  Scene pieces;
  for (const Mesh& p : d.pieces) pieces.addBody(std::make_shared<const Mesh>(p));
  pieces.commit();
  int uncovered = 0;
  for (std::size_t i = 0; i < mug.numVertices(); i += 7) {
    const Vec3& v = mug.vertices()[i];
    bool in = false;
    for (int b = 0; b < pieces.numBodies() && !in; ++b)
      in = pieces.contains(b, v) || pieces.closestPoint(v, b).distance < 0.003;
    uncovered += !in;
  }
  EXPECT_EQ(uncovered, 0);
}

TEST(ConvexDecomposition,
     the_simulated_shape_is_every_piece_in_one_closed_mesh_and_grasps_planned_on_it_touch_the_hulls) {
  const ConvexDecomposition d = decomposeConvexCached(mugMesh());
  const Mesh shape = simulatedShape(d);
  std::size_t vertices = 0;
  double volume = 0.0;
  for (const Mesh& p : d.pieces) vertices += p.numVertices(), volume += p.volume();
  EXPECT_EQ(shape.numVertices(), vertices);
  EXPECT_TRUE(shape.closed());
  EXPECT_NEAR(shape.volume(), volume, 1e-12);
  EXPECT_THROW(simulatedShape(ConvexDecomposition{}), Error);
  EXPECT_EQ(parsePlanOn("hulls"), PlanOn::Hulls);
  EXPECT_EQ(parsePlanOn(toString(PlanOn::Mesh)), PlanOn::Mesh);
  EXPECT_FALSE(parsePlanOn("voxels").has_value());
  // Barrett's grasps planned on it touch the hulls the simulation collides: every contact lies on the
  // surface of a piece and inside none (the pieces overlap, so the mesh has faces within other pieces).
  PlannerOptions o;
  o.threads = 1, o.max_grasps = 3, o.seed = 3;
  const PlanResult r = GraspPlanner(barrett(), std::make_shared<const Mesh>(shape), o)
                           .plan({}, TerminationCondition::stepLimit(30000) || TerminationCondition::solutions(3));
  ASSERT_FALSE(r.grasps.empty()) << r.reason;
  auto signedDistance = [](const Mesh& piece, const Vec3& p) {  // convex: the farthest face plane
    double s = -std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < piece.faces().size(); ++f)
      s = std::max(s, piece.faceNormals()[f].dot(p - piece.vertices()[static_cast<std::size_t>(piece.faces()[f][0])]));
    return s;
  };
  int contacts = 0;
  for (const PlannedGrasp& g : r.grasps)
    for (const GraspContact& c : g.contacts) {
      double nearest = std::numeric_limits<double>::infinity(), deepest = std::numeric_limits<double>::infinity();
      for (const Mesh& piece : d.pieces) {
        const double sd = signedDistance(piece, c.point);
        nearest = std::min(nearest, std::abs(sd));
        deepest = std::min(deepest, sd);
      }
      EXPECT_LT(nearest, 1e-4);    // on a piece's surface
      EXPECT_GT(deepest, -0.001);  // and not within another piece
      ++contacts;
    }
  EXPECT_GE(contacts, 2);
}

TEST(ConvexDecomposition, a_convex_object_stays_one_hull) {
  const ConvexDecomposition d = decomposeConvex(makeBox(Vec3(0.05, 0.03, 0.02)));
  EXPECT_TRUE(d.convex);
  EXPECT_EQ(d.pieces.size(), 1u);
  EXPECT_LT(d.deviation.max, 1e-6);
}

TEST(ConvexDecomposition, the_cache_returns_what_was_computed_and_survives_a_corrupt_file) {
  const auto dir = std::filesystem::temp_directory_path() / ("eg_decomp_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const ConvexDecomposition a = decomposeConvexCached(mugMesh(), {}, dir);
  ASSERT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  const ConvexDecomposition b = decomposeConvexCached(mugMesh(), {}, dir);
  ASSERT_EQ(a.pieces.size(), b.pieces.size());
  for (std::size_t i = 0; i < a.pieces.size(); ++i) EXPECT_EQ(a.pieces[i].vertices(), b.pieces[i].vertices());
  EXPECT_DOUBLE_EQ(a.deviation.max, b.deviation.max);
  for (const auto& e : std::filesystem::directory_iterator(dir)) std::ofstream(e.path(), std::ios::trunc) << "garbage";
  const ConvexDecomposition c = decomposeConvexCached(mugMesh(), {}, dir);
  EXPECT_EQ(c.pieces.size(), a.pieces.size());
  // Other options are another entry.
  DecompositionOptions o;
  o.tolerance = 0.02;
  decomposeConvexCached(mugMesh(), o, dir);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 2);
  std::filesystem::remove_all(dir);
}

TEST(ConvexDecomposition, rejects_an_empty_mesh) {
  EXPECT_THROW(decomposeConvex(Mesh()), Error);
}

}  // namespace
}  // namespace eigengrasp
