#include "eigengrasp/hand/self_collision.hpp"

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
  HandState origin(hand), open(hand);
  origin.setPosture(hand.postureFromAmplitudes(Eigen::VectorXd::Zero(hand.eigengrasps().dimension()).cwiseMax(hand.eigengrasps().amplitudeMin()).cwiseMin(hand.eigengrasps().amplitudeMax())));
  open.setPosture(hand.openPosture());
  SelfCollision sc;
  for (int a = 0; a < n; ++a) {
    if (!has(a)) continue;
    for (int b = a + 1; b < n; ++b) {
      if (!has(b) || up[static_cast<std::size_t>(a)] == b || up[static_cast<std::size_t>(b)] == a) continue;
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

}  // namespace eigengrasp
