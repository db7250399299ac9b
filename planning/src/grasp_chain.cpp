#include "grasp_chain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp::detail {

double stateDistance(const Transform& a, const Transform& b, double max_radius) {
  const double dt = (a.translation() - b.translation()).norm() / max_radius;
  const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return std::max(dt, 0.5 * std::abs(angle) / std::numbers::pi);
}

void requirePlannableObject(const Mesh* object, const char* who) {
  if (!object || object->empty()) throw Error(ErrorCode::InvalidArgument, who, "the object mesh is empty");
  if (!object->closed())
    throw Error(ErrorCode::InvalidArgument, who,
                "the object mesh is open (not watertight): inside and outside are undefined");
  if (!(object->volume() > 0.0))
    throw Error(ErrorCode::InvalidArgument, who,
                "the object mesh is inside out (its volume is " + std::to_string(object->volume()) +
                    " m³): its faces must wind counter-clockwise seen from outside");
}

void normalizeWorkspace(PlannerOptions& options, const char* who) {
  for (SupportPlane& p : options.support_planes) {
    const double len = p.normal.norm();
    if (!(len > 1e-9) || !p.normal.allFinite() || !std::isfinite(p.offset))
      throw Error(ErrorCode::InvalidArgument, who,
                  "a support plane needs a finite, non-zero normal and a finite offset");
    p.normal /= len;
    p.offset /= len;
  }
  if (auto& c = options.approach_cone) {
    const double len = c->axis.norm();
    if (!(len > 1e-9) || !c->axis.allFinite() || !(c->half_angle > 0.0 && c->half_angle <= std::numbers::pi))
      throw Error(ErrorCode::InvalidArgument, who,
                  "an approach cone needs a finite, non-zero axis and a half angle in (0, π]");
    c->axis /= len;
  }
}

bool aboveSupports(const HandState& state, const std::vector<SupportPlane>& planes) {
  if (planes.empty()) return true;
  const auto& geometry = state.model().linkGeometry();
  for (std::size_t l = 0; l < geometry.size(); ++l) {
    const LinkGeometry& g = geometry[l];
    if (!g.collision) continue;
    const Transform& T = state.T_world_link(static_cast<int>(l));
    const Vec3 c = T * g.sphere_center;
    for (const SupportPlane& p : planes) {
      if (p.normal.dot(c) - p.offset >= g.sphere_radius) continue;
      // In the link's frame: n_l · v ≥ offset − n · t.
      const Vec3 n = T.linear().transpose() * p.normal;
      const double bound = p.offset - p.normal.dot(T.translation());
      for (const Vec3& v : g.collision->vertices())
        if (n.dot(v) < bound) return false;
    }
  }
  return true;
}

GraspChain::GraspChain(const ChainContext& context, const GraspSearchSpace& space, std::uint64_t seed, int id)
    : ctx_(context),
      space_(space),
      state_(context.hand),
      vars_(space.variables()),
      sa_(context.options.annealing, seed),
      id_(id) {
  energy_of_ = [this](const std::vector<double>& values) {
    state_.setAmplitudesAndPalmPose(space_.amplitudes(values),
                                    space_.T_object_palm(values, ctx_.hand.T_palm_approach()));
    return ctx_.energy.energy(state_, &energy_data_);
  };
  legal_now_ = [this](const std::vector<double>& values) {  // the state energy_of_ set
    return inCone(values) && aboveSupports(state_, ctx_.options.support_planes) && ctx_.energy.legal(state_);
  };
  values_.resize(vars_.size());
  this->seed();
  evaluateCurrent();
}

bool GraspChain::inCone(const std::vector<double>& values) const {
  const auto& cone = ctx_.options.approach_cone;
  if (!cone) return true;
  const std::size_t wx = static_cast<std::size_t>(space_.amplitudeCount());
  return approachDirection(values[wx + 3], values[wx + 4]).dot(cone->axis) >= std::cos(cone->half_angle) - 1e-12;
}

void GraspChain::retarget(const GraspSearchSpace& space) {
  space_ = space;
  const std::vector<SearchVariable>& fresh = space.variables();
  for (std::size_t i = 0; i < vars_.size(); ++i) {
    const double keep = vars_[i].value;
    vars_[i] = fresh[i];
    vars_[i].value = vars_[i].held(keep);
  }
  evaluateCurrent();
  window_best_ = std::numeric_limits<double>::infinity();
}

SurfaceSampler::SurfaceSampler(const Mesh& mesh) : mesh_(&mesh) {
  cumulative_.reserve(mesh.numFaces());
  double sum = 0.0;
  for (const auto& f : mesh.faces()) {
    const Vec3& a = mesh.vertices()[static_cast<std::size_t>(f[0])];
    sum += 0.5 * (mesh.vertices()[static_cast<std::size_t>(f[1])] - a)
                     .cross(mesh.vertices()[static_cast<std::size_t>(f[2])] - a)
                     .norm();
    cumulative_.push_back(sum);
  }
  if (!(sum > 0.0)) cumulative_.clear();
}

std::pair<Vec3, int> SurfaceSampler::sample(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double at = u01(rng) * cumulative_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), at);
  const int f = static_cast<int>(
      std::min<std::ptrdiff_t>(it - cumulative_.begin(), static_cast<std::ptrdiff_t>(cumulative_.size()) - 1));
  const auto& face = mesh_->faces()[static_cast<std::size_t>(f)];
  double r1 = u01(rng), r2 = u01(rng);
  if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
  const Vec3& a = mesh_->vertices()[static_cast<std::size_t>(face[0])];
  return {a + r1 * (mesh_->vertices()[static_cast<std::size_t>(face[1])] - a) +
              r2 * (mesh_->vertices()[static_cast<std::size_t>(face[2])] - a),
          f};
}

JawSeeding::JawSeeding(const HandModel& hand, const Mesh& object) : surface(object) {
  open_amplitudes = hand.eigengrasps().project(hand.openPosture());
  // The pad's reach along the approach behind its contact, at the open posture.
  HandState open(hand);
  open.setPosture(hand.openPosture());
  open.setPalmPose(Transform::Identity());
  const JawPair& jaw = hand.jawPairs().front();
  const Transform T_approach_palm = hand.T_palm_approach().inverse(Eigen::Isometry);
  const int pad = hand.contacts()[static_cast<std::size_t>(jaw.contact_a)].link;
  const Transform T_approach_pad = T_approach_palm * open.T_world_link(pad);
  const double mid = (T_approach_palm * jaw.center).z();
  for (const Vec3& v : hand.linkGeometry()[static_cast<std::size_t>(pad)].samples)
    pad_behind = std::max(pad_behind, mid - (T_approach_pad * v).z());
  // The jaw's openings along its closing, from open to the amplitudes' bound: a seed opens the jaws to
  // just wider than the object there (a wide-open jaw about a mug's wall has its inner pad in the far
  // wall), with the pads' midpoint as it is at that opening (a linkage moves it along the approach).
  const EigengraspSubspace& eg = hand.eigengrasps();
  const Eigen::VectorXd da = eg.project(hand.openPosture() + hand.closingDirection()) - open_amplitudes;
  double s_max = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < da.size(); ++i) {
    if (da[i] > 1e-12) s_max = std::min(s_max, (eg.amplitudeMax()[i] - open_amplitudes[i]) / da[i]);
    if (da[i] < -1e-12) s_max = std::min(s_max, (eg.amplitudeMin()[i] - open_amplitudes[i]) / da[i]);
  }
  if (!std::isfinite(s_max) || !(s_max > 0.0)) s_max = 0.0;
  const VirtualContact& ca = hand.contacts()[static_cast<std::size_t>(jaw.contact_a)];
  const VirtualContact& cb = hand.contacts()[static_cast<std::size_t>(jaw.contact_b)];
  constexpr int kOpenings = 24;
  for (int k = 0; k <= kOpenings; ++k) {
    Opening o;
    o.amplitudes = open_amplitudes + (s_max * k / kOpenings) * da;
    open.setAmplitudes(o.amplitudes);
    const Vec3 pa = open.T_world_link(ca.link) * ca.position, pb = open.T_world_link(cb.link) * cb.position;
    o.opening = (pb - pa).norm();
    o.mid = T_approach_palm * (0.5 * (pa + pb));
    if (!openings.empty() && o.opening >= openings.back().opening) break;  // closed as far as it goes
    openings.push_back(std::move(o));
  }
}

bool GraspChain::seedAntipodal() {
  if (ctx_.jaw.empty()) return false;
  const JawSeeding& seeding = ctx_.jaw;
  const int wx = space_.amplitudeCount();
  bool targeted = false;
  for (int k = 0; k < 6; ++k) targeted = targeted || vars_[wx + k].target.active;
  const HandModel& hand = ctx_.hand;
  const JawPair& jaw = hand.jawPairs().front();
  const Scene& scene = ctx_.scene.scene;
  const int object = ctx_.scene.object;
  const double mu = ctx_.options.closure_friction > 0.0 ? ctx_.options.closure_friction
                                                        : hand.contacts()[static_cast<std::size_t>(jaw.contact_a)].mu;
  const double cos_cone = std::cos(std::atan(mu));
  // The jaw in the approach frame: its axis (across the approach) and the pads' midpoint.
  const Transform T_approach_palm = hand.T_palm_approach().inverse(Eigen::Isometry);
  Vec3 a = T_approach_palm.linear() * jaw.axis;
  a.z() = 0.0;
  if (a.norm() < 1e-6) return false;  // the jaw closes along its approach: no side to come from
  a.normalize();
  Mat3 B_approach;
  B_approach << a, Vec3::UnitZ().cross(a), Vec3::UnitZ();
  // With targets, only seeds inside every targeted variable's trust region count; the pads' midpoint
  // then lies near the targeted approach point, so surface points far from it are not tried.
  const bool position_targeted = vars_[wx].target.active && vars_[wx + 1].target.active && vars_[wx + 2].target.active;
  const Vec3 target_point = position_targeted
                                ? Vec3(vars_[wx].target.value, vars_[wx + 1].target.value, vars_[wx + 2].target.value)
                                : Vec3::Zero();
  double position_reach = 0.0;
  for (int k = 0; k < 3; ++k)
    position_reach = std::max(position_reach, 0.5 * (vars_[wx + k].upper() - vars_[wx + k].lower()));
  position_reach += (T_approach_palm * jaw.center).norm() + jaw.opening;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double far = 2.0 * ctx_.max_radius + 1.0;
  std::vector<double> trial(vars_.size()), best;
  for (std::size_t i = 0; i < vars_.size(); ++i) trial[i] = vars_[i].value;
  for (int attempt = 0; attempt < (targeted ? 32 : 8); ++attempt) {
    const auto [p, face] = seeding.surface.sample(sa_.rng());
    if (position_targeted && (p - target_point).cwiseAbs().maxCoeff() > position_reach) continue;
    const Vec3 n = ctx_.object.faceNormals()[static_cast<std::size_t>(face)];
    // The far side: where the inward line through p leaves the object.
    const RayHit q = scene.castRay({p - 1e-5 * n, -n, 0.0, jaw.opening}, object);
    if (!q.hit || q.t < 0.002 || q.t > jaw.opening - 0.004 || q.normal.dot(-n) < cos_cone) continue;
    const Vec3 j = (q.point - p).normalized();
    const Vec3 c = 0.5 * (p + q.point);
    // The narrowest opening that clears the object by 3 cm (the widest when none does); a tighter one
    // meets the object where it is wider than along the sampled line (Panda gripper: 9 → 16 ms median).
    std::size_t at = 0;
    while (at + 1 < seeding.openings.size() && seeding.openings[at + 1].opening >= q.t + 0.03) ++at;
    const Vec3& mid = seeding.openings[at].mid;
    const Eigen::VectorXd& amplitudes = seeding.openings[at].amplitudes;
    // Across the line, from the shallowest of a few sides (where the fingers reach c soonest), never
    // from under a support plane.
    const Vec3 u = j.unitOrthogonal(), w = j.cross(u);
    const double alpha0 = 2.0 * std::numbers::pi * u01(sa_.rng()), jitter = 0.005 * u01(sa_.rng());
    double best_depth = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 6; ++k) {
      const double alpha = alpha0 + 2.0 * std::numbers::pi * k / 6.0;
      const Vec3 d = std::cos(alpha) * u + std::sin(alpha) * w;
      if (std::any_of(ctx_.options.support_planes.begin(), ctx_.options.support_planes.end(),
                      [&](const SupportPlane& s) { return d.dot(s.normal) > 0.3; }))
        continue;
      const RayHit exit = scene.castRay({c, -d, 0.0, far}, object);
      const double depth = exit.hit ? exit.t : 0.0;
      if (depth >= best_depth) continue;
      // Where the object reaches farther towards the palm than the pads do, the jaw's other links would
      // meet it first: the pads move out until the object's palm side is level with their inner ends.
      const double retreat = std::max(0.0, depth - 0.8 * seeding.pad_behind);
      Mat3 B_object;
      B_object << j, d.cross(j), d;
      Transform T_object_approach = Transform::Identity();
      T_object_approach.linear() = B_object * B_approach.transpose();
      T_object_approach.translation() = c - T_object_approach.linear() * mid - (retreat + jitter) * d;
      const std::vector<double> v = space_.wristValues(T_object_approach * T_approach_palm, hand.T_palm_approach());
      bool inside = true;
      for (int i = 0; i < 6 && inside; ++i)
        inside = !vars_[wx + i].target.active || vars_[wx + i].inBounds(v[static_cast<std::size_t>(i)]);
      if (!inside) continue;
      // The whole hand clear of the object there (the palm may sit in a mug whose handle the pads hold).
      for (int i = 0; i < wx; ++i)
        trial[static_cast<std::size_t>(i)] = vars_[i].target.active ? vars_[i].value : vars_[i].held(amplitudes[i]);
      for (int i = 0; i < 6; ++i)
        trial[static_cast<std::size_t>(wx + i)] = vars_[wx + i].held(v[static_cast<std::size_t>(i)]);
      energy_of_(trial);
      if (!legal_now_(trial)) continue;
      best_depth = depth;
      best = trial;
    }
    if (!std::isfinite(best_depth)) continue;
    for (std::size_t i = 0; i < vars_.size(); ++i) vars_[i].value = best[i];
    return true;
  }
  return false;
}

void GraspChain::seed() {
  // Every variable is drawn at random over its search bounds (a targeted one within its trust region, onto
  // the target at σ = 1; an untargeted approach direction within the approach cone, when there is one); an
  // untargeted approach point goes just before the surface along the approach direction (through the
  // centre of mass), so the chain begins near a grasp instead of in empty space. Re-annealing does it again.
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (auto& v : vars_) v.value = v.held(v.lower() + u01(sa_.rng()) * (v.upper() - v.lower()));
  const int wx = space_.amplitudeCount();
  if (const auto& cone = ctx_.options.approach_cone;
      cone && !vars_[wx + 3].target.active && !vars_[wx + 4].target.active) {
    // The approach direction uniform over the cone (its cap's area is uniform in cos).
    const double c = 1.0 - u01(sa_.rng()) * (1.0 - std::cos(cone->half_angle)),
                 s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double beta = 2.0 * std::numbers::pi * u01(sa_.rng());
    const Vec3 u = cone->axis.unitOrthogonal(), w = cone->axis.cross(u);
    const Vec3 d = c * cone->axis + s * (std::cos(beta) * u + std::sin(beta) * w);
    vars_[wx + 3].value = vars_[wx + 3].held(std::acos(std::clamp(d.z(), -1.0, 1.0)));
    vars_[wx + 4].value = vars_[wx + 4].held(std::atan2(d.y(), d.x()));
  }
  if (!ctx_.hand.jawPairs().empty() && seedAntipodal()) return;
  if (vars_[wx].target.active || vars_[wx + 1].target.active || vars_[wx + 2].target.active) return;
  const Vec3 d = approachDirection(vars_[wx + 3].value, vars_[wx + 4].value);
  const double far = 2.0 * ctx_.max_radius + 1.0;
  const RayHit hit = ctx_.scene.scene.castRay({ctx_.center - far * d, d, 0.0, 2.0 * far}, ctx_.scene.object);
  if (!hit.hit) return;
  Vec3 p = hit.point - (0.005 + 0.02 * u01(sa_.rng())) * d;
  if (!ctx_.hand.jawPairs().empty() && !vars_[wx + 5].target.active) p = seedJaws(hit.point, d, p);
  for (int k = 0; k < 3; ++k) vars_[wx + k].value = std::clamp(p[k], vars_[wx + k].min, vars_[wx + k].max);
}

Vec3 GraspChain::seedJaws(const Vec3& surface, const Vec3& d, const Vec3& p) {
  // A parallel jaw closes across the object: of 12 rolls, the one whose jaw axis meets the narrowest
  // part of the object that fits between the open jaws (the vertices in a slab 2 cm deep and ±2 cm about
  // the approach line), the approach point moved to that part's middle and 1–2 cm into it, so the pads
  // straddle it. No roll fits: the seed stays as it was.
  const JawPair& jaw = ctx_.hand.jawPairs().front();
  const Mat3 R_approach_palm = ctx_.hand.T_palm_approach().linear().transpose();
  const Vec3 axis_approach = R_approach_palm * jaw.axis;
  const int wx = space_.amplitudeCount();
  const double th = vars_[wx + 3].value, ph = vars_[wx + 4].value;
  const Mat3 R_tilt = (Eigen::AngleAxisd(ph, Vec3::UnitZ()) * Eigen::AngleAxisd(th, Vec3::UnitY())).toRotationMatrix();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double psi0 = 2.0 * std::numbers::pi * u01(sa_.rng()), depth = 0.01 + 0.01 * u01(sa_.rng());
  double best_width = jaw.opening - 0.004, best_psi = 0.0, best_mid = 0.0;
  bool found = false;
  // The slab along the approach is the same for every roll: its vertices once, relative to the surface.
  slab_.clear();
  for (const Vec3& v : ctx_.object.vertices()) {
    const Vec3 r = v - surface;
    const double along = r.dot(d);
    if (along >= -0.002 && along <= 0.02) slab_.push_back(r);
  }
  for (int k = 0; k < 12; ++k) {
    const double psi = psi0 + 2.0 * std::numbers::pi * k / 12.0;
    const Vec3 j = R_tilt * Eigen::AngleAxisd(psi, Vec3::UnitZ()) * axis_approach;
    const Vec3 side = d.cross(j);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& r : slab_) {
      if (std::abs(r.dot(side)) > 0.02) continue;
      const double x = r.dot(j);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    if (hi < lo) continue;  // no vertex in the slab (a coarse mesh): nothing measured
    if (hi - lo < best_width) best_width = hi - lo, best_psi = psi, best_mid = 0.5 * (lo + hi), found = true;
  }
  if (!found) return p;
  vars_[wx + 5].value = vars_[wx + 5].held(std::remainder(best_psi, 2.0 * std::numbers::pi));
  // The jaws open: the open posture's amplitudes, for those the operator leaves free.
  for (int i = 0; i < wx; ++i)
    if (!vars_[i].target.active) vars_[i].value = vars_[i].held(ctx_.jaw.open_amplitudes[i]);
  const Vec3 j = R_tilt * Eigen::AngleAxisd(best_psi, Vec3::UnitZ()) * axis_approach;
  return surface + best_mid * j + depth * d;
}

void GraspChain::evaluateCurrent() {
  for (std::size_t i = 0; i < vars_.size(); ++i) values_[i] = vars_[i].value;
  energy_ = energy_of_(values_);
  if (!legal_now_(values_)) energy_ = std::numeric_limits<double>::infinity();
}

std::optional<ClosedGrasp> GraspChain::step(ChainCounters& counters) {
  const SimulatedAnnealing::Outcome out = sa_.iterate(vars_, energy_, energy_of_, legal_now_);
  if (out == SimulatedAnnealing::Outcome::Jump) counters.legal_steps.fetch_add(1, std::memory_order_relaxed);
  if (sa_.step() - ctx_.options.annealing.K0 >= static_cast<double>(ctx_.options.restart_steps)) {
    sa_.restart();
    seed();
    evaluateCurrent();
    window_best_ = std::numeric_limits<double>::infinity();
    return std::nullopt;
  }
  // A parallel jaw also tries a fresh seed every kJawProposalSteps steps (open jaws across the narrow
  // side of the object, centred on it, within the operator's trust regions), as grasp samplers for
  // grippers do: the annealing alone seldom puts both pads about the object with the jaws open.
  constexpr long kJawProposalSteps = 8;
  if (!ctx_.hand.jawPairs().empty() && static_cast<long>(sa_.step()) % kJawProposalSteps == 0) {
    // seed() sets the variables' values only: keep them, seed, take the proposal, restore.
    kept_values_.resize(vars_.size());
    proposal_.resize(vars_.size());
    for (std::size_t i = 0; i < vars_.size(); ++i) kept_values_[i] = vars_[i].value;
    seed();
    for (std::size_t i = 0; i < vars_.size(); ++i) proposal_[i] = vars_[i].value, vars_[i].value = kept_values_[i];
    const double e = energy_of_(proposal_);
    std::optional<ClosedGrasp> g;
    if (legal_now_(proposal_)) g = tryCandidate(counters, proposal_, e);
    for (std::size_t i = 0; i < vars_.size(); ++i) values_[i] = vars_[i].value;
    energy_of_(values_);
    if (g) return g;
  }
  const long window = ctx_.options.best_candidate_steps;
  if (window > 0 && static_cast<long>(sa_.step()) % window == 0 &&
      window_best_ < std::numeric_limits<double>::infinity()) {
    // The window's best state: closed as a candidate, then the chain's own state restored.
    const double e = window_best_;
    window_best_ = std::numeric_limits<double>::infinity();
    std::vector<double> v = window_values_;
    energy_of_(v);
    std::optional<ClosedGrasp> g = tryCandidate(counters, v, e);
    for (std::size_t i = 0; i < vars_.size(); ++i) values_[i] = vars_[i].value;
    energy_of_(values_);
    if (g) return g;
  }
  if (out != SimulatedAnnealing::Outcome::Jump) return std::nullopt;
  const bool candidate =
      ctx_.options.energy == EnergyType::Contact ? energy_ < ctx_.options.contact_candidate_mm : energy_ < 0.0;
  if (!candidate) {
    if (energy_ < window_best_) {
      window_best_ = energy_;
      window_values_.resize(vars_.size());
      for (std::size_t i = 0; i < vars_.size(); ++i) window_values_[i] = vars_[i].value;
    }
    return std::nullopt;
  }
  for (std::size_t i = 0; i < vars_.size(); ++i) values_[i] = vars_[i].value;
  return tryCandidate(counters, values_, energy_);
}

std::optional<ClosedGrasp> GraspChain::tryCandidate(ChainCounters& counters, const std::vector<double>& values,
                                                    double energy) {
  const HandModel& hand = ctx_.hand;
  const HandScene& hs = ctx_.scene;
  const PlannerOptions& options = ctx_.options;
  const Transform T_object_palm = space_.T_object_palm(values, hand.T_palm_approach());
  const Eigen::VectorXd a = space_.amplitudes(values);
  const auto& eg = hand.eigengrasps();
  const auto near = [&](const std::pair<Transform, Eigen::VectorXd>& t) {
    const double da = ((t.second - a).array() / (eg.amplitudeMax() - eg.amplitudeMin()).array()).abs().maxCoeff();
    return stateDistance(t.first, T_object_palm, ctx_.max_radius) < 0.1 && da < 0.1;
  };
  if (std::any_of(tested_.begin(), tested_.end(), near)) return std::nullopt;
  if (tested_.size() > 200) tested_.erase(tested_.begin());
  tested_.emplace_back(T_object_palm, a);
  counters.candidates.fetch_add(1, std::memory_order_relaxed);
  // Close the pre-grasp to contact and test the real contacts for force closure.
  HandState grasp = state_;  // already at the accepted values (energy_of_ set it)
  const Eigen::VectorXd pre = hand.postureOf(grasp.configuration());
  // Low contact energy puts the fingers on the surface, often a hair inside it: back the hand off along
  // its approach direction (GraspIt!'s findInitialContact) until it is clear.
  const Vec3 approach = (T_object_palm * hand.T_palm_approach()).linear().col(2);
  Transform T_closed = T_object_palm;
  bool clear = false;
  double back = 0.0;
  for (double b : {0.0, 0.01, 0.025, 0.05}) {
    back = b;
    T_closed = Transform(Eigen::Translation3d(-back * approach)) * T_object_palm;
    grasp.setPalmPose(T_closed);
    if ((clear = aboveSupports(grasp, options.support_planes) && penetratingLink(grasp, hs) < 0)) break;
  }
  if (!clear) {
    counters.colliding.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  // Then move it in until it touches (GraspIt!'s approachToContact), so the palm joins the grasp, and close.
  // Not a parallel jaw: its seeds put the pads about the object, and moving in until a link touches
  // would drive its palm, or its linkage (the 2F-85's spring links), onto the object, which then stops
  // the closing at that link (Panda gripper 99.2 → 100 % and Robotiq 2F-85 92.5 → 99.2 % of YCB trials).
  if (options.approach_distance > 0.0 && hand.jawPairs().empty()) {
    approachToContact(grasp, hs, back + options.approach_distance, options.auto_grasp.contact_distance);
    T_closed = grasp.T_world_palm();
  }
  AutoGraspOptions close_options = options.auto_grasp;
  close_options.check_start = false;  // checked above; the approach keeps it clear
  AutoGraspResult closed = centerOnObject(grasp, hs, autoGrasp(grasp, hs, close_options), close_options);
  T_closed = grasp.T_world_palm();                      // a gripper slides to centre its jaws on the object
  if (!aboveSupports(grasp, options.support_planes)) {  // moved in, or closed, through the table
    counters.colliding.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  if (closed.status != AutoGraspStatus::Closed || closed.contacts.size() < 2) {
    counters.open.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  if (options.closure_friction > 0.0)
    for (GraspContact& c : closed.contacts) c.mu = options.closure_friction;
  ClosedGrasp out;
  auto closes = [&] {  // the fast LP test; the ε hull only for grasps that pass it
    std::vector<WrenchContact> wc;
    for (const auto& c : closed.contacts) wc.push_back({c.point, c.normal, c.mu, c.torsion});
    out.wrenches = contactWrenches(wc, options.cone_edges, ctx_.center, ctx_.max_radius);
    return formClosure(out.wrenches);
  };
  if (!closes()) {
    counters.open.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  // Closing stops at the object, not at the hand: a finger that closed into another (or into the palm)
  // opens back along its closing motion until free, and its object contacts are dropped. Tested only
  // now: dropping contacts never makes a grasp close that did not, so the others need no test.
  if (ctx_.self_collision.collides(grasp, hs)) {
    std::vector<int> opened;
    const Eigen::VectorXd q_pre = hand.treeConfiguration(pre);
    if (!ctx_.self_collision.openApart(grasp, q_pre, hs, &opened)) {
      counters.self_colliding.fetch_add(1, std::memory_order_relaxed);
      return std::nullopt;
    }
    std::erase_if(closed.contacts, [&](const GraspContact& c) {
      return std::find(opened.begin(), opened.end(), c.link) != opened.end();
    });
    if (closed.contacts.size() < 2 || !closes()) {
      counters.self_colliding.fetch_add(1, std::memory_order_relaxed);
      return std::nullopt;
    }
  }
  PlannedGrasp& g = out.grasp;
  g.T_object_palm = T_closed;
  g.amplitudes = a;
  g.pre_grasp = pre;
  g.posture = hand.postureOf(grasp.configuration());
  g.contacts = std::move(closed.contacts);
  // The squeeze that presses the grasp, planned from its contacts' forces.
  SqueezeInput squeeze_input;
  squeeze_input.T_object_palm = T_closed;
  squeeze_input.grasp = g.posture;
  squeeze_input.contacts = g.contacts;
  squeeze_input.center = ctx_.center;
  squeeze_input.radius = ctx_.max_radius;
  g.squeeze = planSqueeze(hand, squeeze_input, options.squeeze);
  if (options.self_collision)
    separateSqueeze(g.squeeze, g.posture, ctx_.self_collision, hs, grasp);  // no finger pressed into another
  if (g.squeeze.margin < options.min_margin) {                              // its forces do not resist the test's push
    counters.weak.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  g.energy = energy;
  g.values = values;
  g.chain = id_;
  g.intent = space_.distanceToIntent(values, T_closed, hand.T_palm_approach());
  return out;
}

}  // namespace eigengrasp::detail
