#include <gtest/gtest.h>
#include <algorithm>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/hand/hand_scene.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {

struct HandBeforeObject {
  HandModel hand;
  std::shared_ptr<const Mesh> object;
  HandScene hs;
  HandState state;
  explicit HandBeforeObject(const std::string& hand_name, const std::string& object_name = "mug")
      : hand(HandModel::load(test::datasets() / "hands" / hand_name / "hand.yaml")),
        object(std::make_shared<const Mesh>(loadMesh(test::datasets() / "objects" / object_name / "mesh.obj").mesh)),
        hs(HandScene::build(hand, object, Transform::Identity(), false)),
        state(hand) {}

  // Approach along +y toward the object's centre, stopping `standoff` before its surface.
  void placeBefore(double standoff, double roll = 0.0) {
    const Vec3 z = Vec3::UnitY();
    const Vec3 c = object->centerOfMass();
    const RayHit hit = hs.scene.castRay({c - 1.0 * z, z, 0.0, 2.0}, hs.object);
    ASSERT_TRUE(hit.hit);
    Transform T_world_approach = frameFromZAxis(hit.point - standoff * z, z);
    T_world_approach.rotate(Eigen::AngleAxisd(roll, Vec3::UnitZ()));
    state.setPalmPose(T_world_approach * hand.T_palm_approach().inverse());
  }
};

}  // namespace

TEST(AutoGrasp, human_hand_closes_on_the_mug_without_penetrating_it) {
  HandBeforeObject s("human20");
  s.state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));  // an open hand
  s.placeBefore(0.01);
  AutoGraspOptions measured;
  measured.measure_penetration = true;
  const AutoGraspResult r = autoGrasp(s.state, s.hs, measured);
  ASSERT_EQ(r.status, AutoGraspStatus::Closed) << r.reason;
  EXPECT_GE(r.contacts.size(), 3u);
  AutoGraspOptions defaults;
  for (const auto& c : r.contacts) {
    EXPECT_LE(c.distance, defaults.contact_distance);
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-9);
  }
  EXPECT_GE(r.max_penetration, 0.0);
  EXPECT_LT(r.max_penetration, 1e-3);
  // After closing, no collision mesh of a link crosses the object's surface.
  s.hs.update(s.state);
  for (std::size_t l = 0; l < s.hs.link_bodies.size(); ++l) {
    if (s.hs.link_bodies[l] < 0) continue;
    const CollisionResult c = s.hs.scene.collide(s.hs.link_bodies[l], s.hs.object);
    EXPECT_LT(c.penetration_depth, 1e-3) << s.hand.tree().links()[l].name;
  }
  const Eigen::VectorXd q = s.state.configuration();
  EXPECT_TRUE((q.array() >= s.hand.tree().lowerLimits().array()).all());
  EXPECT_TRUE((q.array() <= s.hand.tree().upperLimits().array()).all());
}

TEST(AutoGrasp, is_deterministic) {
  HandBeforeObject a("human20"), b("human20");
  a.state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
  b.state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
  a.placeBefore(0.01);
  b.placeBefore(0.01);
  const AutoGraspResult ra = autoGrasp(a.state, a.hs);
  const AutoGraspResult rb = autoGrasp(b.state, b.hs);
  EXPECT_EQ(a.state.configuration(), b.state.configuration());
  EXPECT_EQ(ra.contacts.size(), rb.contacts.size());
}

TEST(AutoGrasp, far_from_the_object_every_closing_joint_reaches_its_limit) {
  HandBeforeObject s("human20");
  s.state.setPalmPose(makeTransform(Vec3(2.0, 2.0, 2.0), Mat3::Identity()));
  const AutoGraspResult r = autoGrasp(s.state, s.hs);
  ASSERT_EQ(r.status, AutoGraspStatus::Closed);
  EXPECT_TRUE(r.contacts.empty());
  const Eigen::VectorXd v = s.hand.treeClosingDirection();
  for (int d = 0; d < v.size(); ++d) {
    if (v[d] > 0) {
      EXPECT_DOUBLE_EQ(s.state.configuration()[d], s.hand.tree().upperLimits()[d]);
      EXPECT_TRUE(r.dof_at_limit[d]);
    }
  }
}

TEST(AutoGrasp, a_hand_inside_the_object_is_reported_not_closed) {
  // Put the palm's centre at the can's centre of mass: the palm is inside.
  HandBeforeObject can("human20", "soup_can");
  can.state.setPalmPose(makeTransform(can.object->centerOfMass() + Vec3(0.09, 0, 0), Mat3::Identity()));
  const AutoGraspResult r = autoGrasp(can.state, can.hs);
  EXPECT_EQ(r.status, AutoGraspStatus::StartsInCollision);
  EXPECT_NE(r.reason.find("penetrates"), std::string::npos) << r.reason;
}

TEST(AutoGrasp, runs_out_of_iterations_with_a_reason) {
  HandBeforeObject s("human20");
  s.state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
  s.placeBefore(0.03);
  AutoGraspOptions o;
  o.max_iterations = 1;
  const AutoGraspResult r = autoGrasp(s.state, s.hs, o);
  EXPECT_EQ(r.status, AutoGraspStatus::IterationLimit);
  EXPECT_FALSE(r.reason.empty());
  o.contact_distance = -1;
  EXPECT_THROW(autoGrasp(s.state, s.hs, o), Error);
}

TEST(AutoGrasp, every_shipped_hand_closes_on_the_soup_can) {
  // A pre-grasp per hand: fully open, approaching along +y; standoff and roll suit the hand's size
  // (the parallel jaw must open across the can, not along its axis).
  const struct {
    const char* hand;
    double standoff, roll;
  } cases[] = {{"human20", 0.01, 0.0}, {"monkey20", 0.02, 0.0}, {"shadow", 0.01, 0.0}, {"barrett", 0.02, 0.0},
               {"panda_gripper", 0.0, M_PI / 2}};
  for (const auto& c : cases) {
    HandBeforeObject s(c.hand, "soup_can");
    s.state.setPosture(s.hand.openPosture());
    s.placeBefore(c.standoff, c.roll);
    const AutoGraspResult r = autoGrasp(s.state, s.hs);
    EXPECT_EQ(r.status, AutoGraspStatus::Closed) << c.hand << ": " << r.reason;
    EXPECT_GE(r.contacts.size(), 1u) << c.hand;
  }
}

namespace {
// Smallest exact gap between any link's collision mesh and the object (negative: they collide).
bool anyLinkCollides(const HandBeforeObject& s) {
  for (std::size_t l = 0; l < s.hs.link_bodies.size(); ++l)
    if (s.hs.link_bodies[l] >= 0 &&
        s.hs.scene.collide(s.hs.link_bodies[l], s.state.T_world_link(static_cast<int>(l)), s.hs.object, false).colliding)
      return true;
  return false;
}
}  // namespace

TEST(ApproachToContact, moves_along_the_approach_until_a_link_touches_without_penetrating) {
  for (const char* hand : {"human20", "barrett", "panda_gripper"}) {
    HandBeforeObject s(hand, "soup_can");
    s.state.setPosture(s.hand.openPosture());
    double standoff = 0.0;  // the open fingers reach past the approach point: start where the hand is clear
    do s.placeBefore(standoff += 0.01);
    while (penetratingLink(s.state, s.hs) >= 0 && standoff < 0.3);
    const Transform T0 = s.state.T_world_palm();
    ASSERT_FALSE(anyLinkCollides(s)) << hand;
    const ApproachResult r = approachToContact(s.state, s.hs, 0.1);
    ASSERT_TRUE(r.touched) << hand;
    ASSERT_GE(r.link, 0);
    // Moved along +y (the approach) only, by less than the standoff plus the fingers' reach.
    const Vec3 moved = s.state.T_world_palm().translation() - T0.translation();
    EXPECT_NEAR(moved.norm(), r.distance, 1e-9) << hand;
    EXPECT_GT(moved.y(), 0.0) << hand;
    EXPECT_NEAR(moved.normalized().y(), 1.0, 1e-9) << hand;
    EXPECT_TRUE(s.state.T_world_palm().linear().isApprox(T0.linear(), 1e-12));
    EXPECT_FALSE(anyLinkCollides(s)) << hand;
    EXPECT_EQ(penetratingLink(s.state, s.hs), -1) << hand;
    // It stopped at the first touch, not before: a few millimetres more and the hand collides.
    s.state.setPalmPose(Transform(Eigen::Translation3d(0.006 * Vec3::UnitY())) * s.state.T_world_palm());
    EXPECT_TRUE(anyLinkCollides(s)) << hand;
  }
}

TEST(ApproachToContact, stops_at_its_distance_when_nothing_is_touched) {
  HandBeforeObject s("human20", "soup_can");
  s.state.setPosture(s.hand.openPosture());
  s.placeBefore(0.1);
  const Transform T0 = s.state.T_world_palm();
  const ApproachResult full = approachToContact(s.state, s.hs, 0.2);
  ASSERT_TRUE(full.touched);
  s.state.setPalmPose(T0);
  const ApproachResult r = approachToContact(s.state, s.hs, 0.5 * full.distance);
  EXPECT_FALSE(r.touched);
  EXPECT_EQ(r.link, -1);
  EXPECT_NEAR(r.distance, 0.5 * full.distance, 1e-12);
  EXPECT_THROW(approachToContact(s.state, s.hs, -1.0), Error);
}

TEST(PenetratingLink, agrees_with_exact_collision_along_an_approach) {
  // Slide the open hand through the can in 2 mm steps: the cheap certificate plus exact test must give
  // the same verdict as colliding every link exactly.
  HandBeforeObject s("human20", "soup_can");
  s.state.setPosture(s.hand.openPosture());
  s.placeBefore(0.05);
  const Transform T0 = s.state.T_world_palm();
  int colliding = 0;
  for (int k = 0; k < 60; ++k) {
    s.state.setPalmPose(Transform(Eigen::Translation3d(0.002 * k * Vec3::UnitY())) * T0);
    const bool exact = anyLinkCollides(s);
    colliding += exact;
    EXPECT_EQ(penetratingLink(s.state, s.hs) >= 0, exact) << "step " << k;
  }
  EXPECT_GT(colliding, 10);
  EXPECT_LT(colliding, 60);
}

TEST(CenterOnObject, a_parallel_jaw_slides_until_both_pads_touch_an_off_centre_box) {
  // The Panda gripper open, a 3 cm cube between its jaws 12 mm towards the left finger: closing stops at
  // the left pad (GraspIt!'s rule), the right one still 2 cm away; centring brings both onto the box.
  const HandModel hand = HandModel::load(test::datasets() / "hands/panda_gripper/hand.yaml");
  const Vec3 centre(0.0, 0.012, 0.1034);
  auto box = std::make_shared<const Mesh>(makeBox(Vec3(0.03, 0.03, 0.03)).transformed(Transform(Eigen::Translation3d(centre))));
  const HandScene hs = HandScene::build(hand, box, Transform::Identity(), false);
  HandState state(hand);
  state.setPosture(hand.openPosture());
  state.setPalmPose(Transform::Identity());
  const AutoGraspResult first = autoGrasp(state, hs);
  ASSERT_EQ(first.status, AutoGraspStatus::Closed) << first.reason;
  const int left = hand.tree().linkIndex("panda_leftfinger"), right = hand.tree().linkIndex("panda_rightfinger");
  auto touches = [](const AutoGraspResult& r, int link) {
    return std::any_of(r.contacts.begin(), r.contacts.end(), [&](const GraspContact& c) { return c.link == link; });
  };
  ASSERT_TRUE(touches(first, left));
  ASSERT_FALSE(touches(first, right));
  const AutoGraspResult centred = centerOnObject(state, hs, first);
  ASSERT_EQ(centred.status, AutoGraspStatus::Closed) << centred.reason;
  EXPECT_TRUE(touches(centred, left));
  EXPECT_TRUE(touches(centred, right));
  // The palm moved towards the box's side, along the jaw axis, by about the offset; the pads stand where
  // the box's faces are and carry their soft-contact γ.
  EXPECT_NEAR(state.T_world_palm().translation().y(), centre.y(), 0.003);
  EXPECT_NEAR(state.T_world_palm().translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(state.T_world_palm().translation().z(), 0.0, 1e-9);
  AutoGraspOptions defaults;
  for (const GraspContact& c : centred.contacts) {
    EXPECT_LE(c.distance, defaults.contact_distance);
    EXPECT_NEAR(std::abs(c.point.y() - centre.y()), 0.015, 1e-6);
    EXPECT_EQ(c.torsion, hand.linkTorsion(c.link));
    EXPECT_GT(c.torsion, 0.0);
  }
  EXPECT_LT(penetratingLink(state, hs), 0);
}

TEST(CenterOnObject, a_pads_skin_fixed_to_it_is_the_pad_soft_with_its_friction) {
  // Menagerie's Robotiq 2F-85 models each pad's silicone skin as a body of its own, fixed to the pad: it
  // is one rigid body with the pad (KinematicTree::fixedTo), drafted soft like the pad, and its contacts
  // carry the pad's μ, not the options' default.
  const HandModel hand = HandModel::load(test::datasets() / "hands/robotiq_2f85/hand.yaml");
  const KinematicTree& tree = hand.tree();
  const int pad = tree.linkIndex("left_pad"), skin = tree.linkIndex("left_silicone_pad"), driver = tree.linkIndex("left_driver");
  ASSERT_GE(pad, 0);
  ASSERT_GE(skin, 0);
  EXPECT_TRUE(tree.fixedTo(skin, pad));
  EXPECT_TRUE(tree.fixedTo(pad, pad));
  EXPECT_FALSE(tree.fixedTo(pad, skin));      // the pad does not hang from its skin
  EXPECT_FALSE(tree.fixedTo(pad, driver));    // revolute joints between them
  EXPECT_GT(hand.linkTorsion(skin), 0.0);
  // A 4 cm box between the open jaws, at the pads' midpoint: both fingers close onto it, every contact
  // on a pad or its skin, soft, with the pads' μ = 1 (AutoGraspOptions::friction is 0.5).
  ASSERT_EQ(hand.jawPairs().size(), 1u);
  const JawPair& jaw = hand.jawPairs()[0];
  Vec3 size;
  for (int k = 0; k < 3; ++k) size[k] = std::abs(jaw.axis[k]) > 0.9 ? 0.04 : 0.012;
  ASSERT_NEAR(size.maxCoeff(), 0.04, 1e-12);  // the jaw closes along one of the palm's axes
  auto box = std::make_shared<const Mesh>(makeBox(size).transformed(Transform(Eigen::Translation3d(jaw.center))));
  const HandScene hs = HandScene::build(hand, box, Transform::Identity(), false);
  HandState state(hand);
  state.setPosture(hand.openPosture());
  state.setPalmPose(Transform::Identity());
  const AutoGraspResult r = centerOnObject(state, hs, autoGrasp(state, hs));
  ASSERT_EQ(r.status, AutoGraspStatus::Closed) << r.reason;
  const int right = tree.linkIndex("right_pad");
  bool on_left = false, on_right = false;
  for (const GraspContact& c : r.contacts) {
    on_left |= tree.fixedTo(c.link, pad), on_right |= tree.fixedTo(c.link, right);
    EXPECT_TRUE(tree.fixedTo(c.link, pad) || tree.fixedTo(c.link, right)) << tree.links()[c.link].name;
    EXPECT_DOUBLE_EQ(c.mu, 1.0) << tree.links()[c.link].name;
    EXPECT_DOUBLE_EQ(c.torsion, 0.005) << tree.links()[c.link].name;
  }
  EXPECT_TRUE(on_left && on_right);
}

TEST(CenterOnObject, leaves_hands_with_fingers_of_their_own_as_they_are) {
  HandBeforeObject s("human20");
  s.state.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
  s.placeBefore(0.01);
  const AutoGraspResult r = autoGrasp(s.state, s.hs);
  ASSERT_EQ(r.status, AutoGraspStatus::Closed);
  const Transform T = s.state.T_world_palm();
  const Eigen::VectorXd q = s.state.configuration();
  const AutoGraspResult c = centerOnObject(s.state, s.hs, r);
  EXPECT_EQ(c.contacts.size(), r.contacts.size());
  EXPECT_TRUE(s.state.T_world_palm().isApprox(T));
  EXPECT_TRUE(s.state.configuration() == q);
}
