#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <atomic>
#include <numbers>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"
#include "eigengrasp/planning/simulated_annealing.hpp"
#include "hand_fixtures.hpp"

using namespace eigengrasp;

using test::human;
using test::mug;

TEST(SearchSpace, wrist_values_round_trip_and_aim_the_approach_axis) {
  const GraspSearchSpace space(human(), mug()->bounds());
  EXPECT_EQ(space.variables().size(), 2u + 6u);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> v;
    for (const auto& var : space.variables()) v.push_back(var.min + u(rng) * var.range());
    const Transform T = space.T_object_palm(v, human().T_palm_approach());
    const Vec3 z = (T * human().T_palm_approach()).linear().col(2);
    const double th = v[5], ph = v[6];
    EXPECT_LT((z - Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))).norm(), 1e-12);
    const std::vector<double> w = space.wristValues(T, human().T_palm_approach());
    std::vector<double> back(v.begin(), v.begin() + 2);
    back.insert(back.end(), w.begin(), w.end());
    EXPECT_TRUE(space.T_object_palm(back, human().T_palm_approach()).isApprox(T, 1e-9)) << "trial " << trial;
  }
}

TEST(SearchSpace, targets_are_checked) {
  GraspSearchSpace space(human(), mug()->bounds());
  space.setTarget("a1", 1.0, 0.5);
  space.setTarget("EG2", -1.0, 0.9);  // the eigengrasp's own name works too
  space.setTarget("roll", 7.0, 1.0);  // circular: wrapped into [−π, π)
  EXPECT_NEAR(space.variables()[space.index("roll")].target.value, 7.0 - 2 * std::numbers::pi, 1e-12);
  EXPECT_TRUE(space.variables()[1].target.active);
  EXPECT_THROW(space.setTarget("a9", 0.0, 0.5), Error);
  EXPECT_THROW(space.setTarget("a1", 0.0, 1.5), Error);
  EXPECT_THROW(space.setTarget("a1", 0.0, -0.1), Error);
  EXPECT_THROW(space.setTarget("a1", 99.0, 0.5), Error);
  EXPECT_THROW(space.setTarget("theta", 4.0, 0.5), Error);
  EXPECT_THROW(space.setTarget("x", std::nan(""), 0.5), Error);
  try {
    space.setTarget("wrist_yaw", 0.0, 0.5);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("known: a1, a2, x, y, z, theta, phi, roll"), std::string::npos) << e.what();
  }
}

TEST(Energy, contact_energy_grows_as_the_hand_backs_away_and_legality_sees_penetration) {
  const HandScene hs = HandScene::build(human(), mug(), Transform::Identity(), false);
  const GraspEnergy energy(human(), hs.scene, hs.object, mug()->centerOfMass(), mug()->maxRadius(), EnergyType::Contact);
  HandState state(human());
  state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
  const Vec3 z = Vec3::UnitY();
  double previous = -1.0;
  for (double standoff : {0.01, 0.02, 0.05, 0.2}) {
    const RayHit hit = hs.scene.castRay({mug()->centerOfMass() - z, z, 0.0, 2.0}, hs.object);
    state.setPalmPose(frameFromZAxis(hit.point - standoff * z, z) * human().T_palm_approach().inverse());
    EXPECT_TRUE(energy.legal(state)) << standoff;
    const double e = energy.contactEnergy(state);
    EXPECT_GT(e, previous) << standoff;
    previous = e;
  }
  EXPECT_GT(previous, 150.0);  // mm: 20 cm away
  state.setPalmPose(makeTransform(mug()->centerOfMass() + Vec3(0.09, 0, 0), Mat3::Identity()));  // palm inside the mug
  EXPECT_FALSE(energy.legal(state));
  EXPECT_FALSE(energy.evaluate(state).legal);
  state.setPalmPose(makeTransform(Vec3(1, 1, 1), Mat3::Identity()));
  EXPECT_EQ(energy.potentialQualityEnergy(state), 1.0);  // nothing near: GraspIt!'s "no quality"
}

TEST(Energy, distance_hints_change_the_speed_not_the_answer) {
  // A walk of small and large moves near the mug: every energy with the per-chain data equals the energy
  // without it, for all three energies.
  const HandScene hs = HandScene::build(human(), mug(), Transform::Identity(), false);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (EnergyType type : {EnergyType::Contact, EnergyType::PotentialQuality, EnergyType::GuidedPotentialQuality}) {
    const GraspEnergy energy(human(), hs.scene, hs.object, mug()->centerOfMass(), mug()->maxRadius(), type);
    GraspEnergyData data;
    HandState state(human());
    const Vec3 z = Vec3::UnitY();
    const RayHit hit = hs.scene.castRay({mug()->centerOfMass() - z, z, 0.0, 2.0}, hs.object);
    const Transform T0 = frameFromZAxis(hit.point - 0.01 * z, z) * human().T_palm_approach().inverse();
    int near = 0;
    for (int k = 0; k < 400; ++k) {
      const double step = k % 10 == 0 ? 0.02 : 0.003;  // about the pre-grasp, mostly small moves
      Transform T = Transform(Eigen::Translation3d(step * Vec3(n(rng), n(rng), n(rng)))) * T0;
      T.rotate(Eigen::AngleAxisd(5 * step * n(rng), Vec3::UnitZ()));
      state.setAmplitudesAndPalmPose(Eigen::Vector2d(n(rng), n(rng)), T);
      const double with = energy.energy(state, &data), without = energy.energy(state);
      EXPECT_EQ(with, without) << toString(type) << " step " << k;
      near += energy.contactEnergy(state) < 60.0;
    }
    EXPECT_GT(near, 0) << toString(type);  // the walk spent time where the hints matter
  }
}

TEST(SimulatedAnnealing, finds_the_minimum_of_a_bowl_and_never_hangs_on_illegal_states) {
  std::vector<SearchVariable> vars(2);
  for (auto& v : vars) v.min = -1.0, v.max = 1.0, v.value = 0.9;
  SimulatedAnnealing sa(AnnealingParams::strict(), 3);  // GraspIt!'s quality-only schedule: cools fast
  double e = 1e4;
  auto bowl = [](const std::vector<double>& x) { return 100.0 * ((x[0] - 0.3) * (x[0] - 0.3) + (x[1] + 0.2) * (x[1] + 0.2)); };
  auto always = [](const std::vector<double>&) { return true; };
  for (int i = 0; i < 3000; ++i) sa.iterate(vars, e, bowl, always);
  EXPECT_NEAR(vars[0].value, 0.3, 0.05);
  EXPECT_NEAR(vars[1].value, -0.2, 0.05);
  const double k = sa.step();
  // Every neighbour would be accepted (far lower energy) and none is legal.
  auto deep = [](const std::vector<double>&) { return -1e9; };
  auto never = [](const std::vector<double>&) { return false; };
  for (int i = 0; i < 100; ++i) EXPECT_EQ(sa.iterate(vars, e, deep, never), SimulatedAnnealing::Outcome::Illegal);
  EXPECT_EQ(sa.step(), k + 100);  // the schedule still advances
  // σ = 1 on both: one step lands on the targets (a flat energy, so Metropolis accepts it).
  for (auto& v : vars) v.target = {true, -0.5, 1.0};
  auto flat = [](const std::vector<double>&) { return 0.0; };
  e = 0.0;
  EXPECT_EQ(sa.iterate(vars, e, flat, always), SimulatedAnnealing::Outcome::Jump);
  EXPECT_NEAR(vars[0].value, -0.5, 1e-12);
  EXPECT_NEAR(vars[1].value, -0.5, 1e-12);
}

TEST(GraspPlanner, finds_distinct_force_closure_grasps_on_the_mug) {
  PlannerOptions o;
  o.max_grasps = 4;
  const GraspPlanner planner(human(), mug(), o);
  std::atomic<int> reported{0};  // on_found runs on the finding thread
  const PlanResult r = planner.plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(4),
                                    [&](const PlannedGrasp&) { ++reported; });
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_LE(static_cast<int>(r.grasps.size()), reported.load());  // concurrent finds of one grasp merge at the end
  EXPECT_GE(r.grasps.size(), 1u);
  for (std::size_t i = 0; i < r.grasps.size(); ++i) {
    const PlannedGrasp& g = r.grasps[i];
    EXPECT_TRUE(g.quality.force_closure);
    EXPECT_GT(g.quality.epsilon, 0.0);
    EXPECT_GE(g.contacts.size(), 2u);
    EXPECT_LE(g.time_found, r.seconds);
    // Recompute ε from the reported contacts: the planner's claim holds.
    std::vector<WrenchContact> wc;
    for (const auto& c : g.contacts) wc.push_back({c.point, c.normal, c.mu});
    EXPECT_NEAR(evaluateGrasp(wc, o.cone_edges, mug()->centerOfMass(), mug()->maxRadius()).epsilon, g.quality.epsilon, 1e-12);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(planner.distance(g.T_object_palm, r.grasps[j].T_object_palm), o.distinct);
    if (i > 0) {
      EXPECT_LE(g.quality.epsilon, r.grasps[i - 1].quality.epsilon);  // best first
    }
  }
}

TEST(GraspPlanner, the_same_seed_gives_the_same_grasps_on_any_thread_count) {
  // A step limit and a grasp count stop at the same place whatever the threads: the chains advance in
  // rounds whose finds are merged in a fixed order.
  auto run = [](int threads, const TerminationCondition& stop) {
    PlannerOptions o;
    o.threads = threads;
    o.seed = 5;
    o.max_grasps = 6;
    return GraspPlanner(human(), mug(), o).plan({}, stop);
  };
  for (int which = 0; which < 2; ++which) {
    auto stop = [&] { return which == 0 ? TerminationCondition::stepLimit(3000) : TerminationCondition::solutions(3) || TerminationCondition::stepLimit(test::kTestSteps); };
    const PlanResult a = run(1, stop());
    ASSERT_GE(a.grasps.size(), 1u) << a.reason;  // the comparison below must compare something
    for (int threads : {2, 3}) {
      const PlanResult b = run(threads, stop());
      ASSERT_EQ(a.grasps.size(), b.grasps.size()) << threads << " threads";
      EXPECT_EQ(a.steps, b.steps);
      EXPECT_EQ(a.candidates, b.candidates);
      for (std::size_t i = 0; i < a.grasps.size(); ++i) {
        EXPECT_EQ(a.grasps[i].values, b.grasps[i].values) << threads << " threads, grasp " << i;
        EXPECT_EQ(a.grasps[i].chain, b.grasps[i].chain);
      }
    }
  }
}

TEST(GraspPlanner, targets_steer_the_grasps_closer_as_confidence_rises) {
  // A reference grasp's variables as targets: at every σ each grasp lies in the trust regions, and the
  // palms come closer to the reference's as σ rises (medians over three seeds, step-limited).
  PlannerOptions o;
  o.max_grasps = 1;
  o.seed = 31;
  const GraspPlanner free_planner(human(), mug(), o);
  const PlanResult ref = free_planner.plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
  ASSERT_EQ(ref.status, PlanStatus::Found) << ref.reason;
  const auto& vars = free_planner.searchSpace().variables();
  double previous = 1e9;
  for (double sigma : {-1.0, 0.3, 0.9}) {
    std::vector<PlannerTarget> targets;
    if (sigma >= 0)
      for (std::size_t i = 0; i < vars.size(); ++i) targets.push_back({vars[i].name, ref.grasps[0].values[i], sigma});
    std::vector<double> angles;
    for (std::uint64_t seed : {1, 2, 3}) {
      o.seed = seed;
      const PlanResult r = GraspPlanner(human(), mug(), o).plan(targets, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
      ASSERT_EQ(r.status, PlanStatus::Found) << "σ " << sigma << ": " << r.reason;
      const PlannedGrasp& g = r.grasps[0];
      EXPECT_TRUE(g.intent.answers);
      if (sigma >= 0) {
        const double reach = (1.0 - sigma) * TrustRegion{}.angle;
        EXPECT_LE(g.intent.orientation, 3.0 * reach + 1e-9) << "σ " << sigma;  // three Euler angles, each within its region
        for (std::size_t i = 0; i < vars.size(); ++i) EXPECT_LE(g.intent.variable[i] * vars[i].range(), (1.0 - sigma) * (i < 2 ? 0.5 * vars[i].range() : i < 5 ? TrustRegion{}.position : TrustRegion{}.angle) + 1e-9);
      }
      angles.push_back(Eigen::AngleAxisd(ref.grasps[0].T_object_palm.linear().transpose() * g.T_object_palm.linear()).angle());
    }
    std::sort(angles.begin(), angles.end());
    EXPECT_LT(angles[1], previous) << "σ " << sigma;
    previous = angles[1];
  }
}

TEST(GraspPlanner, full_confidence_targets_reproduce_a_grasp) {
  // Take a grasp found without targets, then ask for all its variables with σ = 1: every step lands on it.
  PlannerOptions o;
  o.max_grasps = 1;
  const GraspPlanner planner(human(), mug(), o);
  const PlanResult free = planner.plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
  ASSERT_EQ(free.status, PlanStatus::Found) << free.reason;
  const auto& vars = planner.searchSpace().variables();
  std::vector<PlannerTarget> targets;
  for (std::size_t i = 0; i < vars.size(); ++i) targets.push_back({vars[i].name, free.grasps[0].values[i], 1.0});
  const PlanResult pinned = planner.plan(targets, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
  ASSERT_EQ(pinned.status, PlanStatus::Found) << pinned.reason;
  for (std::size_t i = 0; i < vars.size(); ++i) {
    EXPECT_NEAR(pinned.grasps[0].values[i], free.grasps[0].values[i], 1e-9) << vars[i].name;
    EXPECT_NEAR(pinned.grasps[0].intent.variable[i], 0.0, 1e-9);
  }
  EXPECT_NEAR(pinned.grasps[0].quality.epsilon, free.grasps[0].quality.epsilon, 1e-9);
}

TEST(GraspPlanner, bad_objects_and_targets_are_reported) {
  EXPECT_THROW(GraspPlanner(human(), std::make_shared<const Mesh>()), Error);
  auto open = makeBox(Vec3::Constant(0.05));
  auto faces = open.faces();
  faces.pop_back();
  EXPECT_THROW(GraspPlanner(human(), std::make_shared<const Mesh>(Mesh(open.vertices(), faces))), Error);
  const GraspPlanner planner(human(), mug());
  EXPECT_THROW(planner.plan({{"a7", 0.0, 0.5}}, TerminationCondition::stepLimit(10)), Error);
  EXPECT_THROW(planner.plan({{"a1", 0.0, 2.0}}, TerminationCondition::stepLimit(10)), Error);
  EXPECT_THROW(planner.plan({{"a1", 40.0, 0.5}}, TerminationCondition::stepLimit(10)), Error);
  PlannerOptions negative;
  negative.best_candidate_steps = -1;
  EXPECT_THROW(GraspPlanner(human(), mug(), negative), Error);
}

TEST(GraspPlanner, window_best_candidates_close_more_pre_grasps_in_the_same_steps) {
  // With the window-best candidates off, only closed potential quality goes to auto-grasp; on, every
  // 50 steps a chain's best state goes too: more candidates for the same number of steps, each grasp
  // still a checked form closure.
  PlannerOptions off;
  off.threads = 1;
  off.seed = 3;
  off.best_candidate_steps = 0;
  PlannerOptions on = off;
  on.best_candidate_steps = 50;
  const PlanResult a = GraspPlanner(human(), mug(), off).plan({}, TerminationCondition::stepLimit(2000));
  const PlanResult b = GraspPlanner(human(), mug(), on).plan({}, TerminationCondition::stepLimit(2000));
  EXPECT_GE(b.candidates, a.candidates + 2000 / 50 / 4) << a.candidates << " vs " << b.candidates;
  for (const auto& g : b.grasps) EXPECT_TRUE(g.quality.force_closure);
}

TEST(GraspPlanner, an_object_the_hand_cannot_grasp_ends_with_a_reason) {
  // A 3 m cube: far too big to close a hand on; the search ends at its step limit, saying why.
  const GraspPlanner planner(human(), std::make_shared<const Mesh>(makeBox(Vec3::Constant(3.0))));
  const PlanResult r = planner.plan({}, TerminationCondition::stepLimit(1000));
  EXPECT_NE(r.status, PlanStatus::Found);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_GE(r.steps, 1000);
}

namespace {
// The lowest point of the hand, by every vertex of every link's collision mesh (the test's own count,
// independent of the planner's check).
double lowestHandPoint(const PlannedGrasp& g) {
  HandState s(human());
  s.setPosture(g.posture);
  s.setPalmPose(g.T_object_palm);
  double low = std::numeric_limits<double>::infinity();
  for (std::size_t l = 0; l < human().linkGeometry().size(); ++l)
    if (const auto& m = human().linkGeometry()[l].collision)
      for (const Vec3& v : m->vertices()) low = std::min(low, (s.T_world_link(static_cast<int>(l)) * v).z());
  return low;
}
}  // namespace

TEST(GraspPlanner, a_support_plane_keeps_every_grasp_above_the_table) {
  // The mug stands on a table at its lowest point. Without the plane some of its grasps come from under
  // it (so the test can fail); with it, no vertex of the closed hand goes below the table top.
  const double table = mug()->bounds().min.z();
  PlannerOptions o;
  o.threads = 1;
  o.seed = 2;
  o.max_grasps = 12;
  const auto stop = TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(12);
  const PlanResult free = GraspPlanner(human(), mug(), o).plan({}, stop);
  ASSERT_GE(free.grasps.size(), 6u) << free.reason;
  int below = 0;
  for (const auto& g : free.grasps) below += lowestHandPoint(g) < table;
  EXPECT_GT(below, 0) << "no free grasp reaches under the mug: the check below would prove nothing";
  o.support_planes.push_back({Vec3(0.0, 0.0, 2.0), 2.0 * table});  // not unit: the planner normalizes it
  const PlanResult held = GraspPlanner(human(), mug(), o).plan({}, stop);
  ASSERT_GE(held.grasps.size(), 6u) << held.reason;
  for (const auto& g : held.grasps) EXPECT_GE(lowestHandPoint(g), table - 1e-9);
  PlannerOptions bad;
  bad.support_planes.push_back({Vec3::Zero(), 0.0});
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
  bad.support_planes[0] = {Vec3::UnitZ(), std::nan("")};
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
}

TEST(GraspPlanner, an_approach_cone_keeps_every_grasp_coming_from_its_side) {
  // Without the cone some grasps of the mug come from outside it (so the test can fail); with it, every
  // grasp's approach axis (the closed palm's: closing moves it only along that axis) lies within it.
  PlannerOptions o;
  o.threads = 1;
  o.seed = 3;
  o.max_grasps = 8;
  const auto stop = TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(8);
  const Vec3 axis = Vec3(1.0, 0.0, -1.0).normalized();
  const double half = 50.0 * std::numbers::pi / 180.0;
  auto within = [&](const PlannedGrasp& g) { return (g.T_object_palm * human().T_palm_approach()).linear().col(2).dot(axis) >= std::cos(half) - 1e-9; };
  const PlanResult free = GraspPlanner(human(), mug(), o).plan({}, stop);
  ASSERT_GE(free.grasps.size(), 4u) << free.reason;
  EXPECT_TRUE(std::any_of(free.grasps.begin(), free.grasps.end(), [&](const PlannedGrasp& g) { return !within(g); }))
      << "every free grasp is inside the cone already: the check below would prove nothing";
  o.approach_cone = ApproachCone{Vec3(2.0, 0.0, -2.0), half};  // not unit: the planner normalizes it
  const PlanResult coned = GraspPlanner(human(), mug(), o).plan({}, stop);
  ASSERT_GE(coned.grasps.size(), 4u) << coned.reason;
  for (const auto& g : coned.grasps) EXPECT_TRUE(within(g));
  PlannerOptions bad;
  bad.approach_cone = ApproachCone{Vec3::Zero(), half};
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
  bad.approach_cone = ApproachCone{Vec3::UnitZ(), 0.0};
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
  bad.approach_cone = ApproachCone{Vec3::UnitZ(), 4.0};
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
}

TEST(GraspPlanner, accept_drops_grasps_and_they_do_not_count) {
  // Keep only grasps whose palm is above the mug's centre of mass; every kept one is, the dropped are
  // counted with the last reason, and max_grasps counts kept grasps only.
  const double cz = mug()->centerOfMass().z();
  PlannerOptions o;
  o.max_grasps = 3;
  std::atomic<int> asked{0};
  o.accept = [&](const PlannedGrasp& g) {
    ++asked;
    EXPECT_GT(g.quality.epsilon, 0.0);  // it sees the evaluated grasp
    return g.T_object_palm.translation().z() > cz ? GraspVerdict::kept(g.T_object_palm.translation().z()) : GraspVerdict::dropped("palm below the centre");
  };
  const PlanResult r = GraspPlanner(human(), mug(), o).plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(3));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_GE(r.grasps.size(), 1u);
  for (const auto& g : r.grasps) {
    EXPECT_GT(g.T_object_palm.translation().z(), cz);
    // What the filter found travels with the grasp (the pipelines keep the reach's approach so).
    ASSERT_TRUE(g.accepted.has_value());
    EXPECT_EQ(std::any_cast<double>(g.accepted), g.T_object_palm.translation().z());
  }
  EXPECT_GT(r.rejected, 0) << "nothing was dropped: the filter was not exercised";
  EXPECT_EQ(r.last_rejection, "palm below the centre");
  EXPECT_GE(asked.load(), static_cast<int>(r.grasps.size() + r.rejected));
}

TEST(GraspPlanner, a_filter_that_drops_every_grasp_is_all_rejected_not_a_timeout) {
  PlannerOptions o;
  o.accept = [](const PlannedGrasp&) { return GraspVerdict::dropped("never"); };
  const PlanResult r = GraspPlanner(human(), mug(), o).plan({}, TerminationCondition::stepLimit(test::kTestSteps / 8));
  ASSERT_GT(r.rejected, 0) << r.reason;
  EXPECT_EQ(r.status, PlanStatus::AllRejected) << r.reason;
  EXPECT_EQ(r.stopped, StopReason::Steps);
  EXPECT_TRUE(r.grasps.empty());
}

TEST(GraspPlanner, a_cancel_before_any_grasp_is_cancelled_and_a_step_limit_is_not) {
  auto flag = std::make_shared<std::atomic<bool>>(true);
  PlannerOptions o;
  const GraspPlanner planner(human(), mug(), o);
  const PlanResult c = planner.plan({}, TerminationCondition::cancelled(flag) || TerminationCondition::stepLimit(test::kTestSteps));
  EXPECT_EQ(c.status, PlanStatus::Cancelled) << c.reason;
  EXPECT_EQ(c.stopped, StopReason::Cancelled);
  const PlanResult s = planner.plan({}, TerminationCondition::stepLimit(1));
  EXPECT_NE(s.status, PlanStatus::Cancelled) << s.reason;
  EXPECT_EQ(s.stopped, StopReason::Steps);
}

TEST(GraspPlanner, an_exception_in_a_chain_reaches_the_caller_after_every_chain_stopped) {
  // A caller's filter that throws, on two chains: plan() rethrows it once both have joined (it once
  // ended the process with "terminate called without an active exception").
  PlannerOptions o;
  o.threads = 2;
  o.accept = [](const PlannedGrasp&) -> GraspVerdict { throw Error(ErrorCode::InvalidArgument, "filter", "refused on purpose"); };
  const GraspPlanner planner(human(), mug(), o);
  try {
    planner.plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
    FAIL() << "the filter's exception was lost";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("refused on purpose"), std::string::npos) << e.what();
  }
}

TEST(GraspPlanner, kept_grasps_close_with_the_closure_friction_and_reach_the_least_epsilon) {
  // The hand file gives GraspIt!'s rubber fingertips μ = 1; with closure_friction 0.6 every kept
  // contact carries 0.6 and the grasp closes with it, its ε at least min_epsilon; weaker closed grasps
  // are counted, not kept.
  PlannerOptions o;
  o.max_grasps = 3;
  o.closure_friction = 0.6;
  o.min_epsilon = 0.08;
  const PlanResult r = GraspPlanner(human(), mug(), o).plan({}, TerminationCondition::stepLimit(4 * test::kTestSteps) || TerminationCondition::solutions(3));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_GT(r.candidates_weak, 0) << "no grasp fell below min_epsilon: the threshold was not exercised";
  for (const PlannedGrasp& g : r.grasps) {
    std::vector<WrenchContact> wc;
    for (const auto& c : g.contacts) {
      EXPECT_EQ(c.mu, 0.6);
      wc.push_back({c.point, c.normal, c.mu});
    }
    const GraspQuality q = evaluateGrasp(wc, o.cone_edges, mug()->centerOfMass(), mug()->maxRadius());
    EXPECT_TRUE(q.force_closure);
    EXPECT_GE(q.epsilon, o.min_epsilon);
    EXPECT_NEAR(q.epsilon, g.quality.epsilon, 1e-12);
  }
  // Without them the same seed keeps grasps with contacts at the hand file's μ.
  PlannerOptions plain;
  plain.max_grasps = 1;
  const PlanResult p = GraspPlanner(human(), mug(), plain).plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
  ASSERT_FALSE(p.grasps.empty()) << p.reason;
  EXPECT_TRUE(std::any_of(p.grasps[0].contacts.begin(), p.grasps[0].contacts.end(), [](const GraspContact& c) { return c.mu != 0.6; }));
  EXPECT_EQ(p.candidates_weak, 0);
  // Out-of-range settings are bad input.
  PlannerOptions bad;
  bad.min_epsilon = 1.5;
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
  bad.min_epsilon = 0.0;
  bad.closure_friction = -1.0;
  EXPECT_THROW(GraspPlanner(human(), mug(), bad), Error);
}

TEST(GraspPlanner, duplicates_of_kept_grasps_are_never_asked_about) {
  // The accept filter sees each grasp once; a grasp within `distinct` of one kept in an earlier round
  // is counted as a duplicate and never reaches it, and the result is the same as asking.
  PlannerOptions o;
  o.max_grasps = 50;
  o.distinct = 0.6;  // coarse: most finds are duplicates
  std::atomic<int> asked{0};
  o.accept = [&](const PlannedGrasp&) {
    ++asked;
    return GraspVerdict::kept();
  };
  const PlanResult r = GraspPlanner(human(), mug(), o).plan({}, TerminationCondition::stepLimit(2 * test::kTestSteps));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  EXPECT_GT(r.duplicates, 0);
  EXPECT_GE(asked.load(), static_cast<int>(r.grasps.size()));
  // Skipping them changes nothing: the same grasps as without a filter.
  PlannerOptions unfiltered = o;
  unfiltered.accept = nullptr;
  const PlanResult u = GraspPlanner(human(), mug(), unfiltered).plan({}, TerminationCondition::stepLimit(2 * test::kTestSteps));
  ASSERT_EQ(u.grasps.size(), r.grasps.size());
  for (std::size_t i = 0; i < u.grasps.size(); ++i) EXPECT_EQ(u.grasps[i].values, r.grasps[i].values);
  EXPECT_EQ(u.duplicates, r.duplicates);
}

TEST(GraspPlanner, a_parallel_jaw_pinches_with_both_soft_pads_and_follows_its_targets) {
  // The Panda gripper on the soup can: every grasp holds the can between both pads, soft contacts (one
  // patch per pad), closed only because the patches resist a moment about the line between them.
  const HandModel gripper = HandModel::load(test::datasets() / "hands/panda_gripper/hand.yaml");
  const auto can = std::make_shared<const Mesh>(loadMesh(test::datasets() / "objects/soup_can/mesh.obj").mesh);
  ASSERT_EQ(gripper.jawPairs().size(), 1u);
  EXPECT_NEAR(gripper.jawPairs()[0].opening, 0.096, 0.002);  // 2 × (0.04 + 0.008) at the open posture
  PlannerOptions o;
  o.max_grasps = 3;
  o.seed = 5;
  const GraspPlanner planner(gripper, can, o);
  const PlanResult r = planner.plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(3));
  ASSERT_EQ(r.status, PlanStatus::Found) << r.reason;
  const int left = gripper.tree().linkIndex("panda_leftfinger"), right = gripper.tree().linkIndex("panda_rightfinger");
  const Vec3 centre = can->centerOfMass();
  for (const PlannedGrasp& g : r.grasps) {
    std::vector<WrenchContact> soft, point;
    bool on_left = false, on_right = false;
    for (const GraspContact& c : g.contacts) {
      on_left |= c.link == left, on_right |= c.link == right;
      EXPECT_GT(c.torsion, 0.0);
      soft.push_back({c.point, c.normal, c.mu, c.torsion});
      point.push_back({c.point, c.normal, c.mu, 0.0});
    }
    EXPECT_TRUE(on_left && on_right);
    EXPECT_EQ(g.contacts.size(), 2u);  // one patch a pad
    EXPECT_TRUE(evaluateGrasp(soft, 8, centre, can->maxRadius()).force_closure);
    EXPECT_FALSE(evaluateGrasp(point, 8, centre, can->maxRadius()).force_closure);
    EXPECT_GT(g.quality.epsilon, 0.0);
  }
  // The operator steers the gripper too: σ = 0.9 on every variable of the first grasp keeps each within
  // its trust region, and σ = 1 lands on it.
  const auto& vars = planner.searchSpace().variables();
  for (double sigma : {0.9, 1.0}) {
    std::vector<PlannerTarget> targets;
    for (std::size_t i = 0; i < vars.size(); ++i) targets.push_back({vars[i].name, r.grasps[0].values[i], sigma});
    o.seed = 6;
    o.max_grasps = 1;
    const PlanResult s = GraspPlanner(gripper, can, o).plan(targets, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
    ASSERT_EQ(s.status, PlanStatus::Found) << "σ " << sigma << ": " << s.reason;
    const PlannedGrasp& g = s.grasps[0];
    EXPECT_TRUE(g.intent.answers) << "σ " << sigma;
    for (std::size_t i = 0; i < vars.size(); ++i) {
      const double half = i < 1 ? 0.5 * vars[i].range() : i < 4 ? TrustRegion{}.position : TrustRegion{}.angle;
      EXPECT_LE(g.intent.variable[i] * vars[i].range(), (1.0 - sigma) * half + 1e-9) << "σ " << sigma << " " << vars[i].name;
    }
  }
}

TEST(GraspPlanner, the_robotiq_2f85_grasps_from_antipodal_seeds_with_its_pads_alone) {
  // The 2F-85's four-bar puts its spring links and couplers between the pads and the palm. Its seeds
  // straddle an antipodal pair of the object with the pads, pre-shaped and from a side where the whole
  // hand is clear, and it closes without moving in first: on the soup can and the mug (handle and all)
  // one chain finds a form-closure grasp within four jaw proposals, touching with the pads and their
  // skins only. σ = 0.5 on every variable of the first grasp keeps the next one inside its trust regions.
  const HandModel gripper = HandModel::load(test::datasets() / "hands/robotiq_2f85/hand.yaml");
  const KinematicTree& tree = gripper.tree();
  const int left = tree.linkIndex("left_pad"), right = tree.linkIndex("right_pad");
  for (const char* object : {"soup_can", "mug"}) {
    const auto mesh = std::make_shared<const Mesh>(loadMesh(test::datasets() / "objects" / object / "mesh.obj").mesh);
    PlannerOptions o;
    o.chains = 1;
    o.threads = 1;
    o.max_grasps = 1;
    o.seed = 3;
    const GraspPlanner planner(gripper, mesh, o);
    const PlanResult r = planner.plan({}, TerminationCondition::stepLimit(64) || TerminationCondition::solutions(1));
    ASSERT_EQ(r.status, PlanStatus::Found) << object << ": " << r.reason;
    const PlannedGrasp& g = r.grasps[0];
    bool on_left = false, on_right = false;
    for (const GraspContact& c : g.contacts) {
      EXPECT_TRUE(tree.fixedTo(c.link, left) || tree.fixedTo(c.link, right)) << object << ": " << tree.links()[c.link].name;
      on_left |= tree.fixedTo(c.link, left), on_right |= tree.fixedTo(c.link, right);
    }
    EXPECT_TRUE(on_left && on_right) << object;
    EXPECT_GT(g.quality.epsilon, 0.0) << object;
    const auto& vars = planner.searchSpace().variables();
    std::vector<PlannerTarget> targets;
    for (std::size_t i = 0; i < vars.size(); ++i) targets.push_back({vars[i].name, g.values[i], 0.5});
    o.seed = 4;
    const PlanResult s = GraspPlanner(gripper, mesh, o).plan(targets, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
    ASSERT_EQ(s.status, PlanStatus::Found) << object << " σ 0.5: " << s.reason;
    EXPECT_TRUE(s.grasps[0].intent.answers) << object;
  }
}
