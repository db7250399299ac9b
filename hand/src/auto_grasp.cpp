#include "eigengrasp/hand/auto_grasp.hpp"

#include <algorithm>
#include <array>
#include <cmath>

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

// Gap between one link and the object, exact (over samples) only when the bounding sphere is near.
LinkDistance linkGap(const LinkGeometry& g, const Transform& T_world_link, const Scene& scene, int object,
                     double reach, double contact_distance, int& queries) {
  LinkDistance out;
  const Vec3 c = T_world_link * g.sphere_center;
  const double horizon = reach + g.sphere_radius + contact_distance;
  ++queries;
  const ClosestPoint cs = scene.closestPoint(c, object, horizon);
  if (!cs.found) {
    out.gap = horizon - g.sphere_radius;
    return out;
  }
  out.gap = cs.distance - g.sphere_radius;
  if (out.gap > contact_distance) return out;
  // The sphere is close: take the true gap over the link's surface samples, visiting the clusters nearest
  // first and skipping those whose bounding sphere is farther than the best gap so far.
  double best = reach + contact_distance;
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
  out.gap = found ? best : reach + contact_distance;
  return out;
}

double measurePenetration(const HandState& state, HandScene& hs) {
  hs.update(state);
  double depth = 0.0;
  for (int body : hs.link_bodies)
    if (body >= 0) depth = std::max(depth, hs.scene.collide(body, hs.object).penetration_depth);
  return depth;
}

}  // namespace

AutoGraspResult autoGrasp(HandState& state, HandScene& hand_scene, const AutoGraspOptions& opt) {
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

  // Refuse to close a hand that already penetrates the object (exact surface and containment test).
  hand_scene.update(state);
  for (int l = 0; l < nl; ++l) {
    const int body = hand_scene.link_bodies[l];
    if (body < 0) continue;
    const CollisionResult c = scene.collide(body, object);
    if (c.colliding) {
      result.status = AutoGraspStatus::StartsInCollision;
      result.reason = "link '" + tree.links()[l].name + "' penetrates the object by " + std::to_string(c.penetration_depth) + " m";
      return result;
    }
  }

  std::vector<bool> touching(static_cast<std::size_t>(nl), false);
  auto friction = [&](int l) {
    for (const auto& vc : hand.contacts())
      if (vc.link == l) return vc.mu;
    return opt.friction;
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
    double dt = opt.max_step / vmax;
    bool stopped_some = false;
    for (int l = 0; l < nl; ++l) {
      const LinkGeometry& g = hand.linkGeometry()[l];
      if (touching[l] || g.samples.empty() || !movesWithActive(l)) continue;
      const Transform& T = state.T_world_link(l);
      const Vec3 c = T * g.sphere_center;
      // Speed bound of any point of the link per unit dt: Σ |ṡ_j| · (distance to joint axis).
      double speed = 0.0;
      for (int link = l; tree.links()[link].parent_joint >= 0;) {
        const int j = tree.links()[link].parent_joint;
        const Joint& J = tree.joints()[j];
        const JointDrive& D = tree.drive(j);
        if (D.dof >= 0 && active[D.dof]) {
          const double rate = std::abs(D.multiplier * v[D.dof]);
          if (J.type == JointType::Revolute) {
            const Vec3 origin = state.T_world_link(J.child_link) * J.T_joint_child.inverse(Eigen::Isometry).translation();
            speed += rate * ((c - origin).norm() + g.sphere_radius);
          } else {
            speed += rate;
          }
        }
        link = J.parent_link;
      }
      if (speed == 0.0) continue;
      const LinkDistance ld = linkGap(g, T, scene, object, speed * dt, opt.contact_distance, result.distance_queries);
      if (ld.gap <= opt.contact_distance) {
        touching[l] = true;
        stopped_some = true;
        GraspContact contact;
        contact.link = l;
        contact.point = ld.closest.point;
        contact.normal = ld.closest.normal;
        contact.distance = std::max(ld.gap, 0.0);
        contact.mu = friction(l);
        result.contacts.push_back(contact);
        for (int d : tree.dofsMovingLink(l)) active[d] = false;  // GraspIt!: a touching link stops its chain
        continue;
      }
      dt = std::min(dt, (ld.gap - 0.5 * opt.contact_distance) / speed);  // conservative advancement
    }
    if (stopped_some) continue;  // the active set changed: recompute the step
    std::vector<int> reaching;
    for (int d = 0; d < nd; ++d) {
      if (!active[d]) continue;
      const double t_limit = ((v[d] > 0.0 ? hi[d] : lo[d]) - q[d]) / v[d];
      if (t_limit <= dt) {
        dt = t_limit;
        reaching.assign(1, d);
      }
    }
    for (int d = 0; d < nd; ++d)
      if (active[d]) q[d] += dt * v[d];
    // Every DOF whose limit lies within this step stops there.
    for (int d = 0; d < nd; ++d) {
      if (!active[d]) continue;
      if ((v[d] > 0.0 && q[d] >= hi[d] - 1e-12) || (v[d] < 0.0 && q[d] <= lo[d] + 1e-12)) {
        q[d] = v[d] > 0.0 ? hi[d] : lo[d];
        active[d] = false;
        result.dof_at_limit[d] = true;
      }
    }
    state.setConfiguration(q);
  }
  if (opt.measure_penetration) result.max_penetration = measurePenetration(state, hand_scene);
  result.status = AutoGraspStatus::IterationLimit;
  result.reason = "no rest after " + std::to_string(opt.max_iterations) + " iterations";
  return result;
}

}  // namespace eigengrasp
