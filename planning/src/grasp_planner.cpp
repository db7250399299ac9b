#include "eigengrasp/planning/grasp_planner.hpp"

#include <algorithm>
#include <atomic>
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
    case PlanStatus::Found: return "found";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::NoLegalStart: return "no_legal_start";
  }
  return "?";
}

namespace {

// A slot of the lock-free best list: written once by the thread that reserved it, then published.
struct Slot {
  std::atomic<bool> ready{false};
  PlannedGrasp grasp;
};

}  // namespace

struct GraspPlanner::Impl {
  const HandModel& hand;
  std::shared_ptr<const Mesh> object;
  HandScene hand_scene;
  Vec3 center;
  double max_radius;
  GraspSearchSpace space;

  Impl(const HandModel& h, std::shared_ptr<const Mesh> o)
      : hand(h),
        object(std::move(o)),
        hand_scene(HandScene::build(h, object, Transform::Identity(), false)),
        center(object->centerOfMass()),
        max_radius(object->maxRadius()),
        space(h, object->bounds()) {}
};

GraspPlanner::GraspPlanner(const HandModel& hand, std::shared_ptr<const Mesh> object, PlannerOptions options)
    : options_(std::move(options)) {
  detail::requirePlannableObject(object.get(), "plan");
  if (options_.threads < 1 || options_.threads > 64) throw Error(ErrorCode::InvalidArgument, "plan", "threads must be in [1, 64]");
  if (options_.max_grasps < 1) throw Error(ErrorCode::InvalidArgument, "plan", "max_grasps must be ≥ 1");
  if (options_.best_candidate_steps < 0 || options_.restart_steps < 1)
    throw Error(ErrorCode::InvalidArgument, "plan", "best_candidate_steps must be ≥ 0 and restart_steps ≥ 1");
  detail::normalizeSupports(options_.support_planes, "plan");
  impl_ = std::make_unique<Impl>(hand, std::move(object));
}

GraspPlanner::~GraspPlanner() = default;

const GraspSearchSpace& GraspPlanner::searchSpace() const { return impl_->space; }
const HandScene& GraspPlanner::scene() const { return impl_->hand_scene; }

double GraspPlanner::distance(const Transform& a, const Transform& b) const {
  return detail::stateDistance(a, b, impl_->max_radius);
}

PlanResult GraspPlanner::plan(const std::vector<PlannerTarget>& targets, const TerminationCondition& termination,
                              const std::function<void(const PlannedGrasp&)>& on_found) const {
  GraspSearchSpace space = impl_->space;
  for (const auto& t : targets) space.setTarget(t.variable, t.value, t.confidence);
  const HandModel& hand = impl_->hand;
  const HandScene& hs = impl_->hand_scene;
  const GraspEnergy energy(hand, hs.scene, hs.object, impl_->center, impl_->max_radius, options_.energy);
  const detail::ChainContext context{hand, hs, energy, impl_->center, impl_->max_radius, options_};

  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int capacity = options_.max_grasps;
  std::vector<Slot> slots(static_cast<std::size_t>(capacity));
  std::atomic<int> reserved{0}, published{0};
  detail::ChainCounters counters;
  std::atomic<bool> stop{false};
  std::mutex rejection_mutex;
  std::string last_rejection;

  auto chain = [&](int id) {
    detail::GraspChain walker(context, space, options_.seed * 1000003ULL + static_cast<std::uint64_t>(id), id);
    long local_steps = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      std::optional<detail::ClosedGrasp> closed = walker.step(counters);
      ++local_steps;
      // The shared count is updated every 32 steps; the stop is asked every step (a clock read next to a
      // step's ~10 µs), so that many chains on few cores still end close to a time budget.
      const long total = (local_steps & 31) == 0 ? counters.steps.fetch_add(32, std::memory_order_relaxed) + 32
                                                 : counters.steps.load(std::memory_order_relaxed) + (local_steps & 31);
      if (termination({total, published.load()})) stop.store(true);
      if (!closed) continue;
      const double found_at = seconds();
      // Distinct from every published grasp? (Concurrent finds are deduplicated at the end.)
      const int n = std::min(published.load(std::memory_order_acquire), capacity);
      bool same = false;
      for (int i = 0; i < n && !same; ++i)
        same = slots[static_cast<std::size_t>(i)].ready.load(std::memory_order_acquire) &&
               distance(slots[static_cast<std::size_t>(i)].grasp.T_object_palm, closed->grasp.T_object_palm) < options_.distinct;
      if (same) continue;
      const GraspQuality q = epsilonQuality(closed->wrenches);
      if (!q.force_closure) {  // qhull disagrees with the LP only on the edge of closure: not kept
        counters.open.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      closed->grasp.quality = q;
      closed->grasp.time_found = found_at;
      if (options_.accept) {
        if (std::string why = options_.accept(closed->grasp); !why.empty()) {
          counters.rejected.fetch_add(1, std::memory_order_relaxed);
          const std::lock_guard<std::mutex> lock(rejection_mutex);
          last_rejection = std::move(why);
          continue;
        }
      }
      const int slot = reserved.fetch_add(1);
      if (slot >= capacity) {
        stop.store(true);
        continue;
      }
      PlannedGrasp& g = slots[static_cast<std::size_t>(slot)].grasp;
      g = std::move(closed->grasp);
      g.time_evaluated = seconds();
      slots[static_cast<std::size_t>(slot)].ready.store(true, std::memory_order_release);
      published.fetch_add(1, std::memory_order_acq_rel);
      if (on_found) on_found(g);
      if (termination({counters.steps.load(), published.load()})) stop.store(true);
    }
    counters.steps.fetch_add(local_steps & 31, std::memory_order_relaxed);
  };

  // No exception leaves a chain (a caller's accept filter may throw): the first one stops every chain
  // and is rethrown here once all have joined.
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto guarded = [&](int id) {
    try {
      chain(id);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      stop.store(true);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < options_.threads; ++t) pool.emplace_back(guarded, t);
  guarded(0);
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
  result.last_rejection = last_rejection;
  const int n = std::min(published.load(), capacity);
  for (int i = 0; i < n; ++i) {
    const PlannedGrasp& g = slots[static_cast<std::size_t>(i)].grasp;
    const bool duplicate = std::any_of(result.grasps.begin(), result.grasps.end(),
                                       [&](const PlannedGrasp& k) { return distance(k.T_object_palm, g.T_object_palm) < options_.distinct; });
    if (!duplicate) result.grasps.push_back(g);
  }
  std::sort(result.grasps.begin(), result.grasps.end(),
            [](const PlannedGrasp& a, const PlannedGrasp& b) { return a.quality.epsilon > b.quality.epsilon; });
  if (!result.grasps.empty()) {
    result.status = PlanStatus::Found;
    result.reason = std::to_string(result.grasps.size()) + " distinct force-closure grasps, the first after " +
                    std::to_string(std::min_element(result.grasps.begin(), result.grasps.end(), [](const auto& a, const auto& b) {
                                     return a.time_found < b.time_found;
                                   })->time_found) + " s";
  } else if (result.legal_steps == 0) {
    result.status = PlanStatus::NoLegalStart;
    result.reason = "no legal state in " + std::to_string(result.steps) + " steps: the hand penetrated the object (or went below a support plane) everywhere it was tried";
  } else {
    result.status = PlanStatus::Timeout;
    result.reason = "stopped after " + std::to_string(result.steps) + " steps (" + std::to_string(result.seconds) + " s, " +
                    std::to_string(result.candidates) + " pre-grasps tried: " + std::to_string(result.candidates_colliding) +
                    " started in collision, " + std::to_string(result.candidates_open) + " closed without force closure" +
                    (result.rejected > 0 ? ", " + std::to_string(result.rejected) + " force-closure grasps dropped; the last: " + result.last_rejection : std::string()) + ")";
  }
  return result;
}

}  // namespace eigengrasp
