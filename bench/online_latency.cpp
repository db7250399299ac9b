// Intent-to-answer latency of the on-line planner: from submit() of a new intent to the first grasp
// that answers it. human20 on the YCB mug (datasets/), intents made from recorded grasps (planned without
// input beforehand, their closed posture projected onto the subspace, palm pose as found) at one σ.
//
// Run: build/bench/online_latency [--intents N] [--sigma S] [--budget S]
// Prints the median, p95 and maximum latency, and how many intents got no grasp within the budget.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/online_planner.hpp"

using namespace eigengrasp;

int main(int argc, char** argv) {
  int intents = 100;
  double sigma = 0.5, budget = 10.0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--intents")) intents = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--sigma")) sigma = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--budget")) budget = std::atof(argv[++i]);
  }
  const std::string d = EIGENGRASP_DATASETS_DIR;
  const HandModel hand = HandModel::load(d + "/hands/human20/hand.yaml");
  const auto mug = std::make_shared<const Mesh>(loadMesh(d + "/objects/mug/mesh.obj").mesh);
  // Recorded grasps (not timed): 20 distinct ones, used in turn.
  PlannerOptions po;
  po.max_grasps = 20;
  po.seed = 4242;
  const PlanResult recorded = GraspPlanner(hand, mug, po).plan({}, TerminationCondition::timeBudget(20.0) || TerminationCondition::solutions(20));
  if (recorded.grasps.empty()) {
    std::fprintf(stderr, "online_latency: no recorded grasp: %s\n", recorded.reason.c_str());
    return 1;
  }
  std::mutex m;
  std::condition_variable cv;
  std::uint64_t answered = 0;  // the latest intent that got its first answer (a grasp or a give-up)
  std::vector<double> latencies;
  int gave_up = 0;
  OnlineOptions oo;
  oo.intent_budget = budget;
  oo.planner.max_grasps = 1;
  OnlinePlanner planner(hand, mug, oo, [&](const OnlineEvent& e) {
    if (e.intent == 0) return;
    std::lock_guard<std::mutex> lk(m);
    if (e.intent <= answered) return;
    if (e.type == OnlineEvent::Type::Grasp) latencies.push_back(e.latency);
    else ++gave_up;
    answered = e.intent;
    cv.notify_all();
  });
  for (int i = 1; i <= intents; ++i) {
    const PlannedGrasp& g = recorded.grasps[static_cast<std::size_t>(i) % recorded.grasps.size()];
    OperatorIntent in;
    in.sequence = static_cast<std::uint64_t>(i);
    in.T_object_palm = g.T_object_palm;
    in.posture = g.posture;  // projected onto the subspace by the planner
    in.confidence_all = sigma;
    planner.submit(in);
    std::unique_lock<std::mutex> lk(m);
    cv.wait(lk, [&] { return answered >= static_cast<std::uint64_t>(i); });
  }
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) { return latencies.empty() ? std::nan("") : 1e3 * latencies[static_cast<std::size_t>(p * (latencies.size() - 1))]; };
  std::printf("online_latency: human20 / mug, sigma %.2f, %d intents: median %.1f ms, p95 %.1f ms, max %.1f ms; %d gave up within %.0f s\n",
              sigma, intents, pct(0.5), pct(0.95), pct(1.0), gave_up, budget);
  return 0;
}
