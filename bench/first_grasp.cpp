// Time to the first form-closure grasp (auto-grasp and the closure test included), human20 on YCB
// objects, with no target and with targets at σ ∈ {0.5, 0.9}. The targets are a reference grasp's
// variables, found beforehand with another seed, as the paper feeds recorded grasps to the planner.
//
// Run: build/bench/first_grasp [--runs N] [--budget S] [--ycb DIR] [--energy guided|contact] [--window STEPS]
//                              [--hand NAME] [--contact-distance M] [--chains N] [--no-self-collision] [object ...]
//   --window: PlannerOptions::best_candidate_steps (0: only closed potential quality goes to auto-grasp)
//   --contact-distance: AutoGraspOptions::contact_distance, m (a link touches below this gap)
// Prints one line per (object, σ) with median, p95 and success within the budget, then a total.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

using namespace eigengrasp;
using eigengrasp::bench::percentile;
namespace fs = std::filesystem;

namespace {
}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  double budget = 1.0;
  std::string ycb = std::string(EIGENGRASP_SHARED_DATA) + "/ycb-elpis/ycb";
  std::vector<std::string> objects;
  EnergyType energy = PlannerOptions{}.energy;
  long window = PlannerOptions{}.best_candidate_steps;
  double contact_distance = AutoGraspOptions{}.contact_distance;
  std::string hand_name = "human20";
  int chains = PlannerOptions{}.chains;
  bool self_collision = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc) budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--ycb") && i + 1 < argc) ycb = argv[++i];
    else if (!std::strcmp(argv[i], "--energy") && i + 1 < argc) energy = energyTypeFromString(argv[++i]);
    else if (!std::strcmp(argv[i], "--window") && i + 1 < argc) window = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--contact-distance") && i + 1 < argc) contact_distance = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--hand") && i + 1 < argc) hand_name = argv[++i];
    else if (!std::strcmp(argv[i], "--chains") && i + 1 < argc) chains = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-self-collision")) self_collision = false;
    else objects.emplace_back(argv[i]);
  }
  if (objects.empty())
    for (const auto& e : fs::directory_iterator(ycb))
      if (fs::exists(e.path() / "google_16k/textured.obj")) objects.push_back(e.path().filename().string());
  std::sort(objects.begin(), objects.end());
  const HandModel hand = HandModel::load(std::string(EIGENGRASP_DATASETS_DIR) + "/hands/" + hand_name + "/hand.yaml");
  std::vector<double> epsilons;
  // steps and tried: medians over the runs of the annealing steps (both chains) and of the pre-grasps
  // closed (auto-grasp) until the run stopped.
  std::printf("%-24s %-6s %5s %9s %9s %9s %7s %6s\n", "object", "sigma", "runs", "median_ms", "p95_ms", "success", "steps", "tried");
  std::vector<double> all, all_evaluated, by_sigma[3];
  int all_ok = 0, all_runs = 0, ok_sigma[3] = {0, 0, 0};
  for (const auto& name : objects) {
    const auto mesh = std::make_shared<const Mesh>(loadMesh(fs::path(ycb) / name / "google_16k/textured.obj").mesh);
    PlannerOptions o;
    o.max_grasps = 1;
    o.seed = 999;
    o.energy = energy;
    o.best_candidate_steps = window;
    o.auto_grasp.contact_distance = contact_distance;
    o.chains = chains;
    o.self_collision = self_collision;
    const GraspPlanner planner(hand, mesh, o);
    // The reference grasp that supplies the targets (not timed).
    const PlanResult ref = planner.plan({}, TerminationCondition::timeBudget(5.0) || TerminationCondition::solutions(1));
    for (double sigma : {-1.0, 0.5, 0.9}) {
      std::vector<PlannerTarget> targets;
      if (sigma >= 0.0 && !ref.grasps.empty())
        for (std::size_t i = 0; i < ref.grasps[0].values.size(); ++i)
          targets.push_back({planner.searchSpace().variables()[i].name, ref.grasps[0].values[i], sigma});
      if (sigma >= 0.0 && targets.empty()) continue;
      std::vector<double> times, steps, tried;
      int ok = 0;
      for (int r = 0; r < runs; ++r) {
        PlannerOptions run_options = o;
        run_options.seed = static_cast<std::uint64_t>(r + 1);
        const GraspPlanner p(hand, mesh, run_options);
        const PlanResult res = p.plan(targets, TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(1));
        const double t = res.grasps.empty() ? budget : res.grasps[0].time_found;
        all_evaluated.push_back(1e3 * (res.grasps.empty() ? budget : res.grasps[0].time_evaluated));
        if (!res.grasps.empty()) ++ok, epsilons.push_back(res.grasps[0].quality.epsilon);
        steps.push_back(static_cast<double>(res.steps));
        tried.push_back(static_cast<double>(res.candidates));
        times.push_back(1e3 * t);  // failures count as the budget
      }
      all.insert(all.end(), times.begin(), times.end());
      const int si = sigma < 0 ? 0 : (sigma == 0.5 ? 1 : 2);
      by_sigma[si].insert(by_sigma[si].end(), times.begin(), times.end());
      ok_sigma[si] += ok;
      all_ok += ok;
      all_runs += runs;
      std::printf("%-24s %-6s %5d %9.1f %9.1f %8.0f%% %7.0f %6.0f\n", name.c_str(), sigma < 0 ? "none" : (sigma == 0.5 ? "0.5" : "0.9"),
                  runs, percentile(times, 0.5), percentile(times, 0.95), 100.0 * ok / runs, percentile(steps, 0.5), percentile(tried, 0.5));
      std::fflush(stdout);
    }
  }
  const char* names[3] = {"none", "0.5", "0.9"};
  for (int si = 0; si < 3; ++si)
    std::printf("%-24s %-6s %5zu %9.1f %9.1f %8.1f%%\n", "ALL", names[si], by_sigma[si].size(), percentile(by_sigma[si], 0.5),
                percentile(by_sigma[si], 0.95), 100.0 * ok_sigma[si] / std::max<std::size_t>(by_sigma[si].size(), 1));
  std::printf("%-24s %-6s %5d %9.1f %9.1f %8.1f%%\n", "ALL", "all", all_runs, percentile(all, 0.5), percentile(all, 0.95),
              100.0 * all_ok / std::max(all_runs, 1));
  std::printf("%-24s %-6s %5zu  median ε %.4f\n", "ALL", "all", epsilons.size(), percentile(epsilons, 0.5));
  // The same grasps, timed when their ε and volume were known (the hull after the closure test).
  std::printf("%-24s %-6s %5zu %9.1f %9.1f   (with ε)\n", "ALL", "all", all_evaluated.size(), percentile(all_evaluated, 0.5),
              percentile(all_evaluated, 0.95));
  return 0;
}
