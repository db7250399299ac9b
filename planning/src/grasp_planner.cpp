#include "eigengrasp/planning/grasp_planner.hpp"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "grasp_chain.hpp"

namespace eigengrasp {

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::Found:
      return "found";
    case PlanStatus::FarFromIntent:
      return "far_from_intent";
    case PlanStatus::Timeout:
      return "timeout";
    case PlanStatus::NoLegalStart:
      return "no_legal_start";
    case PlanStatus::AllRejected:
      return "all_rejected";
    case PlanStatus::Cancelled:
      return "cancelled";
  }
  return "?";
}

struct GraspPlanner::Impl {
  const HandModel& hand;
  std::shared_ptr<const Mesh> object;
  HandScene hand_scene;
  Vec3 center;
  double max_radius;
  GraspSearchSpace space;
  SelfCollision self_collision;
  detail::JawSeeding jaw_seeding;

  Impl(const HandModel& h, std::shared_ptr<const Mesh> o, bool self)
      : hand(h),
        object(std::move(o)),
        hand_scene(HandScene::build(h, object, Transform::Identity(), false)),
        center(object->centerOfMass()),
        max_radius(object->maxRadius()),
        space(h, object->bounds()),
        self_collision(self ? SelfCollision::build(h, hand_scene) : SelfCollision()),
        jaw_seeding(h.jawPairs().empty() ? detail::JawSeeding() : detail::JawSeeding(h, *object)) {}
};

GraspPlanner::GraspPlanner(const HandModel& hand, std::shared_ptr<const Mesh> object, PlannerOptions options)
    : options_(std::move(options)) {
  detail::requirePlannableObject(object.get(), "plan");
  if (options_.threads < 1 || options_.threads > 64)
    throw Error(ErrorCode::InvalidArgument, "plan", "threads must be in [1, 64]");
  if (options_.chains < 1 || options_.chains > 256)
    throw Error(ErrorCode::InvalidArgument, "plan", "chains must be in [1, 256]");
  if (options_.round_steps < 1 || options_.round_steps > 100000)
    throw Error(ErrorCode::InvalidArgument, "plan", "round_steps must be in [1, 100000]");
  if (options_.max_grasps < 1) throw Error(ErrorCode::InvalidArgument, "plan", "max_grasps must be ≥ 1");
  if (!(options_.closure_friction >= 0.0 && options_.closure_friction <= 10.0) ||
      !(options_.min_epsilon >= 0.0 && options_.min_epsilon < 1.0) ||
      !(options_.min_margin >= 0.0 && options_.min_margin <= 1000.0))
    throw Error(ErrorCode::InvalidArgument, "plan",
                "closure_friction must be in [0, 10], min_epsilon in [0, 1) and min_margin in [0, 1000] N");
  if (options_.best_candidate_steps < 0 || options_.restart_steps < 1)
    throw Error(ErrorCode::InvalidArgument, "plan", "best_candidate_steps must be ≥ 0 and restart_steps ≥ 1");
  detail::normalizeWorkspace(options_, "plan");
  impl_ = std::make_unique<Impl>(hand, std::move(object), options_.self_collision);
  impl_->space.setTrustRegion(options_.trust_region);
}

GraspPlanner::~GraspPlanner() = default;

const GraspSearchSpace& GraspPlanner::searchSpace() const {
  return impl_->space;
}
const HandScene& GraspPlanner::scene() const {
  return impl_->hand_scene;
}

double GraspPlanner::distance(const Transform& a, const Transform& b) const {
  return detail::stateDistance(a, b, impl_->max_radius);
}

PlanResult GraspPlanner::plan(const std::vector<PlannerTarget>& targets, const TerminationCondition& termination,
                              const std::function<void(const PlannedGrasp&)>& on_found) const {
  GraspSearchSpace space = impl_->space;
  for (const auto& t : targets) space.setTarget(t.variable, t.value, t.confidence);
  const HandModel& hand = impl_->hand;
  const HandScene& hs = impl_->hand_scene;
  const GraspEnergy energy(hand, hs.scene, hs.object, impl_->center, impl_->max_radius, options_.energy,
                           options_.closure_friction);
  const detail::ChainContext context{hand,
                                     hs,
                                     energy,
                                     impl_->center,
                                     impl_->max_radius,
                                     options_,
                                     impl_->self_collision,
                                     *impl_->object,
                                     impl_->jaw_seeding};

  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int capacity = options_.max_grasps;
  const int n_chains = options_.chains;
  const int n_threads = std::min(options_.threads, n_chains);
  const long R = options_.round_steps;
  detail::ChainCounters counters;
  std::mutex rejection_mutex;
  std::string last_rejection;

  std::vector<std::unique_ptr<detail::GraspChain>> chains;
  for (int c = 0; c < n_chains; ++c)
    chains.push_back(std::make_unique<detail::GraspChain>(
        context, space, options_.seed * 1000003ULL + static_cast<std::uint64_t>(c), c));

  // Each chain's finds of the round: grasps with ε known and accepted, stamped with their step and chain.
  std::vector<std::vector<PlannedGrasp>> finds(static_cast<std::size_t>(n_chains));
  std::vector<PlannedGrasp> answering, far;
  long round = 0;       // rounds merged
  long done_steps = 0;  // steps of the merged rounds
  // `finished` is written only by the merge, which runs before any thread leaves the barrier, so every
  // thread reads the same value; a worker that must stop early raises `aborted` and still arrives.
  bool finished = false;
  std::atomic<bool> aborted{false};
  std::atomic<StopReason> stop_reason{StopReason::None};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto fail = [&] {
    const std::lock_guard<std::mutex> lock(failure_mutex);
    if (!failure) failure = std::current_exception();
    aborted.store(true);
  };
  auto distinctFrom = [&](const std::vector<PlannedGrasp>& kept, const PlannedGrasp& g) {
    return std::none_of(kept.begin(), kept.end(), [&](const PlannedGrasp& k) {
      return distance(k.T_object_palm, g.T_object_palm) < options_.distinct;
    });
  };

  // The merge, on one thread while the others wait: finds in (step, chain) order, so the same on any
  // thread count.
  auto merge = [&]() noexcept {
    try {
      std::vector<PlannedGrasp> all;
      for (auto& f : finds) {
        for (auto& x : f) all.push_back(std::move(x));
        f.clear();
      }
      std::sort(all.begin(), all.end(), [](const PlannedGrasp& a, const PlannedGrasp& b) {
        return a.step != b.step ? a.step < b.step : a.chain < b.chain;
      });
      for (PlannedGrasp& g : all) {
        if (static_cast<int>(answering.size()) >= capacity) break;
        if (g.intent.answers) {
          if (!distinctFrom(answering, g)) continue;
          answering.push_back(std::move(g));
          if (on_found) on_found(answering.back());
        } else if (static_cast<int>(far.size()) < capacity && distinctFrom(far, g)) {
          far.push_back(std::move(g));
        }
      }
      ++round;
      done_steps = counters.steps.load();
      if (aborted.load() || static_cast<int>(answering.size()) >= capacity) {
        finished = true;
      } else if (const StopReason why = termination.why({done_steps, static_cast<int>(answering.size())});
                 why != StopReason::None) {
        stop_reason.store(why);
        finished = true;
      }
    } catch (...) {
      fail();
      finished = true;
    }
  };
  std::barrier sync(n_threads, merge);

  auto worker = [&](int t) {
    while (!finished) {
      try {
        const long base = round * R;
        const TerminationCondition::Progress frozen{done_steps, static_cast<int>(answering.size())};
        for (int c = t; c < n_chains && !aborted.load(std::memory_order_relaxed); c += n_threads) {
          detail::GraspChain& walker = *chains[static_cast<std::size_t>(c)];
          for (long k = 0; k < R; ++k) {
            // Between merges the counts are frozen: only a clock (or a caller's flag) can end a round early.
            if (const StopReason why = termination.why(frozen); why != StopReason::None) {
              stop_reason.store(why);
              aborted.store(true);
              break;
            }
            std::optional<detail::ClosedGrasp> closed = walker.step(counters);
            counters.steps.fetch_add(1, std::memory_order_relaxed);
            if (!closed) continue;
            const GraspQuality q = epsilonQuality(closed->wrenches);
            if (!q.force_closure) {  // qhull disagrees with the LP only on the edge of closure: not kept
              counters.open.fetch_add(1, std::memory_order_relaxed);
              continue;
            }
            if (q.epsilon < options_.min_epsilon) {
              counters.weak.fetch_add(1, std::memory_order_relaxed);
              continue;
            }
            closed->grasp.quality = q;
            closed->grasp.time_found = seconds();
            // A grasp the merge would drop as a duplicate of one kept in an earlier round is not asked
            // about (the lists change only in the merge, while every worker waits): the same result, without
            // a filter's cost (a simulation's tens of ms) for it.
            if (!distinctFrom(closed->grasp.intent.answers ? answering : far, closed->grasp)) {
              counters.duplicates.fetch_add(1, std::memory_order_relaxed);
              continue;
            }
            if (options_.accept) {
              GraspVerdict verdict = options_.accept(closed->grasp);
              if (!verdict.keep) {
                counters.rejected.fetch_add(1, std::memory_order_relaxed);
                const std::lock_guard<std::mutex> lock(rejection_mutex);
                last_rejection = std::move(verdict.reason);
                continue;
              }
              closed->grasp.accepted = std::move(verdict.detail);
              if (verdict.squeeze) closed->grasp.squeeze = std::move(*verdict.squeeze);
            }
            closed->grasp.time_evaluated = seconds();
            closed->grasp.step = base + k;  // the chain set grasp.chain
            finds[static_cast<std::size_t>(c)].push_back(std::move(closed->grasp));
          }
        }
      } catch (...) {
        fail();
      }
      sync.arrive_and_wait();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < n_threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  PlanResult result;
  result.seconds = seconds();
  result.steps = counters.steps.load();
  result.legal_steps = counters.legal_steps.load();
  result.candidates = counters.candidates.load();
  result.candidates_colliding = counters.colliding.load();
  result.candidates_open = counters.open.load();
  result.rejected = counters.rejected.load();
  result.duplicates = counters.duplicates.load();
  result.last_rejection = last_rejection;
  result.stopped = stop_reason.load();
  auto by_epsilon = [](const PlannedGrasp& a, const PlannedGrasp& b) { return a.quality.epsilon > b.quality.epsilon; };
  std::sort(answering.begin(), answering.end(), by_epsilon);
  std::sort(far.begin(), far.end(),
            [](const PlannedGrasp& a, const PlannedGrasp& b) { return a.intent.worst < b.intent.worst; });
  result.answering = static_cast<int>(answering.size());
  result.grasps = std::move(answering);
  for (auto& g : far) result.grasps.push_back(std::move(g));
  for (const auto& g : result.grasps)
    result.first_found = std::min(result.first_found.value_or(g.time_found), g.time_found);
  result.candidates_self_colliding = counters.self_colliding.load();
  result.candidates_weak = counters.weak.load();
  if (result.answering == 0 && !result.grasps.empty()) {
    result.status = PlanStatus::FarFromIntent;
    result.reason = std::to_string(result.grasps.size()) +
                    " form-closure grasps, none within the targets' trust regions (the nearest is " +
                    std::to_string(result.grasps[0].intent.worst) + " × its region's half-width away)";
  } else if (!result.grasps.empty()) {
    result.status = PlanStatus::Found;
    result.reason = std::to_string(result.grasps.size()) + " distinct force-closure grasps, the first after " +
                    std::to_string(*result.first_found) + " s";
  } else if (result.stopped == StopReason::Cancelled) {
    result.status = PlanStatus::Cancelled;
    result.reason = "cancelled after " + std::to_string(result.steps) + " steps, before any grasp";
  } else if (result.rejected > 0) {
    result.status = PlanStatus::AllRejected;
    result.reason = "all " + std::to_string(result.rejected) +
                    " force-closure grasps were dropped by the accept filter; the last: " + result.last_rejection;
  } else if (result.legal_steps == 0) {
    result.status = PlanStatus::NoLegalStart;
    result.reason = "no legal state in " + std::to_string(result.steps) +
                    " steps: the hand penetrated the object (or went below a support plane) everywhere it was tried";
  } else {
    result.status = PlanStatus::Timeout;
    result.reason =
        "stopped after " + std::to_string(result.steps) + " steps (" + std::to_string(result.seconds) + " s, " +
        std::to_string(result.candidates) + " pre-grasps tried: " + std::to_string(result.candidates_colliding) +
        " started in collision, " + std::to_string(result.candidates_open) + " closed without force closure" +
        (result.candidates_weak > 0 ? ", " + std::to_string(result.candidates_weak) + " closed with ε below " +
                                          std::to_string(options_.min_epsilon) +
                                          (options_.min_margin > 0 ? " or a squeeze resisting less than " +
                                                                         std::to_string(options_.min_margin) + " N"
                                                                   : "")
                                    : std::string()) +
        (result.rejected > 0 ? ", " + std::to_string(result.rejected) +
                                   " force-closure grasps dropped; the last: " + result.last_rejection
                             : std::string()) +
        ")";
  }
  return result;
}

}  // namespace eigengrasp
