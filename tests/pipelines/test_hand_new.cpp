// `eigengrasp hand new` as a library: a hand.yaml drafted from a robot description alone must load, find
// the palm, the fingers and a jaw where they are, and plan form-closure grasps without hand edits.
#include <gtest/gtest.h>

#include <algorithm>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/hand_model.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "eigengrasp/pipelines/hand_new.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {

// Plans on each object with a step limit; how many got a form-closure grasp.
int plansOn(const HandModel& hand, const std::vector<fs::path>& objects) {
  int found = 0;
  for (const fs::path& o : objects) {
    PlannerOptions po;
    po.max_grasps = 1;
    const GraspPlanner planner(hand, std::make_shared<const Mesh>(loadMesh(o).mesh), po);
    const PlanResult r = planner.plan({}, TerminationCondition::stepLimit(40000) || TerminationCondition::solutions(1));
    found += r.status == PlanStatus::Found;
  }
  return found;
}

}  // namespace

TEST(HandNew, the_human_hand_and_the_barrett_from_their_urdf_alone_load_and_plan) {
  for (const char* urdf : {"human20/human20.urdf", "barrett/bh282.urdf"}) {
    const fs::path dir = test::tempDir("hand_new");
    NewHandOptions o;
    o.render = false;
    const NewHandReport r = newHand(test::datasets() / "hands" / urdf, dir, o);
    EXPECT_TRUE(r.plans()) << urdf;
    ASSERT_EQ(r.checks.size(), 2u);
    const HandModel hand = HandModel::load(r.yaml);
    EXPECT_FALSE(r.draft.parallel_jaw);
    EXPECT_GE(r.draft.fingers.size(), 3u) << urdf;
    EXPECT_EQ(static_cast<int>(hand.contacts().size()), r.draft.contacts);
    EXPECT_FALSE(r.draft.flexion.empty());
    EXPECT_GT(hand.closingDirection().cwiseAbs().sum(), 0.0);
    // Closing moves every fingertip towards the palm's front (the approach side), not away from it.
    HandState state(hand);
    const Eigen::VectorXd origin = hand.eigengrasps().origin();
    state.setPosture(origin);
    const Vec3 front = state.T_world_palm().linear() * hand.T_palm_approach().linear().col(2);
    std::vector<Vec3> before;
    for (const DraftFinger& f : r.draft.fingers)
      before.push_back(state.T_world_link(hand.tree().linkIndex(f.distal)).translation());
    state.setPosture(origin + 0.2 * hand.closingDirection());
    for (std::size_t i = 0; i < r.draft.fingers.size(); ++i) {
      const Vec3 moved = state.T_world_link(hand.tree().linkIndex(r.draft.fingers[i].distal)).translation() - before[i];
      EXPECT_GT(moved.dot(front), 0.0) << urdf << ": " << r.draft.fingers[i].distal;
    }
  }
  // The human hand's palm is found as its own file names it.
  const NewHandReport h =
      newHand(test::datasets() / "hands/human20/human20.urdf", test::tempDir("hand_new_h"), {{}, {}, 100, false});
  EXPECT_EQ(h.draft.palm, "palm");
  EXPECT_EQ(h.draft.fingers.size(), 5u);
  EXPECT_EQ(h.draft.posture_joints.size(), 20u);
}

TEST(HandNew, the_panda_gripper_is_drafted_as_a_parallel_jaw_with_soft_pads_that_pinches) {
  const fs::path dir = test::tempDir("hand_new_jaw");
  NewHandOptions o;
  o.render = false;
  const NewHandReport r = newHand(test::datasets() / "hands/panda_gripper/panda_gripper.urdf", dir, o);
  EXPECT_TRUE(r.draft.parallel_jaw);
  EXPECT_EQ(r.draft.palm, "panda_hand");
  const HandModel hand = HandModel::load(r.yaml);
  ASSERT_EQ(hand.jawPairs().size(), 1u);  // the drafted pads face each other
  EXPECT_TRUE(hand.hasSoftContacts());
  EXPECT_GT(hand.T_palm_approach().linear().col(2).z(), 0.95);  // it approaches along its fingers (+z)
  EXPECT_TRUE(r.plans());
}

TEST(HandNew, a_jaws_pads_are_soft_with_the_skins_fixed_to_them) {
  // Menagerie's 2F-85 (shipped): its silicone skins are bodies fixed to the pads, and are drafted soft.
  NewHandOptions o;
  o.render = false;
  o.check_objects.clear();
  const NewHandReport r = newHand(test::datasets() / "hands/robotiq_2f85/2f85.xml", test::tempDir("hand_new_2f85"), o);
  ASSERT_TRUE(r.draft.parallel_jaw);
  const HandModel hand = HandModel::load(r.yaml);
  for (const char* link : {"left_pad", "left_silicone_pad", "right_pad", "right_silicone_pad"})
    EXPECT_GT(hand.linkTorsion(hand.tree().linkIndex(link)), 0.0) << link;
  EXPECT_EQ(hand.linkTorsion(hand.tree().linkIndex("left_spring_link")), 0.0);
}

TEST(HandNew, bad_descriptions_are_refused_with_the_file_named) {
  const fs::path dir = test::tempDir("hand_new_bad");
  EXPECT_THROW(newHand(dir / "nosuch.urdf", dir), Error);
  test::writeFile(dir / "one.urdf", R"(<robot name="one"><link name="base"/></robot>)");
  try {
    newHand(dir / "one.urdf", dir / "out");
    FAIL() << "a robot without fingers drafted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("one.urdf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fingertip"), std::string::npos) << e.what();
  }
  NewHandOptions o;
  o.draft.palm = "wrist";
  EXPECT_THROW(newHand(test::datasets() / "hands/human20/human20.urdf", dir / "out2", o), Error);
}

TEST(HandNew, menageries_shadow_and_allegro_without_hand_edits_grasp_five_ycb_objects) {
  EIGENGRASP_REQUIRE_SHARED("mujoco_menagerie/wonik_allegro/right_hand.xml");
  EIGENGRASP_REQUIRE_SHARED("ycb-elpis/ycb/003_cracker_box/google_16k/textured.obj");
  std::vector<fs::path> ycb;
  for (const char* o : {"003_cracker_box", "005_tomato_soup_can", "006_mustard_bottle", "013_apple", "025_mug"})
    ycb.push_back(test::sharedData() / "ycb-elpis/ycb" / o / "google_16k/textured.obj");
  for (const char* model :
       {"mujoco_menagerie/shadow_hand/right_hand.xml", "mujoco_menagerie/wonik_allegro/right_hand.xml"}) {
    NewHandOptions o;
    o.render = false;
    o.check_objects.clear();
    const NewHandReport r = newHand(test::sharedData() / model, test::tempDir("hand_new_menagerie"), o);
    const HandModel hand = HandModel::load(r.yaml);
    EXPECT_EQ(plansOn(hand, ycb), 5) << model;
    // Allegro's thumb, mounted with its flexion axes along the palm's normal, is read swung into
    // opposition: its distal joints flex, and its closing curls it (not the base rotation alone).
    if (std::string(model).find("allegro") != std::string::npos) {
      int opposing = 0;
      for (const DraftFinger& f : r.draft.fingers) opposing += f.opposing;
      EXPECT_EQ(opposing, 1);
      for (const char* j : {"thj0", "thj2", "thj3"})
        EXPECT_NE(std::find(r.draft.flexion.begin(), r.draft.flexion.end(), j), r.draft.flexion.end()) << j;
    } else {
      for (const DraftFinger& f : r.draft.fingers) EXPECT_FALSE(f.opposing) << model << ": " << f.distal;
    }
  }
}
