// Reach benchmarks (a pipeline benchmark, not Google Benchmark): distributions of the IK time on random
// reachable palm poses, and of the whole reach (IK, OMPL to the pre-grasp, straight approach, closing)
// for a Panda with its gripper over a table with 3 objects, on top grasps of a box placed at random.
//
// Run: build/bench/reach_stats [trials] [shortcut_steps]   (default 200 trials and the default options;
//      shortcut_steps overrides ReachOptions::shortcut_steps)
// A reach that fails with the defaults is tried again with generous budgets (IK 500 restarts, 10 s of
// RRTConnect); a goal that fails both is counted unreachable, so success is measured on reachable goals.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <random>
#include <vector>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/reach/reach_planner.hpp"

using namespace eigengrasp;

namespace {
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}
}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 200;
  if (trials < 1) return 2;
  const auto arm = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile("panda")));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);

  // IK: random configurations → their palm pose → solve from home.
  std::vector<double> ik_ms;
  int ik_ok = 0;
  KinematicData d = arm->tree().makeData();
  for (int t = 0; t < trials * 5; ++t) {
    Eigen::VectorXd q = arm->home();
    for (int i = 0; i < arm->armDofs(); ++i) q[i] = arm->tree().lowerLimits()[i] + u(rng) * (arm->tree().upperLimits()[i] - arm->tree().lowerLimits()[i]);
    const Transform target = arm->T_base_palm(q, d);
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = solveIk(*arm, target, arm->home());
    ik_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ik_ok += r.ok();
  }
  std::printf("IK, %d random reachable palm poses from home: solved %.1f %%, median %.3f ms, p95 %.3f ms, max %.3f ms\n", trials * 5,
              100.0 * ik_ok / (trials * 5), pct(ik_ms, 0.5), pct(ik_ms, 0.95), pct(ik_ms, 1.0));

  // One collision check (FK, the world's 4 objects, self-collision) at random configurations.
  {
    CollisionWorld w(arm);
    w.addBox("table", Vec3(1.6, 1.2, 0.04), makeTransform(Vec3(0.3, 0, -0.022), Mat3::Identity()));
    w.addBox("target", Vec3(0.05, 0.05, 0.10), makeTransform(Vec3(0.5, 0, 0.05), Mat3::Identity()));
    w.addMesh("can", std::make_shared<const Mesh>(makeCylinder(0.035, 0.12, 32)), makeTransform(Vec3(0.45, 0.22, 0.06), Mat3::Identity()));
    w.addBox("carton", Vec3(0.08, 0.16, 0.2), makeTransform(Vec3(0.55, -0.25, 0.1), Mat3::Identity()));
    std::vector<Eigen::VectorXd> qs;
    for (int k = 0; k < 20000; ++k) {
      Eigen::VectorXd q = arm->home();
      for (int i = 0; i < arm->armDofs(); ++i) q[i] = arm->tree().lowerLimits()[i] + u(rng) * (arm->tree().upperLimits()[i] - arm->tree().lowerLimits()[i]);
      qs.push_back(q);
    }
    int valid = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& q : qs) valid += w.isValid(q, d);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(qs.size());
    std::printf("Collision check at %zu random configurations: %.1f µs each (%.0f %% valid)\n", qs.size(), us, 100.0 * valid / static_cast<double>(qs.size()));
  }

  // Reach: the box at a random place and yaw between the two other objects.
  std::vector<double> reach_ms, plan_ms, ik_part_ms, waypoints, duration;
  int reached = 0, rescued = 0, unreachable = 0;
  std::map<std::string, int> why;  // the unreachable goals' statuses
  ReachOptions defaults;
  if (argc > 2) defaults.shortcut_steps = std::atoi(argv[2]);
  ReachOptions generous;
  generous.plan_time = 10.0;
  generous.ik.max_restarts = 500;
  for (int t = 0; t < trials; ++t) {
    const Vec3 at(0.35 + 0.3 * u(rng), -0.15 + 0.3 * u(rng), 0.05);
    const double yaw = (u(rng) - 0.5) * M_PI;
    CollisionWorld w(arm);
    w.addBox("table", Vec3(1.6, 1.2, 0.04), makeTransform(Vec3(0.3, 0, -0.022), Mat3::Identity()));
    const int target = w.addBox("target", Vec3(0.05, 0.05, 0.10), makeTransform(at, Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix()));
    w.addMesh("can", std::make_shared<const Mesh>(makeCylinder(0.035, 0.12, 32)), makeTransform(Vec3(0.45, 0.22, 0.06), Mat3::Identity()));
    w.addBox("carton", Vec3(0.08, 0.16, 0.2), makeTransform(Vec3(0.55, -0.25, 0.1), Mat3::Identity()));
    ReachGoal g;
    const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() * Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
    g.T_base_palm = makeTransform(at + Vec3(0, 0, 0.02) - R * arm->T_palm_approach().translation(), R);
    g.pre_grasp = Eigen::VectorXd::Constant(1, 0.04);
    g.grasp = Eigen::VectorXd::Constant(1, 0.025);
    const ReachResult r = planReach(w, arm->home(), g, target, defaults);
    reach_ms.push_back(1e3 * r.seconds);
    if (r.ok()) waypoints.push_back(static_cast<double>(r.trajectory.size())), duration.push_back(r.trajectory.back().t);
    plan_ms.push_back(1e3 * r.plan_seconds);
    ik_part_ms.push_back(1e3 * r.ik_seconds);
    if (r.ok()) {
      ++reached;
    } else if (planReach(w, arm->home(), g, target, generous).ok()) {
      ++rescued;
      std::printf("  trial %d: failed with the defaults (%s: %s), reached with generous budgets\n", t, toString(r.status), r.reason.c_str());
    } else {
      ++unreachable;
      ++why[toString(r.status)];
      if (std::getenv("REACH_VERBOSE")) std::printf("  trial %d unreachable: %s\n", t, r.reason.c_str());
    }
  }
  std::printf("Reach, Panda + gripper over a table with 3 objects, %d top grasps of a box at random: reached %d, %d more only with generous "
              "budgets, %d unreachable; success on reachable goals %.1f %%\n",
              trials, reached, rescued, unreachable, 100.0 * reached / std::max(1, reached + rescued));
  for (const auto& [status, count] : why) std::printf("  unreachable: %d %s\n", count, status.c_str());
  std::printf("  whole reach: median %.1f ms, p95 %.1f ms, max %.1f ms (of which IK median %.1f ms, OMPL median %.1f ms)\n", pct(reach_ms, 0.5),
              pct(reach_ms, 0.95), pct(reach_ms, 1.0), pct(ik_part_ms, 0.5), pct(plan_ms, 0.5));
  std::printf("  trajectories: median %.0f waypoints, %.2f s of motion at half the URDF speed limits\n", pct(waypoints, 0.5), pct(duration, 0.5));
  return 0;
}
