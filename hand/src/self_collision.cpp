#include "eigengrasp/hand/self_collision.hpp"

#include <algorithm>

namespace eigengrasp {

namespace {

bool pairCollides(const HandModel& hand, const HandScene& scene, const HandState& state, int a, int b) {
  const LinkGeometry& ga = hand.linkGeometry()[static_cast<std::size_t>(a)];
  const LinkGeometry& gb = hand.linkGeometry()[static_cast<std::size_t>(b)];
  const Transform& Ta = state.T_world_link(a);
  const Transform& Tb = state.T_world_link(b);
  if ((Ta * ga.sphere_center - Tb * gb.sphere_center).norm() > ga.sphere_radius + gb.sphere_radius) return false;
  // Both bodies sit at the identity in `scene`: put a in b's frame.
  const Transform T_b_a = Tb.inverse(Eigen::Isometry) * Ta;
  return scene.scene.collide(scene.link_bodies[static_cast<std::size_t>(a)], T_b_a, scene.link_bodies[static_cast<std::size_t>(b)], false).colliding;
}

}  // namespace

SelfCollision SelfCollision::build(const HandModel& hand, const HandScene& scene) {
  const KinematicTree& tree = hand.tree();
  const auto& links = tree.links();
  const int n = static_cast<int>(links.size());
  auto has = [&](int l) {
    return l >= 0 && l < static_cast<int>(scene.link_bodies.size()) && scene.link_bodies[static_cast<std::size_t>(l)] >= 0 &&
           hand.linkGeometry()[static_cast<std::size_t>(l)].collision;
  };
  // Nearest ancestor with geometry.
  std::vector<int> up(static_cast<std::size_t>(n), -1);
  for (int l = 0; l < n; ++l) {
    int p = l;
    for (int guard = 0; guard < n; ++guard) {
      const int j = links[static_cast<std::size_t>(p)].parent_joint;
      if (j < 0) { p = -1; break; }
      p = tree.joints()[static_cast<std::size_t>(j)].parent_link;
      if (has(p)) break;
    }
    up[static_cast<std::size_t>(l)] = has(p) ? p : -1;
  }
  // Adjacent (b is a's nearest ancestor with geometry) or one link apart (its grandparent): at a knuckle
  // the short link between two phalanges lets their meshes overlap by design.
  auto near = [&](int a, int b) {
    const int p = up[static_cast<std::size_t>(a)];
    return p == b || (p >= 0 && up[static_cast<std::size_t>(p)] == b);
  };
  HandState origin(hand), open(hand);
  origin.setPosture(hand.postureFromAmplitudes(Eigen::VectorXd::Zero(hand.eigengrasps().dimension()).cwiseMax(hand.eigengrasps().amplitudeMin()).cwiseMin(hand.eigengrasps().amplitudeMax())));
  open.setPosture(hand.openPosture());
  SelfCollision sc;
  for (int a = 0; a < n; ++a) {
    if (!has(a)) continue;
    for (int b = a + 1; b < n; ++b) {
      if (!has(b) || near(a, b) || near(b, a)) continue;
      if (pairCollides(hand, scene, origin, a, b) || pairCollides(hand, scene, open, a, b)) {
        ++sc.default_collisions_;
        continue;
      }
      sc.pairs_.emplace_back(a, b);
    }
  }
  return sc;
}

std::pair<int, int> SelfCollision::firstCollision(const HandState& state, const HandScene& scene) const {
  for (const auto& [a, b] : pairs_)
    if (pairCollides(state.model(), scene, state, a, b)) return {a, b};
  return {-1, -1};
}

bool SelfCollision::openApart(HandState& state, const Eigen::VectorXd& q_from, const HandScene& scene, std::vector<int>* opened,
                              int max_pairs) const {
  const KinematicTree& tree = state.model().tree();
  for (int round = 0; round < max_pairs; ++round) {
    const auto [a, b] = firstCollision(state, scene);
    if (a < 0) return true;
    // The DOFs that move one link of the pair and not the other: open those (the finger that closed
    // into the other, or into the palm). Of two fingers, the one with fewer object contacts is opened.
    auto exclusive = [&](int x, int y) {
      std::vector<int> d;
      const auto& dx = tree.dofsMovingLink(x);
      const auto& dy = tree.dofsMovingLink(y);
      std::set_difference(dx.begin(), dx.end(), dy.begin(), dy.end(), std::back_inserter(d));
      d.erase(std::remove_if(d.begin(), d.end(), [&](int k) { return state.configuration()[k] == q_from[k]; }), d.end());
      return d;
    };
    const std::vector<int> da = exclusive(a, b), db = exclusive(b, a);
    const std::vector<int>& dofs = da.empty() ? db : db.empty() ? da : (da.size() >= db.size() ? da : db);
    if (dofs.empty()) return false;  // nothing closed between them: they collide by design here
    const Eigen::VectorXd q_closed = state.configuration();
    auto at = [&](double t) {
      Eigen::VectorXd q = q_closed;
      for (int k : dofs) q[k] = q_from[k] + t * (q_closed[k] - q_from[k]);
      state.setConfiguration(q);
    };
    double lo = 0.0, hi = 1.0;  // free at lo (the pre-grasp), colliding at hi
    at(0.0);
    if (pairCollides(state.model(), scene, state, a, b)) {
      at(1.0);
      return false;
    }
    for (int it = 0; it < 10; ++it) {  // to 0.1 % of the closing motion
      const double mid = 0.5 * (lo + hi);
      at(mid);
      (pairCollides(state.model(), scene, state, a, b) ? hi : lo) = mid;
    }
    at(lo);
    if (opened)
      for (int l = 0; l < static_cast<int>(tree.links().size()); ++l) {
        const auto& dl = tree.dofsMovingLink(l);
        if (std::any_of(dofs.begin(), dofs.end(), [&](int k) { return std::binary_search(dl.begin(), dl.end(), k); }) &&
            std::find(opened->begin(), opened->end(), l) == opened->end())
          opened->push_back(l);
      }
  }
  return !collides(state, scene);
}

}  // namespace eigengrasp
