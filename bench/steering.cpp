// The steering benchmark (issue 14): does the operator steer? For every YCB object and hand, reference
// form-closure grasps are planned without targets; then every search variable is targeted at a
// reference, once exactly and once with an operator's noise (5 % of each amplitude's range, 5 mm, 5°),
// at σ ∈ {none, 0.3, 0.6, 0.9, 1}, with several seeds. Each trial asks for the first answering
// form-closure grasp within the budget and measures it against the reference grasp:
//   - palm orientation: the angle between the closed palms, degrees;
//   - palm position: the distance between the closed palms' origins, cm;
//   - a1: |a1 − a1_ref| / range of the searched (pre-grasp) amplitudes;
//   - the time to that grasp (a failure counts as the budget).
//
// Run: build/bench/steering [--hands human20,shadow,barrett] [--refs 5] [--seeds 3] [--budget 1]
//                           [--threads 2] [--csv trials.csv] [--ycb DIR] [--for-physics] [object ...]
// --for-physics plans every grasp, references included, for physics (plan_for.hpp: μ 0.6 on the convex
// decomposition, ε ≥ 0.05, 0.02 for parallel jaws), as run and eval do by default.
// Prints one row per (noise, σ): medians of the distances, success within the budget, median and p95
// time; then whether every distance falls strictly with σ. Needs ../shared/data (the YCB meshes).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/plan_for.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

using namespace eigengrasp;
using eigengrasp::bench::percentile;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string x; std::getline(in, x, ',');)
    if (!x.empty()) out.push_back(x);
  return out;
}

struct Row {
  std::vector<double> orientation_deg, position_cm, a1, time_ms;
  int trials = 0, ok = 0, within1 = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> hands{"human20", "shadow", "barrett"}, objects;
  int refs = 5, seeds = 3, threads = 2;
  double budget = 1.0;
  PlanFor purpose = PlanFor::Geometry;
  std::string ycb = std::string(EIGENGRASP_SHARED_DATA) + "/ycb-elpis/ycb", csv_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--hands") && i + 1 < argc)
      hands = split(argv[++i]);
    else if (!std::strcmp(argv[i], "--refs") && i + 1 < argc)
      refs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc)
      seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc)
      budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc)
      csv_path = argv[++i];
    else if (!std::strcmp(argv[i], "--ycb") && i + 1 < argc)
      ycb = argv[++i];
    else if (!std::strcmp(argv[i], "--for-physics"))
      purpose = PlanFor::Physics;
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "steering: unknown option %s\n", argv[i]);
      return 2;
    } else
      objects.emplace_back(argv[i]);
  }
  if (!fs::is_directory(ycb)) {
    std::fprintf(stderr, "steering: %s: no YCB folder (the benchmark needs ../shared/data)\n", ycb.c_str());
    return 2;
  }
  if (objects.empty())
    for (const auto& e : fs::directory_iterator(ycb))
      if (fs::exists(e.path() / "google_16k/textured.obj")) objects.push_back(e.path().filename().string());
  std::sort(objects.begin(), objects.end());
  const std::vector<double> sigmas{-1.0, 0.3, 0.6, 0.9, 1.0};
  std::map<std::pair<int, int>, Row> rows;  // (noisy, σ index)
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "hand,object,ref,seed,noisy,sigma,success,time_ms,orientation_deg,position_cm,a1_distance,answers,steps\n";
  }
  std::mt19937_64 noise_rng(4242);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (const auto& hand_name : hands) {
    const HandModel hand = HandModel::load(std::string(EIGENGRASP_DATASETS_DIR) + "/hands/" + hand_name + "/hand.yaml");
    for (const auto& name : objects) {
      const PlanProfile profile = planProfile(purpose, hand);
      const auto mesh =
          planningShape(std::make_shared<const Mesh>(loadMesh(fs::path(ycb) / name / "google_16k/textured.obj").mesh),
                        profile.plan_on);
      PlannerOptions o;
      applyPlanProfile(profile, o);
      o.max_grasps = 1;
      o.threads = threads;
      std::vector<std::unique_ptr<GraspPlanner>> planners;  // one per seed, reused for every target
      for (int s = 0; s < seeds; ++s) {
        o.seed = static_cast<std::uint64_t>(s + 1);
        planners.push_back(std::make_unique<GraspPlanner>(hand, mesh, o));
      }
      const GraspSearchSpace& space = planners[0]->searchSpace();
      const auto& vars = space.variables();
      const int b = space.amplitudeCount();
      // Reference grasps: planned without targets, each with a seed of its own (not timed).
      std::vector<PlannedGrasp> references;
      for (int r = 0; r < refs; ++r) {
        PlannerOptions ro = o;
        ro.seed = 1000 + static_cast<std::uint64_t>(r);
        const PlanResult ref =
            GraspPlanner(hand, mesh, ro)
                .plan({}, TerminationCondition::timeBudget(5.0) || TerminationCondition::solutions(1));
        if (!ref.grasps.empty()) references.push_back(ref.grasps[0]);
      }
      int done = 0;
      // With no target the result depends on the seed only: one trial per seed, measured against every
      // reference (the distance of a grasp that ignores the operator to each operator's wish).
      std::vector<PlanResult> free_runs;
      for (int s = 0; s < seeds && !references.empty(); ++s)
        free_runs.push_back(planners[static_cast<std::size_t>(s)]->plan(
            {}, TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(1)));
      for (std::size_t r = 0; r < references.size(); ++r) {
        const PlannedGrasp& ref = references[r];
        for (int noisy = 0; noisy < 2; ++noisy) {
          std::vector<double> target = ref.values;
          if (noisy) {  // an operator's error: 5 % of range on amplitudes, 5 mm and 5° on the palm
            for (int k = 0; k < b; ++k)
              target[static_cast<std::size_t>(k)] =
                  std::clamp(target[static_cast<std::size_t>(k)] +
                                 0.05 * vars[static_cast<std::size_t>(k)].range() * gauss(noise_rng),
                             vars[static_cast<std::size_t>(k)].min, vars[static_cast<std::size_t>(k)].max);
            Transform T = space.T_object_palm(ref.values, hand.T_palm_approach());
            const Vec3 axis = Vec3(gauss(noise_rng), gauss(noise_rng), gauss(noise_rng)).normalized();
            const Vec3 dir = Vec3(gauss(noise_rng), gauss(noise_rng), gauss(noise_rng)).normalized();
            T.linear() = Eigen::AngleAxisd(5.0 * std::numbers::pi / 180.0, axis).toRotationMatrix() * T.linear();
            T.translation() += 0.005 * dir;
            const std::vector<double> w = space.wristValues(T, hand.T_palm_approach());
            for (int k = 0; k < 6; ++k)
              target[static_cast<std::size_t>(b + k)] =
                  std::clamp(w[static_cast<std::size_t>(k)], vars[static_cast<std::size_t>(b + k)].min,
                             vars[static_cast<std::size_t>(b + k)].max);
          }
          for (std::size_t si = 0; si < sigmas.size(); ++si) {
            const double sigma = sigmas[si];
            std::vector<PlannerTarget> targets;
            if (sigma >= 0.0)
              for (std::size_t k = 0; k < vars.size(); ++k) targets.push_back({vars[k].name, target[k], sigma});
            for (int s = 0; s < seeds; ++s) {
              const PlanResult res = sigma < 0.0 ? free_runs[static_cast<std::size_t>(s)]
                                                 : planners[static_cast<std::size_t>(s)]->plan(
                                                       targets, TerminationCondition::timeBudget(budget) ||
                                                                    TerminationCondition::solutions(1));
              Row& row = rows[{noisy, static_cast<int>(si)}];
              ++row.trials;
              const bool ok = res.answering > 0;
              double t = budget, od = std::nan(""), pd = std::nan(""), ad = std::nan("");
              if (ok) {
                const PlannedGrasp& g = res.grasps[0];
                t = g.time_found;
                od = Eigen::AngleAxisd(ref.T_object_palm.linear().transpose() * g.T_object_palm.linear()).angle() *
                     180.0 / std::numbers::pi;
                pd = 100.0 * (ref.T_object_palm.translation() - g.T_object_palm.translation()).norm();
                ad = std::abs(g.values[0] - ref.values[0]) / vars[0].range();
                ++row.ok;
                if (t <= 1.0) ++row.within1;
                row.orientation_deg.push_back(od);
                row.position_cm.push_back(pd);
                row.a1.push_back(ad);
              }
              row.time_ms.push_back(1e3 * t);
              if (csv)
                csv << hand_name << ',' << name << ',' << r << ',' << s + 1 << ',' << noisy << ','
                    << (sigma < 0 ? std::string("none") : std::to_string(sigma).substr(0, 3)) << ',' << ok << ','
                    << 1e3 * t << ',' << od << ',' << pd << ',' << ad << ',' << res.answering << ',' << res.steps
                    << '\n';
              ++done;
            }
          }
        }
      }
      std::fprintf(stderr, "%s %s: %zu references, %d trials\n", hand_name.c_str(), name.c_str(), references.size(),
                   done);
    }
  }
  std::printf(
      "| targets | σ | trials | palm orientation (median °) | palm position (median cm) | a1 distance (median) | "
      "answering within budget | within 1 s | median ms | p95 ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (int noisy = 0; noisy < 2; ++noisy) {
    double prev_o = 1e9, prev_p = 1e9, prev_a = 1e9;
    bool monotone = true;
    for (std::size_t si = 0; si < sigmas.size(); ++si) {
      const Row& row = rows[{noisy, static_cast<int>(si)}];
      const double o = percentile(row.orientation_deg, 0.5), p = percentile(row.position_cm, 0.5),
                   a = percentile(row.a1, 0.5);
      if (si > 0 && !(o < prev_o && p < prev_p && a < prev_a)) monotone = false;
      prev_o = o, prev_p = p, prev_a = a;
      std::printf("| %s | %s | %d | %.1f | %.2f | %.3f | %.1f %% | %.1f %% | %.1f | %.1f |\n",
                  noisy ? "noisy" : "exact", sigmas[si] < 0 ? "none" : std::to_string(sigmas[si]).substr(0, 3).c_str(),
                  row.trials, o, p, a, 100.0 * row.ok / std::max(row.trials, 1),
                  100.0 * row.within1 / std::max(row.trials, 1), percentile(row.time_ms, 0.5),
                  percentile(row.time_ms, 0.95));
    }
    std::printf("%s targets: every median distance falls strictly with σ: %s\n", noisy ? "noisy" : "exact",
                monotone ? "yes" : "NO");
  }
  return 0;
}
