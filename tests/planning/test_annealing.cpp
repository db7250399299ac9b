#include <gtest/gtest.h>

#include <numbers>

#include <algorithm>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/planning/annealing.hpp"
#include "eigengrasp/planning/termination.hpp"

using namespace eigengrasp;

TEST(GeneratingFunction, inverse_is_exact_and_maps_the_unit_interval_onto_itself) {
  for (double T : {1e-7, 1e-3, 0.1, 1.0, 10.0}) {
    EXPECT_NEAR(generatingFunction(1.0, T), 1.0, 1e-12);
    EXPECT_NEAR(generatingFunction(-1.0, T), -1.0, 1e-12);
    EXPECT_EQ(generatingFunction(0.0, T), 0.0);
    for (double u = -1.0; u <= 1.0; u += 0.01) {
      const double y = generatingFunction(u, T);
      EXPECT_LE(std::abs(y), 1.0 + 1e-12);
      EXPECT_NEAR(generatingFunctionInverse(y, T), u, 1e-9) << "T=" << T;
    }
  }
}

// Kolmogorov–Smirnov: with no target, y = g(u), u ~ U[−1,1] has the analytic CDF.
TEST(NeighborSampler, without_a_target_y_follows_the_analytic_distribution) {
  std::mt19937_64 rng(42);
  for (double T : {1e-3, 0.05, 0.8}) {
    SearchVariable v;
    v.min = -10.0;
    v.max = 10.0;
    v.jump = 1.0;  // |y·jump| ≤ 1 stays inside the range: no redraw, y is the raw draw
    v.value = 0.0;
    const int n = 20000;
    std::vector<double> ys;
    for (int i = 0; i < n; ++i) {
      ys.push_back((sampleNeighbor(v, T, rng) - v.value) / v.jumpScale());
    }
    std::sort(ys.begin(), ys.end());
    double d = 0.0;
    for (int i = 0; i < n; ++i) {
      const double F = generatingFunctionCdf(ys[i], T);
      d = std::max({d, std::abs(F - static_cast<double>(i) / n), std::abs(F - static_cast<double>(i + 1) / n)});
    }
    EXPECT_LT(d, 1.63 / std::sqrt(n)) << "KS statistic at T=" << T;  // α = 0.01
  }
}

TEST(NeighborSampler, full_confidence_jumps_exactly_to_the_target_in_one_step) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    SearchVariable v;
    v.min = -1.0 - u(rng);
    v.max = 1.0 + u(rng);
    v.circular = trial % 3 == 0;
    v.value = v.min + u(rng) * v.range();
    v.target = {true, v.min + u(rng) * v.range(), 1.0};
    const double T = std::pow(10.0, -6.0 * u(rng));
    const double next = sampleNeighbor(v, T, rng);
    EXPECT_NEAR(next, v.target.value, 1e-12 * v.range()) << "trial " << trial << " T=" << T;
  }
}

TEST(NeighborSampler, mass_concentrates_near_the_target_as_confidence_grows) {
  SearchVariable v;
  v.min = 0.0;
  v.max = 1.0;
  v.value = 0.2;
  v.target = {true, 0.7, 0.0};
  const double T = 0.05;
  double previous = -1.0;
  for (double sigma : {0.0, 0.5, 0.9, 0.99, 0.9999}) {
    v.target.confidence = sigma;
    std::mt19937_64 rng(3);
    int near = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) near += std::abs(sampleNeighbor(v, T, rng) - 0.7) < 0.05;
    const double fraction = static_cast<double>(near) / n;
    EXPECT_GT(fraction, previous) << "σ=" << sigma;
    previous = fraction;
  }
  EXPECT_GT(previous, 0.8);  // σ → 1: the spread in u, and so in α, vanishes
  // Without a target, from 0.2 at this temperature, little mass lands near 0.7.
  v.target.active = false;
  std::mt19937_64 rng(3);
  int near = 0;
  for (int i = 0; i < 20000; ++i) near += std::abs(sampleNeighbor(v, T, rng) - 0.7) < 0.05;
  EXPECT_LT(near / 20000.0, 0.05);
}

TEST(NeighborSampler, same_seed_same_samples) {
  SearchVariable v;
  v.value = 0.5;
  v.target = {true, 0.9, 0.6};
  std::mt19937_64 a(7), b(7), c(8);
  std::vector<double> sa, sb, sc;
  for (int i = 0; i < 100; ++i) {
    sa.push_back(sampleNeighbor(v, 0.1, a));
    sb.push_back(sampleNeighbor(v, 0.1, b));
    sc.push_back(sampleNeighbor(v, 0.1, c));
  }
  EXPECT_EQ(sa, sb);
  EXPECT_NE(sa, sc);
}

TEST(NeighborSampler, stays_in_range_and_never_hangs_at_a_boundary) {
  // A variable pinned at its upper bound at a high temperature: most raw jumps leave the range.
  SearchVariable v;
  v.min = 0.0;
  v.max = 1e-3;
  v.jump = 10.0;  // far larger than the range
  v.value = 1e-3;
  std::mt19937_64 rng(5);
  for (int i = 0; i < 10000; ++i) {
    const double x = sampleNeighbor(v, 1.0, rng);
    ASSERT_GE(x, v.min);
    ASSERT_LE(x, v.max);
  }
  v.fixed = true;
  EXPECT_EQ(sampleNeighbor(v, 1.0, rng), v.value);
}

TEST(AnnealingParams, graspit_sets_schedules_and_metropolis) {
  const AnnealingParams d = AnnealingParams::named("default");
  EXPECT_EQ(d.K0, 30000);
  // graspit.md §1.2: DEFAULT at k = 30 000 gives T ≈ 9.36e-6; ONLINE at k = 100 gives 0.907 / 0.816.
  EXPECT_NEAR(d.neighborTemperature(30000) / 9.36e-6, 1.0, 0.01);
  const AnnealingParams o = AnnealingParams::named("online");
  EXPECT_NEAR(o.neighborTemperature(100), 0.907, 0.002);
  EXPECT_NEAR(o.acceptanceTemperature(100), 0.816, 0.002);
  EXPECT_EQ(o.acceptanceProbability(5.0, 4.0, 100), 1.0);
  EXPECT_NEAR(o.acceptanceProbability(4.0, 5.0, 100), std::exp(-1e-2 / 0.816), 1e-3);
  AnnealingParams p = d;
  p.set("T0", 10.0);
  p.set("YC", 0.5);
  EXPECT_EQ(p.T0, 10.0);
  EXPECT_EQ(p.YC, 0.5);
  EXPECT_THROW(p.set("T1", 1.0), Error);
  EXPECT_THROW(p.set("T0", -1.0), Error);
  EXPECT_THROW(p.set("HC", std::nan("")), Error);
  EXPECT_THROW(AnnealingParams::named("fast"), Error);
}

TEST(Termination, conditions_stop_and_compose) {
  using P = TerminationCondition::Progress;
  EXPECT_TRUE(TerminationCondition::stepLimit(10)(P{10, 0}));
  EXPECT_FALSE(TerminationCondition::stepLimit(10)(P{9, 0}));
  EXPECT_TRUE(TerminationCondition::solutions(1)(P{0, 1}));
  // A clock condition, checked without timing anything: an hour has not passed, and once a sleep longer
  // than a 1 ms budget has returned, that budget has.
  EXPECT_FALSE(TerminationCondition::timeBudget(3600.0)(P{}));
  const auto budget = TerminationCondition::timeBudget(0.001);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_TRUE(budget(P{}));
  auto flag = std::make_shared<std::atomic<bool>>(false);
  const auto either = TerminationCondition::cancelled(flag) || TerminationCondition::stepLimit(100);
  EXPECT_FALSE(either(P{5, 0}));
  flag->store(true);
  EXPECT_TRUE(either(P{5, 0}));
  // Each says why it fired; a composition gives the first that does.
  EXPECT_EQ(either.why(P{5, 0}), StopReason::Cancelled);
  EXPECT_EQ(either.why(P{200, 0}), StopReason::Cancelled);
  EXPECT_EQ((TerminationCondition::stepLimit(100) || TerminationCondition::cancelled(flag)).why(P{200, 0}), StopReason::Steps);
  EXPECT_EQ(TerminationCondition::solutions(2).why(P{0, 1}), StopReason::None);
  EXPECT_EQ(TerminationCondition::solutions(2).why(P{0, 2}), StopReason::Solutions);
  EXPECT_EQ(budget.why(P{}), StopReason::Time);
  EXPECT_FALSE(TerminationCondition::never()(P{1L << 40, 1 << 30}));
  EXPECT_EQ(TerminationCondition::when([](const P& p) { return p.steps > 3; }).why(P{4, 0}), StopReason::Other);
  EXPECT_THROW(TerminationCondition::timeBudget(-1.0), Error);
  // settle: its clock starts at the first solution, not when it is made (the same untimed checks).
  const auto settle = TerminationCondition::settle(0.001);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_FALSE(settle(P{100, 0}));  // no solution yet: never fires, however long it waits
  EXPECT_FALSE(TerminationCondition::settle(3600.0)(P{0, 1}));
  EXPECT_FALSE(settle(P{0, 1}));    // the first solution starts its 1 ms
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(settle.why(P{0, 1}), StopReason::Time);
  EXPECT_TRUE(TerminationCondition::settle(0.0)(P{0, 1}));
  EXPECT_THROW(TerminationCondition::settle(std::nan("")), Error);
}

TEST(NeighborSampler, a_target_confines_the_search_to_its_trust_region) {
  // reach = the half-width: every sample lies in [target − reach, target + reach] (a circular variable's
  // region wrapping across ±π), and σ = 1 returns the target itself.
  std::mt19937_64 rng(11);
  SearchVariable v{"roll", -std::numbers::pi, std::numbers::pi, 0.0, true, false, 3.0, {}};
  v.target = {true, 3.0, 0.6, 0.5};
  ASSERT_TRUE(v.confined());
  int across = 0;
  for (int i = 0; i < 2000; ++i) {
    const double T = 1.0 / (1.0 + i);
    const double x = sampleNeighbor(v, T, rng);
    EXPECT_GE(x, -std::numbers::pi);
    EXPECT_LT(x, std::numbers::pi);
    EXPECT_LE(std::abs(std::remainder(x - 3.0, 2.0 * std::numbers::pi)), 0.5 + 1e-9);
    if (x < 0) ++across;
    v.value = x;
  }
  EXPECT_GT(across, 0) << "the region wraps past +π, and the samples there must too";
  SearchVariable a{"a1", -4.0, 4.0, 0.0, false, false, 0.0, {}};
  a.target = {true, 3.9, 0.3, 0.7 * 4.0};
  for (int i = 0; i < 2000; ++i) {
    a.value = sampleNeighbor(a, 0.5, rng);
    EXPECT_GE(a.value, 3.9 - 2.8 - 1e-12);
    EXPECT_LE(a.value, 4.0);
  }
  a.target = {true, -1.0, 1.0, 0.0};
  EXPECT_EQ(sampleNeighbor(a, 0.5, rng), -1.0);
}
