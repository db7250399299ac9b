#include "eigengrasp/hand/auto_grasp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

const char* toString(AutoGraspStatus status) {
  switch (status) {
    case AutoGraspStatus::Closed: return "closed";
    case AutoGraspStatus::StartsInCollision: return "starts_in_collision";
    case AutoGraspStatus::IterationLimit: return "iteration_limit";
  }
  return "?";
}

namespace {

struct LinkDistance {
  double gap = std::numeric_limits<double>::infinity();  // lower bound on the link–object gap, m
  ClosestPoint closest;                                   // set when the exact samples were queried
};

// Lower bound on the gap between one link and the object, looking no farther than `horizon`; exact (the
// signed minimum over the link's samples) when the bounding sphere comes within `exact_within`.
LinkDistance linkGap(const LinkGeometry& g, const Transform& T_world_link, const Scene& scene, int object,
                     double horizon, double exact_within, int& queries) {
  LinkDistance out;
  const Vec3 c = T_world_link * g.sphere_center;
  ++queries;
  const ClosestPoint cs = scene.closestPoint(c, object, horizon + g.sphere_radius);
  if (!cs.found) {
    out.gap = horizon;
    return out;
  }
  out.gap = cs.distance - g.sphere_radius;
  if (out.gap > exact_within) return out;
  // The sphere is close: take the true gap over the link's surface samples, visiting the clusters nearest
  // first and skipping those whose bounding sphere is farther than the best gap so far.
  double best = horizon;
  bool found = false;
  const std::size_t nc = g.cluster_center.size();
  std::array<std::pair<double, int>, 64> order;
  std::size_t n_order = 0;
  for (std::size_t k = 0; k < nc && n_order < order.size(); ++k) {
    ++queries;
    const ClosestPoint cc = scene.closestPoint(T_world_link * g.cluster_center[k], object, best + g.cluster_radius[k]);
    if (cc.found) order[n_order++] = {cc.distance - g.cluster_radius[k], static_cast<int>(k)};
  }
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_order));
  for (std::size_t o = 0; o < n_order; ++o) {
    if (order[o].first > best) break;
    const int k = order[o].second;
    for (int i = g.cluster_begin[k]; i < g.cluster_begin[k + 1]; ++i) {
      const Vec3 p = T_world_link * g.samples[i];
      ++queries;
      const ClosestPoint cp = scene.closestPoint(p, object, found ? std::max(best, 0.0) : best);
      if (!cp.found) continue;
      double d = cp.distance;
      if ((p - cp.point).dot(cp.normal) < 0.0) d = -d;  // the sample is inside the object
      if (!found || d < best) {
        best = d;
        out.closest = cp;
        found = true;
      }
    }
  }
  out.gap = found ? best : horizon;
  return out;
}

// μ of a link's contacts: its first virtual contact's, else that of the first on a link it is rigidly
// fixed to (a pad's skin), else the options'.
double linkFriction(const HandModel& hand, int l, const AutoGraspOptions& opt) {
  for (const auto& vc : hand.contacts())
    if (vc.link == l) return vc.mu;
  const KinematicTree& tree = hand.tree();
  for (const auto& vc : hand.contacts())
    if (tree.fixedTo(l, vc.link) || tree.fixedTo(vc.link, l)) return vc.mu;
  return opt.friction;
}

// The contacts of a link that touches: its samples within `within` of the object, each taken to its
// closest object point, merged when closer than `merge` (the nearest sample of a group speaks for it), at
// most kMaxContactsPerLink of them, nearest first. GraspIt! likewise reports a contact per touching
// triangle pair, so a phalanx lying along a surface resists torques about it. A soft link reports one,
// the nearest: a soft contact is the whole patch (its torsion stands for the patch's extent), and four
// of them would count one pad's moment four times (and cost the 6-D hull four times the wrenches).
constexpr std::size_t kMaxContactsPerLink = 4;

std::vector<GraspContact> linkContacts(const LinkGeometry& g, const Transform& T_world_link, const Scene& scene, int object,
                                       double within, double merge, int link, double mu, double torsion, int& queries) {
  std::vector<std::pair<double, ClosestPoint>> found;
  for (std::size_t k = 0; k + 1 < g.cluster_begin.size(); ++k) {
    ++queries;
    if (!scene.anyWithin(T_world_link * g.cluster_center[k], object, g.cluster_radius[k] + within)) continue;
    for (int i = g.cluster_begin[k]; i < g.cluster_begin[k + 1]; ++i) {
      const Vec3 p = T_world_link * g.samples[i];
      ++queries;
      const ClosestPoint cp = scene.closestPoint(p, object, within);
      if (cp.found) found.emplace_back((p - cp.point).dot(cp.normal) < 0.0 ? -cp.distance : cp.distance, cp);
    }
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<GraspContact> out;
  for (const auto& entry : found) {
    const ClosestPoint& cp = entry.second;  // (not a structured binding: clang 14 cannot capture one)
    const bool merged = std::any_of(out.begin(), out.end(), [&](const GraspContact& c) { return (c.point - cp.point).norm() < merge; });
    if (merged) continue;
    GraspContact c;
    c.link = link;
    c.point = cp.point;
    c.normal = cp.normal;
    c.distance = std::max(entry.first, 0.0);
    c.mu = mu;
    c.torsion = torsion;
    out.push_back(c);
    if (out.size() == (torsion > 0.0 ? std::size_t{1} : kMaxContactsPerLink)) break;
  }
  return out;
}

double measurePenetration(const HandState& state, const HandScene& hs) {
  double depth = 0.0;
  for (std::size_t l = 0; l < hs.link_bodies.size(); ++l) {
    const int body = hs.link_bodies[l];
    if (body >= 0) depth = std::max(depth, hs.scene.collide(body, state.T_world_link(static_cast<int>(l)), hs.object).penetration_depth);
  }
  return depth;
}

}  // namespace

int penetratingLink(const HandState& state, const HandScene& hand_scene, int* distance_queries) {
  // Exact: a link whose samples all lie outside and farther than its cover radius cannot cross the
  // surface; any other link gets Scene::collide.
  const HandModel& hand = state.model();
  const Scene& scene = hand_scene.scene;
  const int object = hand_scene.object;
  int queries = 0;
  int found = -1;
  for (int l = 0; l < static_cast<int>(hand.tree().links().size()) && found < 0; ++l) {
    const int body = hand_scene.link_bodies[l];
    if (body < 0) continue;
    const LinkGeometry& g = hand.linkGeometry()[l];
    const double cover = g.cover_radius;
    const LinkDistance ld = linkGap(g, state.T_world_link(l), scene, object, 1.01 * cover + 1e-9, cover, queries);
    if (ld.gap > cover && !g.samples.empty() && !scene.contains(object, state.T_world_link(l) * g.samples[0])) continue;
    if (scene.collide(body, state.T_world_link(l), object, false).colliding) found = l;
  }
  if (distance_queries) *distance_queries += queries;
  return found;
}

ApproachResult approachToContact(HandState& state, const HandScene& hand_scene, double max_distance, double contact_distance) {
  if (!(max_distance >= 0.0) || !(contact_distance > 0.0))
    throw Error(ErrorCode::InvalidArgument, "approach", "max_distance must be ≥ 0 and contact_distance positive");
  const HandModel& hand = state.model();
  const Scene& scene = hand_scene.scene;
  const int object = hand_scene.object;
  const int nl = static_cast<int>(hand.tree().links().size());
  const Transform T_start = state.T_world_palm();
  const Vec3 dir = (T_start * hand.T_palm_approach()).linear().col(2);
  ApproachResult r;
  // Conservative advancement of a rigid translation: every point moves at unit speed, so a link's gap
  // is also the distance it may travel untouched. Only links whose allowance ran out are queried again.
  std::vector<double> allowance(static_cast<std::size_t>(nl), 0.0);
  for (int it = 0; it < 200; ++it) {
    const double remaining = max_distance - r.distance;
    double step = remaining;
    for (int l = 0; l < nl; ++l) {
      const LinkGeometry& g = hand.linkGeometry()[l];
      if (g.samples.empty()) continue;
      if (allowance[l] <= 0.0) {
        const LinkDistance ld = linkGap(g, state.T_world_link(l), scene, object, remaining + contact_distance, contact_distance,
                                        r.distance_queries);
        if (ld.gap <= contact_distance) {
          r.touched = true;
          r.link = l;
          break;
        }
        allowance[l] = ld.gap - 0.5 * contact_distance;
      }
      step = std::min(step, allowance[l]);
    }
    if (r.touched || step <= 0.0) break;
    r.distance += step;
    for (auto& a : allowance) a -= step;
    state.setPalmPose(Transform(Eigen::Translation3d(r.distance * dir)) * T_start);
    if (r.distance >= max_distance) break;
  }
  // The samples stand for the surface to within their cover radius: make sure, exactly, that the hand did
  // not pass into the object between them, backing off by the contact distance a few times if it did.
  for (int back = 0; back < 5 && r.distance > 0.0; ++back) {
    if (penetratingLink(state, hand_scene, &r.distance_queries) < 0) return r;
    r.distance = std::max(0.0, r.distance - contact_distance);
    state.setPalmPose(Transform(Eigen::Translation3d(r.distance * dir)) * T_start);
  }
  if (r.distance > 0.0 && penetratingLink(state, hand_scene, &r.distance_queries) >= 0) {
    r.distance = 0.0;
    state.setPalmPose(T_start);
  }
  return r;
}

AutoGraspResult autoGrasp(HandState& state, const HandScene& hand_scene, const AutoGraspOptions& opt) {
  const Scene& scene = hand_scene.scene;
  const int object = hand_scene.object;
  if (object < 0) throw Error(ErrorCode::InvalidArgument, "autograsp", "the scene has no object");
  if (!(opt.contact_distance > 0.0) || !(opt.max_step > 0.0) || opt.max_iterations <= 0)
    throw Error(ErrorCode::InvalidArgument, "autograsp", "contact_distance, max_step and max_iterations must be positive");
  const HandModel& hand = state.model();
  const KinematicTree& tree = hand.tree();
  const int nd = tree.numDofs();
  const int nl = static_cast<int>(tree.links().size());
  const Eigen::VectorXd v = hand.treeClosingDirection();
  const Eigen::VectorXd lo = tree.lowerLimits(), hi = tree.upperLimits();
  Eigen::VectorXd q = state.configuration();

  AutoGraspResult result;
  result.dof_at_limit.assign(static_cast<std::size_t>(nd), false);
  std::vector<bool> active(static_cast<std::size_t>(nd), false);
  for (int d = 0; d < nd; ++d) {
    if (v[d] == 0.0) continue;
    const bool blocked = (v[d] > 0.0 && q[d] >= hi[d]) || (v[d] < 0.0 && q[d] <= lo[d]);
    active[d] = !blocked;
    result.dof_at_limit[d] = blocked;
  }
  auto movesWithActive = [&](int l) {
    for (int d : tree.dofsMovingLink(l))
      if (active[d]) return true;
    return false;
  };

  // Refuse to close a hand that already penetrates the object.
  if (opt.check_start) {
    const int l = penetratingLink(state, hand_scene, &result.distance_queries);
    if (l >= 0) {
      result.status = AutoGraspStatus::StartsInCollision;
      result.reason = "link '" + tree.links()[l].name + "' penetrates the object";
      if (opt.measure_penetration) {  // the depth costs more than the test: only when asked for
        result.max_penetration = scene.collide(hand_scene.link_bodies[l], state.T_world_link(l), object).penetration_depth;
        result.reason += " by " + std::to_string(result.max_penetration) + " m";
      }
      return result;
    }
  }

  std::vector<bool> touching(static_cast<std::size_t>(nl), false);
  // Conservative advancement: each link has a time it may still close without touching (its gap over a
  // bound on its speed). Only links whose time has run out are queried again, so an iteration costs
  // about one link's distance query, not every link's. Stopping DOFs only slows links: times stay valid.
  std::vector<double> safe_time(static_cast<std::size_t>(nl), 0.0);
  auto friction = [&](int l) { return linkFriction(hand, l, opt); };
  // Bound on the speed of any point of link l per unit closing time: Σ |rate_j| · reach_j, where reach_j
  // runs from joint j through the joint origins down to the link's bounding sphere. Each term is a
  // distance between two points of one rigid link, so the bound holds for the whole motion, not only here.
  auto speedBound = [&](int l) {
    const LinkGeometry& g = hand.linkGeometry()[l];
    Vec3 previous = state.T_world_link(l) * g.sphere_center;
    double reach = g.sphere_radius, speed = 0.0;
    for (int link = l; tree.links()[link].parent_joint >= 0;) {
      const int j = tree.links()[link].parent_joint;
      const Joint& J = tree.joints()[j];
      const JointDrive& D = tree.drive(j);
      const Vec3 origin = state.T_world_link(J.child_link) * J.T_joint_child.inverse(Eigen::Isometry).translation();
      reach += (previous - origin).norm();
      previous = origin;
      if (D.dof >= 0 && active[D.dof]) {
        const double rate = std::abs(D.multiplier * v[D.dof]);
        speed += J.type == JointType::Revolute ? rate * reach : rate;
      }
      link = J.parent_link;
    }
    return speed;
  };
  for (result.iterations = 0; result.iterations < opt.max_iterations; ++result.iterations) {
    double vmax = 0.0;
    for (int d = 0; d < nd; ++d)
      if (active[d]) vmax = std::max(vmax, std::abs(v[d]));
    if (vmax == 0.0) {
      result.status = AutoGraspStatus::Closed;
      result.reason = std::to_string(result.contacts.size()) + " links in contact";
      if (opt.measure_penetration) result.max_penetration = measurePenetration(state, hand_scene);
      return result;
    }
    const double max_dt = opt.max_step / vmax;
    double dt = max_dt;
    for (int l = 0; l < nl; ++l) {
      const LinkGeometry& g = hand.linkGeometry()[l];
      if (touching[l] || g.samples.empty() || !movesWithActive(l)) continue;
      if (safe_time[l] <= 0.0) {
        const double speed = speedBound(l);
        if (speed == 0.0) continue;
        const LinkDistance ld = linkGap(g, state.T_world_link(l), scene, object, speed * max_dt + opt.contact_distance,
                                        opt.contact_distance, result.distance_queries);
        if (ld.gap <= opt.contact_distance) {
          touching[l] = true;
          std::vector<GraspContact> cs = linkContacts(g, state.T_world_link(l), scene, object, opt.contact_distance,
                                                      opt.contact_merge_distance, l, friction(l), hand.linkTorsion(l), result.distance_queries);
          if (cs.empty()) {  // the closest sample sat exactly on the band's edge: it alone
            GraspContact contact;
            contact.link = l;
            contact.point = ld.closest.point;
            contact.normal = ld.closest.normal;
            contact.distance = std::max(ld.gap, 0.0);
            contact.mu = friction(l);
            contact.torsion = hand.linkTorsion(l);
            cs.push_back(contact);
          }
          result.contacts.insert(result.contacts.end(), cs.begin(), cs.end());
          for (int d : tree.dofsMovingLink(l)) active[d] = false;  // GraspIt!: a touching link stops its chain
          continue;
        }
        safe_time[l] = (ld.gap - 0.5 * opt.contact_distance) / speed;
      }
      dt = std::min(dt, safe_time[l]);
    }
    // A DOF whose limit lies within the step stops there.
    for (int d = 0; d < nd; ++d)
      if (active[d]) dt = std::min(dt, ((v[d] > 0.0 ? hi[d] : lo[d]) - q[d]) / v[d]);
    for (int d = 0; d < nd; ++d) {
      if (!active[d]) continue;
      q[d] += dt * v[d];
      if ((v[d] > 0.0 && q[d] >= hi[d] - 1e-12) || (v[d] < 0.0 && q[d] <= lo[d] + 1e-12)) {
        q[d] = v[d] > 0.0 ? hi[d] : lo[d];
        active[d] = false;
        result.dof_at_limit[d] = true;
      }
    }
    for (int l = 0; l < nl; ++l) safe_time[l] -= dt;
    state.setConfiguration(q);
  }
  if (opt.measure_penetration) result.max_penetration = measurePenetration(state, hand_scene);
  result.status = AutoGraspStatus::IterationLimit;
  result.reason = "no rest after " + std::to_string(opt.max_iterations) + " iterations";
  return result;
}

namespace {

// The free fingers of parallel jaws (HandModel::jawPairs) whose other finger touches: links the closing
// stopped (their shared DOF is not at its limit) before they reached the object, each with its touching
// partner.
std::vector<std::pair<int, int>> freeCoupledFingers(const HandModel& hand, const AutoGraspResult& closed) {
  // A contact on a link fixed to the finger's (a pad's silicone skin, a separate body in Menagerie's
  // 2F-85) is the finger's.
  const KinematicTree& tree = hand.tree();
  auto touches = [&](int link) {
    return std::any_of(closed.contacts.begin(), closed.contacts.end(), [&](const GraspContact& c) { return tree.fixedTo(c.link, link); });
  };
  std::vector<std::pair<int, int>> out;
  for (const JawPair& jp : hand.jawPairs()) {
    if (closed.dof_at_limit[static_cast<std::size_t>(jp.dof)]) continue;
    const int a = hand.contacts()[static_cast<std::size_t>(jp.contact_a)].link, b = hand.contacts()[static_cast<std::size_t>(jp.contact_b)].link;
    const bool ta = touches(a), tb = touches(b);
    if (ta != tb) out.emplace_back(ta ? b : a, ta ? a : b);
  }
  return out;
}

}  // namespace

AutoGraspResult centerOnObject(HandState& state, const HandScene& hand_scene, AutoGraspResult closed, const AutoGraspOptions& opt, int max_rounds) {
  if (closed.status != AutoGraspStatus::Closed || closed.contacts.empty()) return closed;
  const HandModel& hand = state.model();
  const Scene& scene = hand_scene.scene;
  const int object = hand_scene.object;
  AutoGraspOptions again = opt;
  again.check_start = true;
  // A finger is its pad and the links fixed to it (a silicone skin): its gap is theirs, its contacts theirs.
  const KinematicTree& tree = hand.tree();
  const int n_links = static_cast<int>(tree.links().size());
  auto gapOf = [&](int finger) {
    double gap = std::numeric_limits<double>::infinity();
    for (int l = 0; l < n_links; ++l)
      if (tree.fixedTo(l, finger) && !hand.linkGeometry()[static_cast<std::size_t>(l)].samples.empty())
        gap = std::min(gap, linkGap(hand.linkGeometry()[static_cast<std::size_t>(l)], state.T_world_link(l), scene, object, 0.2, 0.2,
                                    closed.distance_queries).gap);
    return gap;
  };
  for (int round = 0;; ++round) {
    std::vector<std::pair<int, int>> free = freeCoupledFingers(hand, closed);
    // A free finger within the contact distance already touches (the closing stopped its DOF before it
    // was asked): it joins the grasp.
    std::erase_if(free, [&](const std::pair<int, int>& f) {
      const int finger = f.first;
      if (std::any_of(closed.contacts.begin(), closed.contacts.end(), [&](const GraspContact& c) { return tree.fixedTo(c.link, finger); }))
        return true;  // joined already
      if (gapOf(finger) > opt.contact_distance) return false;
      bool joined = false;
      for (int l = 0; l < n_links; ++l) {
        if (!tree.fixedTo(l, finger) || hand.linkGeometry()[static_cast<std::size_t>(l)].samples.empty()) continue;
        const auto cs = linkContacts(hand.linkGeometry()[static_cast<std::size_t>(l)], state.T_world_link(l), scene, object, opt.contact_distance,
                                     opt.contact_merge_distance, l, linkFriction(hand, l, opt), hand.linkTorsion(l), closed.distance_queries);
        closed.contacts.insert(closed.contacts.end(), cs.begin(), cs.end());
        joined = joined || !cs.empty();
      }
      return joined;
    });
    if (free.empty() || round == max_rounds) return closed;
    double free_gap = std::numeric_limits<double>::infinity();
    int touching = -1;
    for (const auto& [l, partner] : free)
      if (const double g = gapOf(l); g < free_gap) free_gap = g, touching = partner;
    const double touch_gap = std::max(0.0, gapOf(touching));
    const double slide = 0.5 * (free_gap - touch_gap);  // both fingers then stand equally far from the object
    if (!(free_gap < 0.2) || !(slide > 0.0)) return closed;  // the free finger is nowhere near the object
    // The touching finger's motion per unit of closing, from a small closing step.
    const Eigen::VectorXd q = state.configuration();
    const Vec3 before = state.T_world_link(touching).translation();
    const double eps = 1e-4;
    state.setConfiguration(q + eps * hand.treeClosingDirection());
    const Vec3 velocity = (state.T_world_link(touching).translation() - before) / eps;
    state.setConfiguration(q);
    if (velocity.norm() < 1e-9) return closed;
    const Transform T_before = state.T_world_palm();
    state.setPalmPose(Transform(Eigen::Translation3d(-slide * velocity.normalized())) * T_before);
    const int queries = closed.distance_queries;
    AutoGraspResult next = autoGrasp(state, hand_scene, again);
    next.distance_queries += queries;
    if (next.status == AutoGraspStatus::StartsInCollision) {  // the slide ran the hand into the object
      state.setPalmPose(T_before);
      state.setConfiguration(q);
      closed.distance_queries = next.distance_queries;
      return closed;
    }
    closed = std::move(next);
    if (closed.status != AutoGraspStatus::Closed || closed.contacts.empty()) return closed;
  }
}

}  // namespace eigengrasp
