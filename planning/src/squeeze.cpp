#include "eigengrasp/planning/squeeze.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"

namespace eigengrasp {

const char* toString(SqueezeRecipe r) {
  switch (r) {
    case SqueezeRecipe::Forces:
      return "forces";
    case SqueezeRecipe::Balanced:
      return "balanced";
    case SqueezeRecipe::Closing:
      return "closing";
    case SqueezeRecipe::Normals:
      return "normals";
    case SqueezeRecipe::Bodex:
      return "bodex";
    case SqueezeRecipe::Scaled:
      return "scaled";
    case SqueezeRecipe::Given:
      return "given";
  }
  return "?";
}

std::optional<SqueezeRecipe> parseSqueezeRecipe(const std::string& text) {
  for (const auto r : {SqueezeRecipe::Forces, SqueezeRecipe::Balanced, SqueezeRecipe::Closing, SqueezeRecipe::Normals,
                       SqueezeRecipe::Bodex, SqueezeRecipe::Scaled, SqueezeRecipe::Given})
    if (text == toString(r)) return r;
  return std::nullopt;
}

SqueezeRecipe requireSqueezeRecipe(const std::string& text, const std::string& where, bool allow_given) {
  const auto r = parseSqueezeRecipe(text);
  if (!r || (*r == SqueezeRecipe::Given && !allow_given))
    throw Error(ErrorCode::InvalidArgument, where,
                "'" + text + "' is not forces, balanced, closing, normals, bodex or scaled");
  return *r;
}

const char* toString(ForcePlanStatus s) {
  switch (s) {
    case ForcePlanStatus::Planned:
      return "planned";
    case ForcePlanStatus::Unresisted:
      return "unresisted";
    case ForcePlanStatus::Unbalanced:
      return "unbalanced";
    case ForcePlanStatus::NoContacts:
      return "no_contacts";
    case ForcePlanStatus::NotUsed:
      return "not_used";
  }
  return "?";
}

Eigen::VectorXd servoStiffness(const HandModel& hand, double kp, double prismatic_kp) {
  const KinematicTree& tree = hand.tree();
  Eigen::VectorXd k = Eigen::VectorXd::Zero(hand.postureSize());
  for (int j = 0; j < static_cast<int>(tree.joints().size()); ++j) {
    const Joint& J = tree.joints()[static_cast<std::size_t>(j)];
    if (J.type == JointType::Fixed) continue;
    const JointDrive& dr = tree.drive(j);
    for (int p = 0; p < hand.postureSize(); ++p)
      if (dr.dof == hand.postureDofs()[static_cast<std::size_t>(p)])
        k[p] += (J.type == JointType::Prismatic ? prismatic_kp : kp) * dr.multiplier * dr.multiplier;
  }
  return k;
}

namespace {

// Whether the force the hand applies at a contact lies in its friction cone: it presses (along −normal)
// and its tangential part is at most μ times that.
bool inCone(const Vec3& f, const Vec3& n, double mu) {
  const double fn = -f.dot(n);
  if (fn < 0.0) return false;
  return (f + fn * n).norm() <= mu * fn + 1e-12;
}

// The contacts' grasp map (6 × 3k; torques about `center` over `radius`), for those whose index is in `use`.
Eigen::MatrixXd graspMap(const std::vector<GraspContact>& c, const std::vector<int>& use, const Vec3& center,
                         double radius) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6, 3 * static_cast<Eigen::Index>(use.size()));
  for (std::size_t k = 0; k < use.size(); ++k) {
    const Vec3 r = (c[static_cast<std::size_t>(use[k])].point - center) / radius;
    const auto col = static_cast<Eigen::Index>(3 * k);
    G.block<3, 3>(0, col) = Mat3::Identity();
    Mat3 X;
    X << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    G.block<3, 3>(3, col) = X;
  }
  return G;
}

// Per push direction, each contact's share of a 1 N push at the centre (−G⁺w over the pressing
// contacts; zero for the others), and whether the share cancels the push (false: the contacts cannot
// oppose it by any forces).
struct LoadShare {
  std::vector<std::vector<Vec3>> share;  // [direction][contact]
  bool resisted = true;
};
LoadShare loadShare(const std::vector<GraspContact>& contacts, const std::vector<Vec3>& forces, const Vec3& center,
                    double radius) {
  LoadShare out;
  std::vector<int> use;
  double total = 0.0;
  for (std::size_t i = 0; i < contacts.size(); ++i) total += std::max(0.0, -forces[i].dot(contacts[i].normal));
  for (std::size_t i = 0; i < contacts.size(); ++i)
    if (-forces[i].dot(contacts[i].normal) > 1e-3 * total) use.push_back(static_cast<int>(i));
  out.share.assign(6, std::vector<Vec3>(contacts.size(), Vec3::Zero()));
  if (use.empty()) {
    out.resisted = false;
    return out;
  }
  const Eigen::MatrixXd G = graspMap(contacts, use, center, radius);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(G);
  for (int d = 0; d < 6; ++d) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(6);
    w[d / 2] = d % 2 == 0 ? 1.0 : -1.0;
    const Eigen::VectorXd x = -cod.solve(w);
    if ((G * x + w).norm() > 1e-6) out.resisted = false;
    for (std::size_t k = 0; k < use.size(); ++k)
      out.share[static_cast<std::size_t>(d)][static_cast<std::size_t>(use[k])] =
          x.segment<3>(static_cast<Eigen::Index>(3 * k));
  }
  return out;
}

// The largest t in [0, hi] with f + t·b in the cone (the set is an interval from 0 when f is inside).
double largestAlong(const Vec3& f, const Vec3& b, const Vec3& n, double mu, double hi) {
  if (!inCone(f, n, mu)) return 0.0;
  if (inCone(f + hi * b, n, mu)) return hi;
  double lo = 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (inCone(f + mid * b, n, mu) ? lo : hi) = mid;
  }
  return lo;
}

// The least s in [0, hi] with s·a + b in the cone (a strictly inside it: the set is [s0, ∞)); +inf when
// even hi is not enough.
double leastGrip(const Vec3& a, const Vec3& b, const Vec3& n, double mu, double hi) {
  if (inCone(b, n, mu)) return 0.0;
  if (!inCone(hi * a + b, n, mu)) return std::numeric_limits<double>::infinity();
  double lo = 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (inCone(mid * a + b, n, mu) ? hi : lo) = mid;
  }
  return hi;
}

struct Kinematics {
  Eigen::MatrixXd A;  // 3 per contact × posture joints: each contact point's Jacobian, root frame
  Mat3 R_root_object;
};

Kinematics contactJacobians(const HandModel& hand, const SqueezeInput& g) {
  const KinematicTree& tree = hand.tree();
  const Eigen::VectorXd q = hand.treeConfiguration(g.grasp);
  KinematicData kd = tree.makeData();
  tree.forwardKinematics(q, kd);
  const Transform T_object_root = g.T_object_palm * hand.T_palm_root(q);
  Kinematics k;
  k.R_root_object = T_object_root.linear().transpose();
  const int n = hand.postureSize();
  k.A.resize(3 * static_cast<Eigen::Index>(g.contacts.size()), n);
  for (std::size_t i = 0; i < g.contacts.size(); ++i) {
    const GraspContact& c = g.contacts[i];
    if (c.link < 0 || c.link >= static_cast<int>(tree.links().size()))
      throw Error(ErrorCode::InvalidArgument, "squeeze", "a contact on no link of " + hand.name());
    const Vec3 p_link =
        (T_object_root * kd.T_root_link[static_cast<std::size_t>(c.link)]).inverse(Eigen::Isometry) * c.point;
    const auto J = tree.pointJacobian(q, kd, c.link, p_link);
    for (int p = 0; p < n; ++p)
      k.A.block<3, 1>(static_cast<Eigen::Index>(3 * i), p) =
          J.block<3, 1>(0, hand.postureDofs()[static_cast<std::size_t>(p)]);
  }
  return k;
}

// Per posture joint: 1 (rad), or prismatic_scale (m per rad of squeeze and offset).
Eigen::VectorXd postureUnits(const HandModel& hand, double prismatic_scale) {
  Eigen::VectorXd u = Eigen::VectorXd::Ones(hand.postureSize());
  for (int p = 0; p < hand.postureSize(); ++p)
    if (hand.tree()
            .joints()[static_cast<std::size_t>(hand.tree().dofJoint(hand.postureDofs()[static_cast<std::size_t>(p)]))]
            .type == JointType::Prismatic)
      u[p] = prismatic_scale;
  return u;
}

// The closing direction scaled so that its largest component is one unit (rad, or prismatic_scale m).
Eigen::VectorXd unitClosing(const HandModel& hand, const Eigen::VectorXd& unit) {
  Eigen::VectorXd closing = hand.closingDirection();
  if (const double cmax = closing.cwiseQuotient(unit).cwiseAbs().maxCoeff(); cmax > 0) closing /= cmax;
  return closing;
}

void postureLimits(const HandModel& hand, Eigen::VectorXd& lo, Eigen::VectorXd& hi) {
  const KinematicTree& tree = hand.tree();
  lo.resize(hand.postureSize()), hi.resize(hand.postureSize());
  for (int p = 0; p < hand.postureSize(); ++p) {
    const Joint& J =
        tree.joints()[static_cast<std::size_t>(tree.dofJoint(hand.postureDofs()[static_cast<std::size_t>(p)]))];
    lo[p] = J.lower, hi[p] = J.upper;
  }
}

}  // namespace

Eigen::VectorXd openedPosture(const HandModel& hand, const Eigen::VectorXd& grasp, double pre_open,
                              double prismatic_scale) {
  if (grasp.size() != hand.postureSize())
    throw Error(ErrorCode::InvalidArgument, "pre-grasp", "a posture that does not fit " + hand.name());
  Eigen::VectorXd lo, hi;
  postureLimits(hand, lo, hi);
  return (grasp - pre_open * unitClosing(hand, postureUnits(hand, prismatic_scale))).cwiseMax(lo).cwiseMin(hi);
}

namespace {
// The margin for a load share already found (it depends on which contacts press, not on how hard).
double marginFor(const LoadShare& ls, const std::vector<GraspContact>& contacts, const std::vector<Vec3>& forces,
                 double mu) {
  if (!ls.resisted) return 0.0;
  double margin = 1e4;
  for (int d = 0; d < 6; ++d)
    for (std::size_t i = 0; i < contacts.size(); ++i)
      margin = std::min(margin, largestAlong(forces[i], ls.share[static_cast<std::size_t>(d)][i],
                                             contacts[i].normal.normalized(), mu, margin));
  return margin;
}
}  // namespace

double forcePlanMargin(const std::vector<GraspContact>& contacts, const std::vector<Vec3>& forces, double mu,
                       const Vec3& center, double radius) {
  if (contacts.empty() || forces.size() != contacts.size()) return 0.0;
  return marginFor(loadShare(contacts, forces, center, radius), contacts, forces, mu);
}

bool separateSqueeze(SqueezePlan& plan, const Eigen::VectorXd& grasp, const SelfCollision& self_collision,
                     const HandScene& scene, HandState& state) {
  const HandModel& hand = state.model();
  if (plan.posture.size() != hand.postureSize() || grasp.size() != hand.postureSize())
    throw Error(ErrorCode::InvalidArgument, "squeeze", "the postures do not fit hand " + hand.name());
  state.setConfiguration(hand.treeConfiguration(plan.posture));
  if (!self_collision.collides(state, scene)) return true;
  const Eigen::VectorXd before = plan.posture;
  const bool freed = self_collision.openApart(state, hand.treeConfiguration(grasp), scene);
  plan.posture = freed ? hand.postureOf(state.configuration()) : grasp;
  plan.clamped = true;
  for (int i = 0; i < plan.posture.size(); ++i) {  // K·Δq with Δq shortened
    const double was = before[i] - grasp[i];
    plan.torques[i] = std::abs(was) > 0 ? plan.torques[i] * (plan.posture[i] - grasp[i]) / was : 0.0;
  }
  return freed;
}

SqueezePlan planSqueeze(const HandModel& hand, const SqueezeInput& g, const SqueezeOptions& o) {
  const int n = hand.postureSize();
  if (g.grasp.size() != n || !g.grasp.allFinite() ||
      (g.pre_grasp.size() != 0 && (g.pre_grasp.size() != n || !g.pre_grasp.allFinite())))
    throw Error(ErrorCode::InvalidArgument, "squeeze",
                "a posture that does not fit " + hand.name() + "'s " + std::to_string(n) + " posture joints");
  if (o.recipe == SqueezeRecipe::Given)
    throw Error(ErrorCode::InvalidArgument, "squeeze", "a given squeeze is the grasp's own, not planned");
  const Eigen::VectorXd unit = postureUnits(hand, o.prismatic_scale);
  const Eigen::VectorXd closing = unitClosing(hand, unit);
  const Eigen::VectorXd K = servoStiffness(hand, o.kp, o.prismatic_kp);
  Eigen::VectorXd lo, hi;
  postureLimits(hand, lo, hi);

  SqueezePlan plan;
  plan.recipe = o.recipe;
  plan.pre_grasp = g.pre_grasp.size() ? g.pre_grasp : openedPosture(hand, g.grasp, o.pre_open, o.prismatic_scale);
  auto finish = [&](Eigen::VectorXd target) {
    const Eigen::VectorXd c = target.cwiseMax(lo).cwiseMin(hi);
    if ((c - target).cwiseAbs().maxCoeff() > 1e-12) plan.clamped = true;
    plan.posture = c;
    plan.torques = K.cwiseProduct(c - g.grasp);
    return plan;
  };
  const bool use_contacts =
      o.recipe == SqueezeRecipe::Forces || o.recipe == SqueezeRecipe::Balanced || o.recipe == SqueezeRecipe::Normals;
  if (o.recipe == SqueezeRecipe::Closing || (use_contacts && g.contacts.empty())) {
    if (use_contacts) plan.status = ForcePlanStatus::NoContacts;
    plan.recipe = SqueezeRecipe::Closing;
    return finish(g.grasp + o.squeeze * closing);
  }
  if (o.recipe == SqueezeRecipe::Bodex) {
    return finish(2.0 * g.grasp - plan.pre_grasp);
  }
  if (o.recipe == SqueezeRecipe::Scaled) return finish(o.scale * g.grasp);

  const Kinematics k = contactJacobians(hand, g);
  if (o.recipe == SqueezeRecipe::Normals) {
    Eigen::VectorXd b(k.A.rows());
    for (std::size_t i = 0; i < g.contacts.size(); ++i)
      b.segment<3>(static_cast<Eigen::Index>(3 * i)) =
          k.R_root_object * (-o.squeeze_depth * g.contacts[i].normal.normalized());
    const Eigen::VectorXd dq =
        (k.A.transpose() * k.A + 1e-4 * Eigen::MatrixXd::Identity(n, n)).ldlt().solve(k.A.transpose() * b);
    return finish(g.grasp + dq);
  }

  // Forces and Balanced: the balanced internal forces (unit total normal force), the offsets they need.
  std::vector<WrenchContact> wc;
  for (const GraspContact& c : g.contacts)
    wc.push_back({c.point, c.normal.normalized(),
                  (o.recipe == SqueezeRecipe::Forces ? 0.7 * o.plan_friction : 0.8 * o.test_friction)});
  const BalancedForces bf = balancedContactForces(wc, o.cone_edges, g.center, g.radius);
  auto offsets = [&](const std::vector<Vec3>& f) {
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < f.size(); ++i)
      tau += k.A.middleRows(static_cast<Eigen::Index>(3 * i), 3).transpose() * (k.R_root_object * f[i]);
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
    for (int p = 0; p < n; ++p)
      if (K[p] > 0.0) dq[p] = tau[p] / K[p];
    return dq;
  };
  const Eigen::VectorXd dq1 = offsets(bf.forces);  // per newton of total normal force
  const double largest1 = dq1.cwiseQuotient(unit).cwiseAbs().maxCoeff();
  if (bf.forces.empty() || !(largest1 > 1e-12) || !dq1.allFinite()) {
    plan.status = ForcePlanStatus::NoContacts;
    plan.recipe = SqueezeRecipe::Closing;
    return finish(g.grasp + o.squeeze * closing);
  }
  // Which contacts press, and their share of each push: the same at any grip.
  const LoadShare ls = loadShare(g.contacts, bf.forces, g.center, g.radius);
  double grip = 0.0;
  if (o.recipe == SqueezeRecipe::Balanced) {
    grip = o.squeeze / largest1;
    plan.status = ForcePlanStatus::NotUsed;
  } else {
    // The least grip for which every push's load share stays inside every cone at the plan's μ.
    const double cap = o.max_offset / largest1;  // the grip the offsets allow
    double need = 0.0;
    bool resisted = ls.resisted;
    for (int d = 0; d < 6 && resisted; ++d)
      for (std::size_t i = 0; i < g.contacts.size() && resisted; ++i) {
        const double s = leastGrip(bf.forces[i], o.push_force * ls.share[static_cast<std::size_t>(d)][i],
                                   g.contacts[i].normal.normalized(), o.plan_friction, 1e4);
        if (!std::isfinite(s)) resisted = false;
        need = std::max(need, s);
      }
    plan.status = !resisted            ? ForcePlanStatus::Unresisted
                  : bf.residual > 0.05 ? ForcePlanStatus::Unbalanced
                                       : ForcePlanStatus::Planned;
    grip = resisted ? std::max(o.min_grip, o.safety * need) : cap;
    if (grip > cap) {
      grip = cap;
      plan.clamped = true;
    }
  }
  plan.grip = grip;
  for (const Vec3& f : bf.forces) plan.forces.push_back(grip * f);
  plan.margin = marginFor(ls, g.contacts, plan.forces, o.test_friction);
  return finish(g.grasp + grip * dq1);
}

}  // namespace eigengrasp
