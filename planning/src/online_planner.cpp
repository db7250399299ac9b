#include "eigengrasp/planning/online_planner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "eigengrasp/core/error.hpp"
#include "grasp_chain.hpp"

namespace eigengrasp {

const char* toString(OnlineEvent::Type type) {
  switch (type) {
    case OnlineEvent::Type::Grasp:
      return "grasp";
    case OnlineEvent::Type::GaveUp:
      return "gave_up";
    case OnlineEvent::Type::Done:
      return "done";
    case OnlineEvent::Type::Superseded:
      return "superseded";
  }
  return "?";
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
[[noreturn]] void refuse(std::uint64_t seq, const std::string& why) {
  throw Error(ErrorCode::InvalidArgument, "intent " + std::to_string(seq), why);
}
}  // namespace

struct OnlinePlanner::Impl {
  const HandModel& hand;
  std::shared_ptr<const Mesh> object;
  OnlineOptions options;
  std::function<void(const OnlineEvent&)> on_event;
  HandScene hand_scene;
  Vec3 center;
  double max_radius;
  GraspSearchSpace base_space;
  SelfCollision self_collision;
  GraspEnergy energy;
  detail::JawSeeding jaw_seeding;
  detail::ChainContext context;
  detail::ChainCounters counters;

  // The current intent, under `m`. Chains notice a new one through `version` without taking the lock.
  mutable std::mutex m;
  mutable std::condition_variable cv;
  std::mutex emit_m;  // events go out one at a time, in the order they were decided
  std::atomic<std::uint64_t> version{0};
  std::atomic<bool> finished{false};  // the chains idle: the intent has its grasps or ran out of time
  std::atomic<bool> settled{false};   // … and its last event (Done or GaveUp) has been delivered
  std::atomic<bool> stopping{false};
  GraspSearchSpace space;
  std::uint64_t sequence = 0;
  Clock::time_point received = Clock::now();
  std::vector<PlannedGrasp> found;
  std::deque<PlannedGrasp> pool;  // the latest form-closure grasps of any intent, newest last
  static constexpr std::size_t kPool = 64;

  std::vector<std::thread> threads;

  Impl(const HandModel& h, std::shared_ptr<const Mesh> o, OnlineOptions opt, std::function<void(const OnlineEvent&)> cb)
      : hand(h),
        object(std::move(o)),
        options(std::move(opt)),
        on_event(std::move(cb)),
        hand_scene(HandScene::build(h, object, Transform::Identity(), false)),
        center(object->centerOfMass()),
        max_radius(object->maxRadius()),
        base_space(h, object->bounds()),
        self_collision(options.planner.self_collision ? SelfCollision::build(h, hand_scene) : SelfCollision()),
        energy(h, hand_scene.scene, hand_scene.object, center, max_radius, options.planner.energy,
               options.planner.closure_friction),
        jaw_seeding(h.jawPairs().empty() ? detail::JawSeeding() : detail::JawSeeding(h, *object)),
        context{h, hand_scene, energy, center, max_radius, options.planner, self_collision, *object, jaw_seeding},
        space(base_space) {
    base_space.setTrustRegion(options.planner.trust_region);
    space = base_space;
  }

  // Called with `lk` holding `m`: hands the event to the emitter in order, then lets `m` go.
  void emit(std::unique_lock<std::mutex>& lk, const OnlineEvent& e) {
    std::unique_lock<std::mutex> out(emit_m);
    lk.unlock();
    if (on_event) on_event(e);
  }

  void finish(std::unique_lock<std::mutex>& lk, OnlineEvent::Type type, const std::string& reason) {
    finished.store(true, std::memory_order_release);
    OnlineEvent e;
    e.type = type;
    e.intent = sequence;
    e.latency = since(received);
    e.grasps = static_cast<int>(found.size());
    e.reason = reason;
    const std::uint64_t seen = version.load();
    emit(lk, e);
    lk.lock();
    if (version.load() == seen) settled.store(true, std::memory_order_release);
    cv.notify_all();
    lk.unlock();
  }

  void checkBudget(std::uint64_t seen) {
    std::unique_lock<std::mutex> lk(m);
    if (version.load() != seen || finished.load() || since(received) < options.intent_budget) return;
    if (found.empty())
      finish(lk, OnlineEvent::Type::GaveUp,
             "no form-closure grasp within " + std::to_string(options.intent_budget) + " s");
    else
      finish(lk, OnlineEvent::Type::Done, "budget of " + std::to_string(options.intent_budget) + " s used");
  }

  // Whether a grasp is distinct from every grasp reported for the current intent.
  bool distinct(const PlannedGrasp& g) const {
    for (const auto& f : found)
      if (detail::stateDistance(f.T_object_palm, g.T_object_palm, max_radius) < options.planner.distinct) return false;
    return true;
  }

  // Called with `lk` holding `m`, `g` answering the current intent and distinct: reports it (and Done
  // once the intent has its grasps), then lets `m` go.
  void report(std::unique_lock<std::mutex>& lk, PlannedGrasp g) {
    g.time_found = g.time_evaluated = since(received);
    found.push_back(g);
    OnlineEvent e;
    e.type = OnlineEvent::Type::Grasp;
    e.intent = sequence;
    e.latency = g.time_found;
    e.grasp = std::move(g);
    e.grasps = static_cast<int>(found.size());
    if (static_cast<int>(found.size()) >= options.planner.max_grasps) {
      const std::uint64_t seen = version.load();
      std::unique_lock<std::mutex> out(emit_m);  // the grasp first, then Done
      lk.unlock();
      if (on_event) on_event(e);
      out.unlock();
      lk.lock();
      if (version.load() == seen && !finished.load())
        finish(lk, OnlineEvent::Type::Done, std::to_string(found.size()) + " grasps found");
      else
        lk.unlock();
      return;
    }
    emit(lk, e);
  }

  void publish(std::uint64_t seen, detail::ClosedGrasp& closed) {
    const GraspQuality q = epsilonQuality(closed.wrenches);  // outside the lock: the hull is the slow part
    if (!q.force_closure || q.epsilon < options.planner.min_epsilon) return;
    closed.grasp.quality = q;
    if (options.planner.accept) {  // outside the lock too: a reach check takes ms
      GraspVerdict verdict = options.planner.accept(closed.grasp);
      if (!verdict.keep) return;
      closed.grasp.accepted = std::move(verdict.detail);
      if (verdict.squeeze) closed.grasp.squeeze = std::move(*verdict.squeeze);
    }
    std::unique_lock<std::mutex> lk(m);
    pool.push_back(closed.grasp);
    if (pool.size() > kPool) pool.pop_front();
    if (finished.load()) return;
    PlannedGrasp g = std::move(closed.grasp);
    if (version.load() != seen) {  // found for an earlier intent: it answers this one only inside its trust regions
      g.intent = space.distanceToIntent(g.values, g.T_object_palm, hand.T_palm_approach());
      if (!g.intent.answers) return;
    }
    if (!distinct(g)) return;
    report(lk, std::move(g));
  }

  // A chain's exception (a caller's accept filter, an allocation) ends the current intent with GaveUp
  // and its reason; it never leaves the thread, and the chain starts again for the next intent.
  void worker(int id) {
    while (!stopping.load()) {
      try {
        run(id);
      } catch (const std::exception& e) {
        fail(e.what());
      } catch (...) {
        fail("unknown exception");
      }
    }
  }

  void fail(const std::string& what) {
    std::unique_lock<std::mutex> lk(m);
    if (finished.load()) return;
    finish(lk, OnlineEvent::Type::GaveUp, "a planning chain failed: " + what);
  }

  void run(int id) {
    std::uint64_t seen;
    GraspSearchSpace local = base_space;
    {
      std::lock_guard<std::mutex> lk(m);
      seen = version.load();
      local = space;
    }
    detail::GraspChain chain(context, local, options.planner.seed * 1000003ULL + static_cast<std::uint64_t>(id), id);
    long n = 0;
    while (!stopping.load(std::memory_order_relaxed)) {
      if (version.load(std::memory_order_acquire) != seen) {
        {
          std::lock_guard<std::mutex> lk(m);
          seen = version.load();
          local = space;
        }
        chain.retarget(local);  // the next step already samples around the new targets
      }
      if (finished.load(std::memory_order_acquire)) {
        std::unique_lock<std::mutex> lk(m);
        cv.wait(lk, [&] { return stopping.load() || version.load() != seen || !finished.load(); });
        continue;
      }
      std::optional<detail::ClosedGrasp> closed = chain.step(counters);
      counters.steps.fetch_add(1, std::memory_order_relaxed);
      if ((++n & 31) == 0) checkBudget(seen);
      if (closed) publish(seen, *closed);
    }
  }

  // Validates an intent against the current targets and returns the search space it leads to.
  GraspSearchSpace apply(const OperatorIntent& in) const {
    const std::uint64_t seq = in.sequence;
    if (seq <= sequence) refuse(seq, "out of order: intent " + std::to_string(sequence) + " came already");
    if (!std::isfinite(in.timestamp)) refuse(seq, "timestamp is not finite");
    GraspSearchSpace next = space;
    if (in.clear) next.clearTargets();
    std::map<std::string, double> values;
    const auto& vars = next.variables();
    const int b = next.amplitudeCount();
    if (in.T_object_palm) {
      if (!in.T_object_palm->matrix().allFinite()) refuse(seq, "wrist pose is not finite");
      Transform palm = *in.T_object_palm;
      if (options.slide_along_approach) {  // the approach ray to just before the surface
        const Transform A = palm * hand.T_palm_approach();
        const Vec3 z = A.linear().col(2);
        const RayHit hit =
            hand_scene.scene.castRay({A.translation(), z, 0.0, 2.0 * max_radius + 1.0}, hand_scene.object);
        if (hit.hit && hit.t > options.approach_standoff) palm.translation() += (hit.t - options.approach_standoff) * z;
      }
      const std::vector<double> w = next.wristValues(palm, hand.T_palm_approach());
      for (int k = 0; k < 6; ++k) values[vars[static_cast<std::size_t>(b + k)].name] = w[static_cast<std::size_t>(k)];
    }
    if (in.amplitudes && in.posture) refuse(seq, "give amplitudes or a posture, not both");
    if (in.amplitudes) {
      if (in.amplitudes->size() != b)
        refuse(seq, std::to_string(in.amplitudes->size()) + " amplitudes for " + std::to_string(b) + " eigengrasps");
      if (!in.amplitudes->allFinite()) refuse(seq, "amplitudes are not finite");
      for (int k = 0; k < b; ++k) values[vars[static_cast<std::size_t>(k)].name] = (*in.amplitudes)[k];
    }
    if (in.posture) {
      if (in.posture->size() != hand.postureSize())
        refuse(seq, std::to_string(in.posture->size()) + " posture values for " + std::to_string(hand.postureSize()) +
                        " joints");
      if (!in.posture->allFinite()) refuse(seq, "posture is not finite");
      // Projected onto the subspace (least squares), then held to the amplitude ranges: a recorded posture
      // lies outside the low-dimensional subspace, and its projection may too.
      const Eigen::VectorXd a = hand.eigengrasps().project(*in.posture);
      for (int k = 0; k < b; ++k)
        values[vars[static_cast<std::size_t>(k)].name] =
            std::clamp(a[k], vars[static_cast<std::size_t>(k)].min, vars[static_cast<std::size_t>(k)].max);
    }
    if (!std::isfinite(in.confidence_all) || in.confidence_all < 0.0 || in.confidence_all > 1.0)
      refuse(seq, "confidence " + std::to_string(in.confidence_all) + " is outside [0, 1]");
    for (const auto& [name, sigma] : in.confidence) {
      if (!std::isfinite(sigma) || sigma < 0.0 || sigma > 1.0)
        refuse(seq, "confidence of " + name + " is outside [0, 1]");
      int i = -1;
      try {
        i = next.index(name);
      } catch (const Error& e) {
        refuse(seq, e.what());
      }
      if (!values.count(vars[static_cast<std::size_t>(i)].name) && !vars[static_cast<std::size_t>(i)].target.active)
        refuse(seq, "a confidence for " + name + ", which has no target value");
    }
    for (const auto& [name, value] : values) {
      const auto c = in.confidence.find(name);
      try {
        next.setTarget(name, value, c == in.confidence.end() ? in.confidence_all : c->second);
      } catch (const Error& e) {
        refuse(seq, e.what());
      }
    }
    for (const auto& [name, sigma] : in.confidence) {  // σ alone: keep the value, change the confidence
      const SearchVariable& v = next.variables()[static_cast<std::size_t>(next.index(name))];
      if (!values.count(v.name)) next.setTarget(name, v.target.value, sigma);
    }
    return next;
  }
};

OnlinePlanner::OnlinePlanner(const HandModel& hand, std::shared_ptr<const Mesh> object, OnlineOptions options,
                             std::function<void(const OnlineEvent&)> on_event) {
  detail::requirePlannableObject(object.get(), "online");
  if (options.planner.threads < 1 || options.planner.threads > 64)
    throw Error(ErrorCode::InvalidArgument, "online", "threads must be in [1, 64]");
  if (options.planner.max_grasps < 1) throw Error(ErrorCode::InvalidArgument, "online", "max_grasps must be ≥ 1");
  if (options.planner.best_candidate_steps < 0 || options.planner.restart_steps < 1)
    throw Error(ErrorCode::InvalidArgument, "online", "best_candidate_steps must be ≥ 0 and restart_steps ≥ 1");
  if (!(options.intent_budget > 0.0) || !std::isfinite(options.intent_budget))
    throw Error(ErrorCode::InvalidArgument, "online", "the intent budget must be a positive number of seconds");
  detail::normalizeWorkspace(options.planner, "online");
  impl_ = std::make_unique<Impl>(hand, std::move(object), std::move(options), std::move(on_event));
  for (int t = 0; t < impl_->options.planner.threads; ++t) impl_->threads.emplace_back([this, t] { impl_->worker(t); });
}

OnlinePlanner::~OnlinePlanner() {
  stop();
}

void OnlinePlanner::stop() {
  if (!impl_) return;
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stopping.store(true);
  }
  impl_->cv.notify_all();
  for (auto& t : impl_->threads)
    if (t.joinable()) t.join();
  impl_->threads.clear();
}

void OnlinePlanner::submit(const OperatorIntent& intent) {
  Impl& s = *impl_;
  std::unique_lock<std::mutex> lk(s.m);
  GraspSearchSpace next = s.apply(intent);  // throws, changing nothing, on a bad intent
  std::optional<OnlineEvent> superseded;
  if (!s.finished.load()) {
    superseded.emplace();
    superseded->type = OnlineEvent::Type::Superseded;
    superseded->intent = s.sequence;
    superseded->latency = since(s.received);
    superseded->grasps = static_cast<int>(s.found.size());
    superseded->reason = "intent " + std::to_string(intent.sequence) + " replaced it";
  }
  s.space = std::move(next);
  s.sequence = intent.sequence;
  s.received = Clock::now();
  s.found.clear();
  s.finished.store(false, std::memory_order_release);
  s.settled.store(false, std::memory_order_release);
  const std::uint64_t mine = s.version.fetch_add(1, std::memory_order_acq_rel) + 1;
  // The grasps found for earlier intents that lie in this one's trust regions answer it at once.
  std::vector<PlannedGrasp> answers;
  for (auto it = s.pool.rbegin(); it != s.pool.rend(); ++it) {
    PlannedGrasp g = *it;
    g.intent = s.space.distanceToIntent(g.values, g.T_object_palm, s.hand.T_palm_approach());
    if (!g.intent.answers) continue;
    bool same = false;
    for (const auto& a : answers)
      same = same || detail::stateDistance(a.T_object_palm, g.T_object_palm, s.max_radius) < s.options.planner.distinct;
    if (!same) answers.push_back(std::move(g));
  }
  if (superseded) {
    s.emit(lk, *superseded);  // before anything of the new intent
    lk.lock();
  }
  for (auto& g : answers) {
    if (s.finished.load() || s.version.load() != mine) break;  // done already, or a newer intent came
    if (!s.distinct(g)) continue;                              // a chain reported it meanwhile
    s.report(lk, std::move(g));
    lk.lock();
  }
  lk.unlock();
  s.cv.notify_all();
}

bool OnlinePlanner::idle() const {
  return impl_->settled.load(std::memory_order_acquire);
}

bool OnlinePlanner::waitIdle(double timeout_s) const {
  std::unique_lock<std::mutex> lk(impl_->m);
  return impl_->cv.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return impl_->settled.load(); });
}

const GraspSearchSpace& OnlinePlanner::searchSpace() const {
  return impl_->base_space;
}

std::uint64_t OnlinePlanner::currentIntent() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->sequence;
}

long OnlinePlanner::steps() const {
  return impl_->counters.steps.load();
}

}  // namespace eigengrasp
