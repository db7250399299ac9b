#include "eigengrasp/planning/energy.hpp"

#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"

namespace eigengrasp {

namespace {
constexpr double kExactBand = 0.01;  // m: exact distances within 3 cm; beyond, the bounding-sphere gap
constexpr double kMm = 1000.0;
}  // namespace

const char* toString(EnergyType type) {
  switch (type) {
    case EnergyType::Contact: return "contact";
    case EnergyType::PotentialQuality: return "potential_quality";
    case EnergyType::GuidedPotentialQuality: return "guided";
  }
  return "?";
}

EnergyType energyTypeFromString(const std::string& name) {
  if (name == "contact") return EnergyType::Contact;
  if (name == "potential_quality") return EnergyType::PotentialQuality;
  if (name == "guided") return EnergyType::GuidedPotentialQuality;
  throw Error(ErrorCode::InvalidArgument, "energy", "unknown energy '" + name + "' (contact, potential_quality, guided)");
}

GraspEnergy::GraspEnergy(const HandModel& hand, const Scene& scene, int object_body, const Vec3& object_center,
                         double object_max_radius, EnergyType type, double friction)
    : hand_(&hand),
      scene_(&scene),
      object_(object_body),
      center_world_(scene.pose(object_body) * object_center),
      radius_(object_max_radius),
      type_(type),
      friction_(friction),
      soft_(hand.hasSoftContacts()) {
  if (hand.contacts().empty()) throw Error(ErrorCode::InvalidArgument, hand.name(), "the hand has no virtual contacts");
}

GraspEnergy::ContactDistance GraspEnergy::toObject(const Vec3& p, Vec3* hint, bool* hint_valid) const {
  // A surface point seen before bounds the distance: search no farther (rounded up, so it is found).
  double radius = kExactBand;
  if (hint && *hint_valid) radius = std::min(radius, (p - *hint).norm() * (1.0 + 1e-9) + 1e-12);
  const ClosestPoint cp = scene_->closestPoint(p, object_, radius);
  if (hint) {
    *hint_valid = cp.found;
    if (cp.found) *hint = cp.point;
  }
  if (cp.found && cp.distance > 1e-12) return {cp.distance * kMm, (cp.point - p) / cp.distance};
  if (cp.found) return {0.0, -cp.normal};
  // Beyond the band: a lower bound that meets the exact distance at the band's edge, aimed at the centre.
  const Vec3 to_center = center_world_ - p;
  const double norm = to_center.norm();
  return {std::max(kExactBand, norm - radius_) * kMm, norm > 0.0 ? Vec3(to_center / norm) : Vec3::UnitZ()};
}

namespace {
constexpr std::size_t kMaxContacts = GraspEnergyData::kMaxContacts;  // virtual contacts the energies handle on the stack
}  // namespace

std::size_t GraspEnergy::contactDistances(const HandState& state, ContactDistance* out, GraspEnergyData* data) const {
  const std::size_t n = std::min(hand_->contacts().size(), kMaxContacts);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = data ? toObject(state.contactPosition(static_cast<int>(i)), &data->last_point[i], &data->valid[i])
                  : toObject(state.contactPosition(static_cast<int>(i)));
  return n;
}

double GraspEnergy::contactEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    sum += d[i].distance_mm + 50.0 * (1.0 - state.contactNormal(static_cast<int>(i)).dot(d[i].direction));
  return sum / static_cast<double>(n);
}

double GraspEnergy::potentialWeight(const Vec3& normal, const ContactDistance& d) {
  // GraspIt!'s f(d, cosθ) = cos(3.14·d/50) + 1 when cosθ ≥ 0.7 and d ≤ 50 mm; 0 when it does not count.
  if (normal.dot(d.direction) < 0.7 || d.distance_mm > 50.0) return 0.0;
  const double f = std::cos(3.14 * d.distance_mm / 50.0) + 1.0;
  return f <= 0.25 ? 0.0 : f;
}

double GraspEnergy::potentialQualityEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const {
  // GraspIt!: each virtual contact's friction cone, weighted by f(d, cosθ) = cos(3.14·d/50) + 1 when
  // cosθ ≥ 0.7 and d ≤ 50 mm; at least three weighted contacts build a 3-D force hull; E = −ε.
  if (soft_) return softPotentialQualityEnergy(state, d, n);
  const auto& vcs = hand_->contacts();
  thread_local std::vector<Vec3> forces;  // reused: this runs every annealing step
  forces.clear();
  int counted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 normal = state.contactNormal(static_cast<int>(i));
    const double f = potentialWeight(normal, d[i]);
    if (f == 0.0) continue;
    ++counted;
    const std::size_t first = forces.size();
    frictionConeEdges(normal, friction_ > 0.0 ? friction_ : vcs[i].mu, vcs[i].cone_edges, forces);  // the hand file's count
    for (std::size_t k = first; k < forces.size(); ++k) forces[k] *= f;
  }
  if (counted < 3 || !forceClosure(forces)) return 1.0;  // the LP first: the hull only for closed sets
  const GraspQuality q = forceEpsilonQuality(forces);
  return q.force_closure ? -q.epsilon : 1.0;
}

double GraspEnergy::softPotentialQualityEnergy(const HandState& state, const ContactDistance* d, std::size_t n) const {
  // As potentialQualityEnergy, with the same weights, but closed in the 6-D wrench space: a force-only
  // test cannot credit the moment a soft patch resists about its normal, and two soft fingers (a parallel
  // jaw) close where two point fingers cannot. At least two weighted contacts. The closure is the fast LP
  // test; the value is −ε of the weighted forces' own 3-D hull, as for point contacts (a 6-D qhull every
  // step would cost a millisecond: ten times the rest of the step).
  const auto& vcs = hand_->contacts();
  thread_local std::vector<WrenchContact> contacts;
  thread_local std::vector<double> weights;
  contacts.clear();
  weights.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 normal = state.contactNormal(static_cast<int>(i));
    const double f = potentialWeight(normal, d[i]);
    if (f == 0.0) continue;
    // The hand pushes along the virtual contact's normal: the object's outward normal is its opposite.
    contacts.push_back({state.contactPosition(static_cast<int>(i)), -normal, friction_ > 0.0 ? friction_ : vcs[i].mu, vcs[i].torsion});
    weights.push_back(f);
  }
  if (contacts.size() < 2) return 1.0;
  std::vector<Wrench> w = contactWrenches(contacts, 8, center_world_, radius_);
  std::size_t k = 0;
  for (std::size_t i = 0; i < contacts.size(); ++i)
    for (int e = 0; e < contactEdgeCount(contacts[i], 8); ++e) w[k++] *= weights[i];
  if (!formClosure(w)) return 1.0;
  thread_local std::vector<Vec3> forces;
  forces.clear();
  for (const Wrench& x : w) forces.push_back(x.head<3>());
  const GraspQuality q = forceEpsilonQuality(forces);
  return q.force_closure ? -q.epsilon : 1.0;
}

double GraspEnergy::contactEnergy(const HandState& state) const {
  ContactDistance d[kMaxContacts];
  return contactEnergy(state, d, contactDistances(state, d));
}

double GraspEnergy::potentialQualityEnergy(const HandState& state) const {
  ContactDistance d[kMaxContacts];
  return potentialQualityEnergy(state, d, contactDistances(state, d));
}

bool GraspEnergy::legal(const HandState& state) const {
  // A ball that holds no surface is wholly outside or wholly inside: a cheap any-hit query, and a parity
  // test only for balls within the object's reach. Where the surface passes through a cluster's ball,
  // its samples are checked one by one (a sample is inside when it sits behind its closest face).
  auto inside = [&](const Vec3& p, double r) {
    return (p - center_world_).norm() <= radius_ + r && scene_->contains(object_, p);
  };
  const auto& geometry = hand_->linkGeometry();
  for (std::size_t l = 0; l < geometry.size(); ++l) {
    const LinkGeometry& g = geometry[l];
    if (g.samples.empty()) continue;
    const Transform& T = state.T_world_link(static_cast<int>(l));
    const Vec3 c = T * g.sphere_center;
    if (!scene_->anyWithin(c, object_, g.sphere_radius)) {
      if (inside(c, g.sphere_radius)) return false;
      continue;
    }
    for (std::size_t k = 0; k + 1 < g.cluster_begin.size(); ++k) {
      const Vec3 cc = T * g.cluster_center[k];
      const ClosestPoint cpc = scene_->closestPoint(cc, object_, g.cluster_radius[k]);
      if (!cpc.found) {
        if (inside(cc, g.cluster_radius[k])) return false;
        continue;
      }
      // The surface passes through the cluster's ball. A sample on the same side as the centre (no
      // crossing on the segment between them) shares its side; the others get their own closest face.
      const bool centre_inside = (cc - cpc.point).dot(cpc.normal) < 0.0;
      for (int i = g.cluster_begin[k]; i < g.cluster_begin[k + 1]; ++i) {
        const Vec3 p = T * g.samples[static_cast<std::size_t>(i)];
        if (!scene_->segmentHits(cc, p, object_)) {
          if (centre_inside) return false;
          continue;
        }
        const ClosestPoint cp = scene_->closestPoint(p, object_, g.cluster_radius[k] * 2.0 + 1e-3);
        if (cp.found && (p - cp.point).dot(cp.normal) < 0.0) return false;
      }
    }
  }
  return true;
}

double GraspEnergy::energy(const HandState& state, GraspEnergyData* data) const {
  ContactDistance d[kMaxContacts];
  const std::size_t n = contactDistances(state, d, data);  // one distance query per virtual contact, shared
  switch (type_) {
    case EnergyType::Contact: return contactEnergy(state, d, n);
    case EnergyType::PotentialQuality: return potentialQualityEnergy(state, d, n);
    case EnergyType::GuidedPotentialQuality: {
      const double pq = potentialQualityEnergy(state, d, n);
      return pq > 0.0 ? contactEnergy(state, d, n) : pq;
    }
  }
  return 0.0;
}

EnergyResult GraspEnergy::evaluate(const HandState& state) const {
  EnergyResult r;
  r.legal = legal(state);
  if (r.legal) r.energy = energy(state);
  return r;
}

}  // namespace eigengrasp
