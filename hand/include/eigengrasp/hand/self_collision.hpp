#pragma once
/// \file self_collision.hpp
/// Hand self-collision: which pairs of links are tested, and the test. Closing the fingers stops each link
/// at the object, not at the other fingers, so a thumb can close through an index finger; a grasp whose
/// links interpenetrate is not a grasp.
///
/// The pairs follow MoveIt's setup-assistant rules: a pair is not tested when the links are adjacent (one
/// is the other's nearest ancestor with geometry), one link apart (at a knuckle the short link between
/// two phalanges, or between the palm and a proximal phalanx, lets their meshes overlap as the joints
/// flex), or when they already collide in the hand's reference postures (the eigengrasp origin and the
/// open posture), since such meshes overlap by design.
#include <utility>
#include <vector>

#include "eigengrasp/hand/hand_scene.hpp"

namespace eigengrasp {

/// Immutable once built; share it between threads (each passes its own HandState).
class SelfCollision {
public:
  /// \param scene a HandScene of `hand` whose link bodies are at their stored poses (HandScene::build;
  ///        the planners never move them). The pairs are found with it.
  static SelfCollision build(const HandModel& hand, const HandScene& scene);

  /// The first tested pair of links whose collision meshes cross at `state`, or {−1, −1}. Exact
  /// (Scene::collide), after a bounding-sphere test.
  std::pair<int, int> firstCollision(const HandState& state, const HandScene& scene) const;
  bool collides(const HandState& state, const HandScene& scene) const { return firstCollision(state, scene).first >= 0; }

  /// Closing stops at the hand itself: while a tested pair collides, the DOFs that move one link of it
  /// and not the other go back along the closing motion towards `q_from` (the pre-grasp) until the pair
  /// is just free (bisection, 0.1 % of the motion), at most `max_pairs` times. `opened` gets the links
  /// that moved (their object contacts are stale). Returns whether the hand ends free.
  bool openApart(HandState& state, const Eigen::VectorXd& q_from, const HandScene& scene, std::vector<int>* opened = nullptr,
                 int max_pairs = 6) const;

  /// The link pairs tested (link indices, first < second).
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  /// Pairs left out because they collide in a reference posture.
  int defaultCollisions() const { return default_collisions_; }

private:
  std::vector<std::pair<int, int>> pairs_;
  int default_collisions_ = 0;
};

}  // namespace eigengrasp
