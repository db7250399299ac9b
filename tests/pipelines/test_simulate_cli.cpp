// eigengrasp simulate, eval's sim_held column and run's plan.simulate, through the library and the CLI's
// commands: what each writes must agree with the simulation itself.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/eval.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/run.hpp"
#include "eigengrasp/pipelines/simulate.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
const fs::path kData = fs::path(EIGENGRASP_SOURCE_DIR) / "tests/pipelines/data";
}

TEST(SimulateCli, reports_each_grasp_as_the_simulation_finds_it) {
  const fs::path dir = test::tempDir("simulate_cli");
  cli::SimulateArgs a;
  a.grasps = (kData / "barrett_can_grasps.json").string();
  a.out = (dir / "sim.json").string();
  a.render = (dir / "held.png").string();
  a.export_mjcf = (dir / "sim.xml").string();
  const int code = cli::simulateCommand(a);
  std::ifstream f(a.out);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["format"], "eigengrasp.simulation/2");
  EXPECT_EQ(j["hand"], "barrett");
  EXPECT_EQ(j["protocol"], "force");
  EXPECT_DOUBLE_EQ(j["settings"]["force_n"].get<double>(), 1.0);
  ASSERT_EQ(j["grasps"].size(), 4u);
  // The same grasps through the library, one at a time: the file says what the simulation says.
  const HandModel hand = HandModel::load(test::datasets() / "hands/barrett/hand.yaml");
  const PlannedGrasps g = loadPlannedGrasps(a.grasps, hand);
  ASSERT_EQ(g.contacts.size(), g.size());  // the file's contacts, by link name
  for (const auto& cs : g.contacts) {
    EXPECT_FALSE(cs.empty());
    for (const auto& c : cs) EXPECT_NEAR(c.normal.norm(), 1.0, 0.01);
  }
  const Mesh can = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  const auto model = makeSimulationModel(hand, can, "soup_can", {});
  SimulationData data(*model);
  int held = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const SimResult r = simulateGrasp(
        *model, data, simGrasp(g.T_object_palm[i], g.grasp[i], g.contacts[i]));  // the balanced squeeze's contacts
    EXPECT_EQ(j["grasps"][i]["squeeze"]["recipe"], "balanced") << i;
    EXPECT_EQ(j["grasps"][i]["held"].get<bool>(), r.held()) << i;
    EXPECT_EQ(j["grasps"][i]["outcome"], toString(r.outcome)) << i;
    EXPECT_NEAR(j["grasps"][i]["translation_m"].get<double>(), r.translation, 1e-12) << i;
    if (!r.held() && r.failed_direction >= 0) {
      EXPECT_EQ(j["grasps"][i]["failed_direction"], pushDirectionName(r.failed_direction));
    }
    held += r.held();
  }
  EXPECT_EQ(j["summary"]["held"].get<int>(), held);
  EXPECT_EQ(code, held > 0 ? 0 : 1);
  EXPECT_GT(fs::file_size(dir / "held.png"), 1000u);
  std::ifstream x(dir / "sim.xml");
  const std::string xml((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find("<keyframe>"), std::string::npos);
  EXPECT_NE(xml.find("noslip_iterations=\"2\""), std::string::npos);
}

TEST(SimulateCli, a_stop_leaves_the_rest_unsimulated_and_says_so) {
  const HandModel hand = HandModel::load(test::datasets() / "hands/barrett/hand.yaml");
  const PlannedGrasps g = loadPlannedGrasps(kData / "barrett_can_grasps.json", hand);
  std::vector<SimGrasp> grasps;
  for (std::size_t i = 0; i < g.size(); ++i) grasps.push_back(simGrasp(g.T_object_palm[i], g.grasp[i], {}));
  SimulateOptions o;
  o.threads = 1;
  const Mesh can = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  const SimulateReport r = simulateGrasps(hand, can, "soup_can", grasps, o, TerminationCondition::stepLimit(2));
  EXPECT_EQ(r.run, 2);
  EXPECT_EQ(r.stopped, StopReason::Steps);
  const auto j = nlohmann::json::parse(simulationJson(r));
  EXPECT_EQ(j["grasps"][3]["outcome"], "not_run");
  EXPECT_EQ(j["summary"]["simulated"], 2);
}

// A trial's grasp planned again as runTrial plans it (one thread, the trial's seed, one grasp, the
// dataset's step limit, planner settings and shape), with its contacts: a trials file keeps the palm and
// posture only, and the balanced squeeze needs the contacts.
PlannedGrasp replanned(const Evaluator& ev, const EvalTrial& t,
                       std::function<GraspVerdict(const PlannedGrasp&)> accept = {}) {
  const EvalDataset& d = ev.dataset();
  PlannerOptions o;
  o.threads = 1, o.seed = static_cast<std::uint64_t>(t.seed), o.max_grasps = 1;
  applyPlanProfile(ev.profile(t), o);
  o.accept = std::move(accept);
  const PlanResult r =
      GraspPlanner(*ev.hand(t.hand), ev.plannedShape(t), o)
          .plan({}, TerminationCondition::stepLimit(d.max_steps) || TerminationCondition::solutions(1));
  EXPECT_FALSE(r.grasps.empty()) << r.reason;
  return r.grasps.empty() ? PlannedGrasp{} : r.grasps[0];
}

TEST(SimulateCli, eval_writes_sim_held_and_reads_it_back) {
  const fs::path dir = test::tempDir("eval_sim");
  std::ofstream(dir / "d.yaml") << "objects: [soup_can]\nhands: [barrett]\nsigmas: [none]\nbudget: 60\nmax_steps: "
                                   "20000\nseeds: 2\nsimulate: force\n";
  const EvalDataset d = loadEvalDataset(dir / "d.yaml");
  ASSERT_TRUE(d.simulate.has_value());
  EvalOptions o;
  o.out = dir / "out";
  o.workers = 1;
  o.report = false;
  runEval(d, o);
  const auto rows = readTrials(dir / "out/trials.csv");
  ASSERT_EQ(rows.size(), 2u);
  const HandModel hand = HandModel::load(test::datasets() / "hands/barrett/hand.yaml");
  const Mesh can = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  const auto model = makeSimulationModel(hand, can, "soup_can", {});
  SimulationData data(*model);
  const Evaluator ev(d);
  const auto trials = evalTrials(d);
  for (const auto& r : rows) {
    ASSERT_TRUE(r.found) << r.trial;
    ASSERT_TRUE(r.sim_held.has_value()) << r.trial;
    const auto t = std::find_if(trials.begin(), trials.end(), [&](const EvalTrial& x) { return x.id() == r.trial; });
    ASSERT_NE(t, trials.end()) << r.trial;
    const PlannedGrasp g = replanned(ev, *t);
    EXPECT_LT((g.T_object_palm.translation() - r.T_object_palm.translation()).norm(), 1e-6)
        << r.trial;  // the row's grasp (9 digits)
    const SimResult s = simulateGrasp(*model, data, simGrasp(g));
    EXPECT_EQ(*r.sim_held, s.held()) << r.trial;
    EXPECT_EQ(r.sim_outcome, toString(s.outcome));
    // The row carries the grasp's physics: where the closing starts, the squeeze and its forces.
    ASSERT_EQ(r.squeeze.size(), g.squeeze.posture.size()) << r.trial;
    EXPECT_LT((r.squeeze - g.squeeze.posture).cwiseAbs().maxCoeff(), 1e-6) << r.trial;
    EXPECT_LT((r.closing_start - g.squeeze.pre_grasp).cwiseAbs().maxCoeff(), 1e-6) << r.trial;
    EXPECT_EQ(r.squeeze_recipe, toString(g.squeeze.recipe));
    EXPECT_EQ(r.force_plan, toString(g.squeeze.status));
    EXPECT_NEAR(r.margin, g.squeeze.margin, 1e-6 * (1 + g.squeeze.margin));
    EXPECT_EQ(r.forces.size(), g.squeeze.forces.size());
  }
  // The report has the column and the plot's data.
  writeEvalReport(dir / "out", rows, &d);
  std::ifstream html(dir / "out/index.html");
  const std::string h((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(h.find("held in simulation"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out/held.dat"));
  // A trials.csv from before the simulation's columns reads as not simulated.
  std::ofstream(dir / "old.csv") << "trial,hand,object,sigma,seed,found,time_found_s,time_evaluated_s,epsilon,volume,"
                                    "steps,candidates,palm,posture,reached,reach_s,reach_status\n"
                                 << "barrett/soup_can/none/1,barrett,soup_can,none,1,0,1,1,0,0,10,1,,,,,\n";
  const auto old = readTrials(dir / "old.csv");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_FALSE(old[0].sim_held.has_value());
  EXPECT_EQ(old[0].squeeze.size(), 0);
}

TEST(SimulateCli, eval_validating_in_simulation_keeps_only_grasps_that_hold) {
  const fs::path dir = test::tempDir("eval_val");
  std::ofstream(dir / "d.yaml") << "objects: [soup_can]\nhands: [barrett]\nsigmas: [none]\nbudget: 60\nmax_steps: "
                                   "40000\nseeds: 2\nvalidate_in_simulation: true\n";
  const EvalDataset d = loadEvalDataset(dir / "d.yaml");
  EXPECT_EQ(d.simulate, SimProtocol::Force);
  const Evaluator ev(d);
  const HandModel hand = HandModel::load(test::datasets() / "hands/barrett/hand.yaml");
  const Mesh can = loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh;
  const auto model = makeSimulationModel(hand, can, "soup_can", {});
  SimulationData data(*model);
  for (const EvalTrial& t : evalTrials(d)) {
    const TrialRow r = runTrial(ev, t);
    ASSERT_TRUE(r.found) << r.trial;
    EXPECT_EQ(r.sim_held, true);
    // The same grasp planned again, filtered by an independent model, holds when simulated from scratch.
    const PlannedGrasp g = replanned(ev, t, heldInSimulation(model));
    EXPECT_LT((g.T_object_palm.translation() - r.T_object_palm.translation()).norm(), 1e-9) << r.trial;
    EXPECT_TRUE(simulateGrasp(*model, data, simGrasp(g)).held()) << r.trial;
  }
  std::ofstream(dir / "bad.yaml") << "objects: [soup_can]\nhands: [barrett]\nsimulate: sideways\n";
  EXPECT_THROW(loadEvalDataset(dir / "bad.yaml"), Error);
  std::ofstream(dir / "bad_on.yaml") << "objects: [soup_can]\nhands: [barrett]\nplan_on: voxels\n";
  EXPECT_THROW(loadEvalDataset(dir / "bad_on.yaml"), Error);
  std::ofstream(dir / "bad_mu.yaml") << "objects: [soup_can]\nhands: [barrett]\nclosure_friction: -1\n";
  EXPECT_THROW(loadEvalDataset(dir / "bad_mu.yaml"), Error);
  std::ofstream(dir / "hulls.yaml")
      << "objects: [soup_can]\nhands: [barrett]\nplan_on: hulls\nclosure_friction: 0.6\nmin_epsilon: 0.05\n";
  const EvalDataset h = loadEvalDataset(dir / "hulls.yaml");
  EXPECT_EQ(h.plan.plan_on, PlanOn::Hulls);
  EXPECT_EQ(h.plan.closure_friction, 0.6);
  EXPECT_EQ(h.plan.min_epsilon, 0.05);
  const Evaluator eh(h);
  const EvalTrial t0 = evalTrials(h)[0];
  // Physics is the default, overridden key by key; geometry plans on the mesh with the hand's frictions.
  EXPECT_EQ(h.plan_for, PlanFor::Physics);
  const PlanProfile physics = eh.profile(t0);
  EXPECT_EQ(physics.closure_friction, 0.6);
  EXPECT_EQ(physics.min_epsilon, 0.05);
  EXPECT_EQ(physics.plan_on, PlanOn::Hulls);
  std::ofstream(dir / "geometry.yaml")
      << "objects: [soup_can]\nhands: [barrett, panda_gripper]\nplan_for: geometry\nmin_epsilon: 0.01\n";
  const EvalDataset g = loadEvalDataset(dir / "geometry.yaml");
  const Evaluator eg(g);
  const PlanProfile geometry = eg.profile(evalTrials(g)[0]);
  EXPECT_EQ(geometry.closure_friction, 0.0);
  EXPECT_EQ(geometry.min_epsilon, 0.01);
  EXPECT_EQ(geometry.plan_on, PlanOn::Mesh);
  EXPECT_EQ(eg.plannedShape(evalTrials(g)[0]).get(), eg.mesh(evalTrials(g)[0]).get());
  std::ofstream(dir / "bad_for.yaml") << "objects: [soup_can]\nhands: [barrett]\nplan_for: fun\n";
  EXPECT_THROW(loadEvalDataset(dir / "bad_for.yaml"), Error);
  EXPECT_EQ(eh.plannedShape(t0)->numVertices(), simulatedShape(*eh.decomposition(t0)).numVertices());
  EXPECT_EQ(eh.plannedShape(t0).get(), eh.plannedShape(t0).get());  // made once
}

TEST(SimulateCli, run_with_plan_simulate_reaches_a_grasp_that_holds_or_says_none_held) {
  const fs::path dir = test::tempDir("run_sim");
  const fs::path src = test::datasets() / "scenes/tabletop";
  {  // the shipped scene with plan.simulate, its files by absolute path
    std::ifstream in(src / "run.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("plan: {budget: 1.0");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string("plan: {budget: 1.0").size(), "plan: {simulate: force, budget: 60, max_steps: 6000");
    for (const std::string key : {"camera: ", "image: ", "registry: "}) {
      const auto k = text.find("\n" + key);
      ASSERT_NE(k, std::string::npos) << key;
      text.insert(k + 1 + key.size(), (src / "").string());
    }
    std::ofstream(dir / "run.yaml") << text;
  }
  RunScene sc;
  const RunResult r = runScene(dir / "run.yaml", sc);
  ASSERT_EQ(sc.simulate, SimProtocol::Force);
  ASSERT_TRUE(r.ok() || r.outcome == RunOutcome::NoneHeld || r.outcome == RunOutcome::NoneApproachable ||
              r.outcome == RunOutcome::NoneReachable)
      << toString(r.outcome) << ": " << r.reason;
  const auto j = nlohmann::json::parse(runResultJson(r, sc));
  EXPECT_EQ(j["simulation"]["protocol"], "force");
  if (r.outcome == RunOutcome::NoneHeld) {
    EXPECT_GT(r.not_held, 0);
  }
  if (r.ok()) {  // the reached grasp holds when simulated again, from scratch
    const HandModel& hand = r.scene->arm->hand();
    const auto mesh = loadMesh(test::datasets() / "objects/mug/mesh.obj").mesh;
    const auto model = makeSimulationModel(hand, mesh, "mug", {});
    SimulationData data(*model);
    EXPECT_TRUE(simulateGrasp(*model, data, simGrasp(*r.chosenGrasp())).held());
  }
}
