#include <gtest/gtest.h>

#include "eigengrasp/hand/hand_scene.hpp"
#include "eigengrasp/hand/self_collision.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {

HandModel load(const std::string& name) { return HandModel::load(test::datasets() / "hands" / name / "hand.yaml"); }

// Every closing joint at the limit it closes towards: fingers wrapped as far as they go.
Eigen::VectorXd closedToTheLimits(const HandModel& hand) {
  Eigen::VectorXd p = hand.openPosture();
  for (int i = 0; i < hand.postureSize(); ++i) {
    const int dof = hand.postureDofs()[static_cast<std::size_t>(i)];
    const double c = hand.closingDirection()[i];
    if (c > 0) p[i] = hand.tree().upperLimits()[dof];
    if (c < 0) p[i] = hand.tree().lowerLimits()[dof];
  }
  return p;
}

// An independent test of two links' meshes crossing: some edge of one crosses the other's surface
// (rays in a scene of its own, not Scene::collide).
bool edgesCross(const HandModel& hand, const HandState& s, int a, int b) {
  Scene scene;
  const int body = scene.addBody(hand.linkGeometry()[static_cast<std::size_t>(b)].collision, s.T_world_link(b));
  scene.commit();
  const Mesh& m = *hand.linkGeometry()[static_cast<std::size_t>(a)].collision;
  const Transform& Ta = s.T_world_link(a);
  for (const auto& f : m.faces())
    for (int k = 0; k < 3; ++k)
      if (scene.segmentHits(Ta * m.vertices()[static_cast<std::size_t>(f[k])], Ta * m.vertices()[static_cast<std::size_t>(f[(k + 1) % 3])], body)) return true;
  return false;
}

}  // namespace

TEST(SelfCollision, reference_postures_are_free_and_adjacent_links_are_not_tested) {
  for (const char* name : {"human20", "shadow", "barrett", "monkey20", "panda_gripper", "allegro"}) {
    const HandModel hand = load(name);
    const HandScene hs = HandScene::build(hand, nullptr, Transform::Identity(), false);
    const SelfCollision sc = SelfCollision::build(hand, hs);
    HandState open(hand);
    open.setPosture(hand.openPosture());
    EXPECT_FALSE(sc.collides(open, hs)) << name;
    for (const auto& [a, b] : sc.pairs()) {
      EXPECT_LT(a, b);
      const int ja = hand.tree().links()[static_cast<std::size_t>(b)].parent_joint;
      if (ja >= 0) {
        EXPECT_NE(hand.tree().joints()[static_cast<std::size_t>(ja)].parent_link, a) << name << ": a parent and its child are tested";
      }
    }
    if (std::string(name) != "panda_gripper") {
      EXPECT_GT(sc.pairs().size(), 3u) << name;
    }
  }
}

TEST(SelfCollision, fingers_closed_to_their_limits_cross_and_an_independent_test_agrees) {
  int found = 0;
  for (const char* name : {"human20", "shadow", "barrett"}) {
    const HandModel hand = load(name);
    const HandScene hs = HandScene::build(hand, nullptr, Transform::Identity(), false);
    const SelfCollision sc = SelfCollision::build(hand, hs);
    HandState s(hand);
    s.setPosture(closedToTheLimits(hand));
    const auto [a, b] = sc.firstCollision(s, hs);
    if (a < 0) continue;
    ++found;
    EXPECT_TRUE(edgesCross(hand, s, a, b) || edgesCross(hand, s, b, a))
        << name << ": " << hand.tree().links()[static_cast<std::size_t>(a)].name << " and " << hand.tree().links()[static_cast<std::size_t>(b)].name;
  }
  EXPECT_GE(found, 1) << "no hand self-collides with every finger at its limit: the test checks nothing";
}

TEST(SelfCollision, fingers_that_closed_into_each_other_open_back_until_free) {
  // From every finger at its closing limit, openApart moves only closing DOFs, only back towards the
  // open posture, and ends with no tested pair colliding.
  int resolved = 0;
  for (const char* name : {"human20", "shadow", "barrett"}) {
    const HandModel hand = load(name);
    const HandScene hs = HandScene::build(hand, nullptr, Transform::Identity(), false);
    const SelfCollision sc = SelfCollision::build(hand, hs);
    HandState s(hand);
    s.setPosture(hand.openPosture());
    const Eigen::VectorXd q_open = s.configuration();
    s.setPosture(closedToTheLimits(hand));
    if (!sc.collides(s, hs)) continue;
    const Eigen::VectorXd q_closed = s.configuration();
    std::vector<int> opened;
    ASSERT_TRUE(sc.openApart(s, q_open, hs, &opened, 32)) << name;
    EXPECT_FALSE(sc.collides(s, hs)) << name;
    EXPECT_FALSE(opened.empty()) << name;
    for (Eigen::Index k = 0; k < q_closed.size(); ++k) {
      const double lo = std::min(q_open[k], q_closed[k]), hi = std::max(q_open[k], q_closed[k]);
      EXPECT_GE(s.configuration()[k], lo - 1e-12) << name << " dof " << k;
      EXPECT_LE(s.configuration()[k], hi + 1e-12) << name << " dof " << k;
    }
    ++resolved;
  }
  EXPECT_GE(resolved, 1);
}
