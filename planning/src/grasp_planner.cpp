#include "eigengrasp/planning/grasp_planner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/planning/simulated_annealing.hpp"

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
  if (!object || object->empty()) throw Error(ErrorCode::InvalidArgument, "plan", "the object mesh is empty");
  if (!object->closed())
    throw Error(ErrorCode::InvalidArgument, "plan", "the object mesh is open (not watertight): inside and outside are undefined");
  if (options_.threads < 1 || options_.threads > 64) throw Error(ErrorCode::InvalidArgument, "plan", "threads must be in [1, 64]");
  if (options_.max_grasps < 1) throw Error(ErrorCode::InvalidArgument, "plan", "max_grasps must be ≥ 1");
  impl_ = std::make_unique<Impl>(hand, std::move(object));
}

GraspPlanner::~GraspPlanner() = default;

const GraspSearchSpace& GraspPlanner::searchSpace() const { return impl_->space; }
const HandScene& GraspPlanner::scene() const { return impl_->hand_scene; }

double GraspPlanner::distance(const Transform& a, const Transform& b) const {
  const double dt = (a.translation() - b.translation()).norm() / impl_->max_radius;
  const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return std::max(dt, 0.5 * std::abs(angle) / std::numbers::pi);
}

PlanResult GraspPlanner::plan(const std::vector<PlannerTarget>& targets, const TerminationCondition& termination,
                              const std::function<void(const PlannedGrasp&)>& on_found) const {
  GraspSearchSpace space = impl_->space;
  for (const auto& t : targets) space.setTarget(t.variable, t.value, t.confidence);
  const HandModel& hand = impl_->hand;
  const HandScene& hs = impl_->hand_scene;
  const GraspEnergy energy(hand, hs.scene, hs.object, impl_->center, impl_->max_radius, options_.energy);

  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const int capacity = options_.max_grasps;
  std::vector<Slot> slots(static_cast<std::size_t>(capacity));
  std::atomic<int> reserved{0}, published{0};
  std::atomic<long> steps{0}, legal_steps{0}, candidates{0}, colliding{0}, open{0};
  std::atomic<bool> stop{false};

  auto chain = [&](int id) {
    HandState state(hand);
    GraspEnergyData energy_data;
    std::vector<SearchVariable> vars = space.variables();
    SimulatedAnnealing sa(options_.annealing, options_.seed * 1000003ULL + static_cast<std::uint64_t>(id));
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    // Each chain starts somewhere else: targeted variables at their target, the rest at random, and an
    // untargeted approach point just before the surface along the approach direction (through the centre
    // of mass), so the chain begins near a grasp instead of in empty space. Re-annealing does it again.
    const int wx = space.amplitudeCount();
    auto seed = [&] {
      for (auto& v : vars)
        if (!v.target.active) v.value = v.min + u01(sa.rng()) * v.range();
      if (vars[wx].target.active || vars[wx + 1].target.active || vars[wx + 2].target.active) return;
      const double th = vars[wx + 3].value, ph = vars[wx + 4].value;
      const Vec3 d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const double far = 2.0 * impl_->max_radius + 1.0;
      const RayHit hit = hs.scene.castRay({impl_->center - far * d, d, 0.0, 2.0 * far}, hs.object);
      if (!hit.hit) return;
      const Vec3 p = hit.point - (0.005 + 0.02 * u01(sa.rng())) * d;
      for (int k = 0; k < 3; ++k) vars[wx + k].value = std::clamp(p[k], vars[wx + k].min, vars[wx + k].max);
    };
    for (auto& v : vars)
      if (v.target.active) v.value = v.target.value;
    seed();
    // Pre-grasps this chain already closed (GraspIt!'s avoid list): a wrist pose and the amplitudes.
    std::vector<std::pair<Transform, Eigen::VectorXd>> tested;
    auto energy_of = [&](const std::vector<double>& values) {
      state.setAmplitudesAndPalmPose(space.amplitudes(values), space.T_object_palm(values, hand.T_palm_approach()));
      return energy.energy(state, &energy_data);
    };
    auto legal_now = [&](const std::vector<double>&) { return energy.legal(state); };  // the state energy_of set
    auto evaluate = [&](const std::vector<double>& values, bool& legal, double& e) {
      e = energy_of(values);
      legal = legal_now(values);
    };
    std::vector<double> values(vars.size());
    for (std::size_t i = 0; i < vars.size(); ++i) values[i] = vars[i].value;
    bool legal = false;
    double e = 0.0;
    evaluate(values, legal, e);
    if (!legal) e = std::numeric_limits<double>::infinity();
    long local_steps = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      const SimulatedAnnealing::Outcome out = sa.iterate(vars, e, energy_of, legal_now);
      ++local_steps;
      if (out == SimulatedAnnealing::Outcome::Jump) legal_steps.fetch_add(1, std::memory_order_relaxed);
      if ((local_steps & 31) == 0) {
        const long total = steps.fetch_add(32, std::memory_order_relaxed) + 32;
        if (termination({total, published.load()})) stop.store(true);
      }
      if (sa.step() - options_.annealing.K0 >= static_cast<double>(options_.restart_steps)) {
        sa.restart();
        seed();
        for (std::size_t i = 0; i < vars.size(); ++i) values[i] = vars[i].value;
        evaluate(values, legal, e);
        if (!legal) e = std::numeric_limits<double>::infinity();
      }
      if (out != SimulatedAnnealing::Outcome::Jump) continue;
      const bool candidate = options_.energy == EnergyType::Contact ? e < options_.contact_candidate_mm : e < 0.0;
      if (!candidate) continue;
      for (std::size_t i = 0; i < vars.size(); ++i) values[i] = vars[i].value;
      const Transform T_object_palm = space.T_object_palm(values, hand.T_palm_approach());
      const Eigen::VectorXd a = space.amplitudes(values);
      const auto& eg = hand.eigengrasps();
      const auto near = [&](const std::pair<Transform, Eigen::VectorXd>& t) {
        const double da = ((t.second - a).array() / (eg.amplitudeMax() - eg.amplitudeMin()).array()).abs().maxCoeff();
        return distance(t.first, T_object_palm) < 0.1 && da < 0.1;
      };
      if (std::any_of(tested.begin(), tested.end(), near)) continue;
      if (tested.size() > 200) tested.erase(tested.begin());
      tested.emplace_back(T_object_palm, a);
      candidates.fetch_add(1, std::memory_order_relaxed);
      // Close the pre-grasp to contact and test the real contacts for force closure.
      HandState grasp = state;  // already at the accepted values (energy_of set it)
      const Eigen::VectorXd pre = hand.postureOf(grasp.configuration());
      // Low contact energy puts the fingers on the surface, often a hair inside it: back the hand off along
      // its approach direction (GraspIt!'s findInitialContact) until it is clear.
      const Vec3 approach = (T_object_palm * hand.T_palm_approach()).linear().col(2);
      Transform T_object_palm_closed = T_object_palm;
      bool clear = false;
      double back = 0.0;
      for (double b : {0.0, 0.01, 0.025, 0.05}) {
        back = b;
        T_object_palm_closed = Transform(Eigen::Translation3d(-back * approach)) * T_object_palm;
        grasp.setPalmPose(T_object_palm_closed);
        if ((clear = penetratingLink(grasp, hs) < 0)) break;
      }
      if (!clear) {
        colliding.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      // Then move it in until it touches (GraspIt!'s approachToContact), so the palm joins the grasp, and close.
      if (options_.approach_distance > 0.0) {
        approachToContact(grasp, hs, back + options_.approach_distance, options_.auto_grasp.contact_distance);
        T_object_palm_closed = grasp.T_world_palm();
      }
      AutoGraspOptions close_options = options_.auto_grasp;
      close_options.check_start = false;  // checked above; the approach keeps it clear
      AutoGraspResult closed = autoGrasp(grasp, hs, close_options);
      if (closed.status != AutoGraspStatus::Closed || closed.contacts.size() < 2) {
        open.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      std::vector<WrenchContact> wc;
      for (const auto& c : closed.contacts) wc.push_back({c.point, c.normal, c.mu});
      const std::vector<Wrench> wrenches = contactWrenches(wc, options_.cone_edges, impl_->center, impl_->max_radius);
      if (!formClosure(wrenches)) {  // the fast LP test; the ε hull only for grasps that pass it
        open.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const double found_at = seconds();
      // Distinct from every published grasp? (Concurrent finds are deduplicated at the end.)
      const int n = std::min(published.load(std::memory_order_acquire), capacity);
      bool same = false;
      for (int i = 0; i < n && !same; ++i)
        same = slots[static_cast<std::size_t>(i)].ready.load(std::memory_order_acquire) &&
               distance(slots[static_cast<std::size_t>(i)].grasp.T_object_palm, T_object_palm_closed) < options_.distinct;
      if (same) continue;
      const GraspQuality q = epsilonQuality(wrenches);
      if (!q.force_closure) {  // qhull disagrees with the LP only on the edge of closure: not kept
        open.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const int slot = reserved.fetch_add(1);
      if (slot >= capacity) {
        stop.store(true);
        continue;
      }
      PlannedGrasp& g = slots[static_cast<std::size_t>(slot)].grasp;
      g.T_object_palm = T_object_palm_closed;
      g.amplitudes = space.amplitudes(values);
      g.pre_grasp = pre;
      g.posture = hand.postureOf(grasp.configuration());
      g.contacts = closed.contacts;
      g.quality = q;
      g.energy = e;
      g.time_found = found_at;
      g.time_evaluated = seconds();
      g.values = values;
      g.chain = id;
      g.target_distance.assign(vars.size(), std::numeric_limits<double>::quiet_NaN());
      for (std::size_t i = 0; i < vars.size(); ++i) {
        if (!vars[i].target.active) continue;
        double d = values[i] - vars[i].target.value;
        if (vars[i].circular) d = std::remainder(d, vars[i].range());
        g.target_distance[i] = std::abs(d) / vars[i].range();
      }
      slots[static_cast<std::size_t>(slot)].ready.store(true, std::memory_order_release);
      published.fetch_add(1, std::memory_order_acq_rel);
      if (on_found) on_found(g);
      if (termination({steps.load(), published.load()})) stop.store(true);
    }
    steps.fetch_add(local_steps & 31, std::memory_order_relaxed);
  };

  std::vector<std::thread> pool;
  for (int t = 1; t < options_.threads; ++t) pool.emplace_back(chain, t);
  chain(0);
  for (auto& t : pool) t.join();

  PlanResult result;
  result.seconds = seconds();
  result.steps = steps.load();
  result.legal_steps = legal_steps.load();
  result.candidates = candidates.load();
  result.candidates_colliding = colliding.load();
  result.candidates_open = open.load();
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
    result.reason = "no legal state in " + std::to_string(result.steps) + " steps: the hand penetrated the object everywhere it was tried";
  } else {
    result.status = PlanStatus::Timeout;
    result.reason = "stopped after " + std::to_string(result.steps) + " steps (" + std::to_string(result.seconds) + " s, " +
                    std::to_string(result.candidates) + " pre-grasps tried: " + std::to_string(result.candidates_colliding) +
                    " started in collision, " + std::to_string(result.candidates_open) + " closed without force closure)";
  }
  return result;
}

}  // namespace eigengrasp
