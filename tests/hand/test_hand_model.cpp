#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/hand/hand_state.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {

const char* kHands[] = {"human20", "monkey20", "shadow", "barrett", "panda_gripper", "allegro", "robotiq_2f85"};

fs::path handFile(const std::string& name) {
  return test::datasets() / "hands" / name / "hand.yaml";
}

// GraspIt!'s eigengrasp XML values, read as plain numbers: <DimVals d0="..." .../> per <EG>.
std::vector<std::vector<double>> graspitEigengrasps(const fs::path& path, int dims) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::vector<double>> out;
  const std::regex dimvals(R"(<DimVals([^/]*)/>)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dimvals); it != std::sregex_iterator(); ++it) {
    std::vector<double> v(dims, 0.0);
    const std::string attrs = (*it)[1];
    const std::regex kv(R"#(d(\d+)="\s*([-0-9.eE+]+)\s*")#");
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), kv); a != std::sregex_iterator(); ++a)
      v[std::stoi((*a)[1])] = std::stod((*a)[2]);
    out.push_back(v);
  }
  return out;  // the EGs, then the ORIGIN
}

std::string errorOf(const std::string& yaml, const std::string& name = "hand.yaml") {
  const auto dir = test::tempDir("hand_yaml");
  fs::copy_file(test::datasets() / "hands/human20/human20.urdf", dir / "human20.urdf",
                fs::copy_options::overwrite_existing);
  test::writeFile(dir / name, yaml);
  try {
    HandModel::load(dir / name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = R"(name: t
description: human20.urdf
palm_link: palm
approach: {origin: [0, 0, 0], direction: [0, -1, 0]}
posture_joints: [index_mcp, index_pip]
eigengrasps:
  origin: [0.1, 0.2]
  components:
    - {name: close, range: [-1, 1], values: [1, 1]}
closing: [1, 1]
)";

}  // namespace

TEST(HandModel, every_shipped_hand_loads_and_its_posture_round_trips) {
  for (const char* name : kHands) {
    const HandModel hand = HandModel::load(handFile(name));
    EXPECT_EQ(hand.name(), name);
    EXPECT_GE(hand.eigengrasps().dimension(), 1) << name;
    EXPECT_EQ(hand.eigengrasps().postureSize(), hand.postureSize()) << name;
    EXPECT_FALSE(hand.contacts().empty()) << name;
    for (const auto& vc : hand.contacts()) EXPECT_NEAR(vc.normal.norm(), 1.0, 1e-12) << name;
    // Inside the limits, posture → amplitudes → posture is the identity on the subspace.
    const Eigen::VectorXd a = 0.1 * (hand.eigengrasps().amplitudeMin() + hand.eigengrasps().amplitudeMax());
    const Eigen::VectorXd p = hand.eigengrasps().posture(a);
    EXPECT_LT((hand.eigengrasps().project(p) - a).norm(), 1e-9) << name;
    HandState state(hand);
    state.setAmplitudes(a);
    const Eigen::VectorXd q = state.configuration();
    EXPECT_TRUE((q.array() >= hand.tree().lowerLimits().array()).all()) << name;
    EXPECT_TRUE((q.array() <= hand.tree().upperLimits().array()).all()) << name;
  }
}

TEST(HandModel, human20_carries_graspit_eigengrasps) {
  EIGENGRASP_REQUIRE_SHARED("graspit/models/robots/HumanHand/eigen/human_eigen.xml");
  const HandModel hand = HandModel::load(handFile("human20"));
  const auto eg = graspitEigengrasps(test::sharedData() / "graspit/models/robots/HumanHand/eigen/human_eigen.xml", 20);
  ASSERT_EQ(eg.size(), 3u);
  ASSERT_EQ(hand.eigengrasps().dimension(), 2);
  for (int i = 0; i < 2; ++i) {
    const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(eg[i].data(), 20).normalized();  // GraspIt! normalises
    EXPECT_LT((hand.eigengrasps().basis().row(i).transpose() - e).norm(), 1e-6) << "EG" << i + 1;
  }
  EXPECT_LT((hand.eigengrasps().origin() - Eigen::Map<const Eigen::VectorXd>(eg[2].data(), 20)).norm(), 1e-6);
  EXPECT_EQ(hand.tree().numDofs(), 20);
}

TEST(HandModel, monkey20_carries_the_first_three_graspit_eigengrasps) {
  EIGENGRASP_REQUIRE_SHARED("graspit/models/robots/MonkeyHand/eigen/monkey_eigen.xml");
  const HandModel hand = HandModel::load(handFile("monkey20"));
  const auto eg =
      graspitEigengrasps(test::sharedData() / "graspit/models/robots/MonkeyHand/eigen/monkey_eigen.xml", 20);
  ASSERT_GE(eg.size(), 3u);
  ASSERT_EQ(hand.eigengrasps().dimension(), 3);
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(eg[i].data(), 20).normalized();
    EXPECT_LT((hand.eigengrasps().basis().row(i).transpose() - e).norm(), 1e-6) << "EG" << i + 1;
  }
}

TEST(HandModel, closing_flexes_the_fingers_towards_the_palm) {
  // Sanity of the generated kinematics: closing moves the human fingertips along the approach direction.
  const HandModel hand = HandModel::load(handFile("human20"));
  HandState state(hand);
  state.setPosture(Eigen::VectorXd::Zero(hand.postureSize()));
  const int tip = hand.tree().linkIndex("index3");
  const Vec3 open = state.T_world_link(tip).translation();
  state.setPosture(0.5 * hand.closingDirection());
  const Vec3 closed = state.T_world_link(tip).translation();
  const Vec3 approach = hand.T_palm_approach().linear().col(2);
  EXPECT_GT((closed - open).dot(approach), 0.01);
}

TEST(HandModel, every_finger_of_every_shipped_hand_curls_when_it_closes) {
  // The fault Allegro's first draft had: a thumb that closed by its base rotation alone and stayed
  // straight, in the air beside the fingers. Each finger (the DOFs that move a fingertip's contact, a
  // tip: a contact whose link has no contact-carrying link below it) with three or more DOFs closes
  // with at least two of them.
  for (const char* name : kHands) {
    const HandModel hand = HandModel::load(handFile(name));
    const KinematicTree& tree = hand.tree();
    const Eigen::VectorXd closing = hand.treeClosingDirection();
    for (const VirtualContact& c : hand.contacts()) {
      bool below = false;
      for (const VirtualContact& o : hand.contacts())
        for (int x = tree.parentLink(o.link); x >= 0 && !below; x = tree.parentLink(x)) below = x == c.link;
      if (below || c.link == hand.palmLink()) continue;
      const auto& dofs = tree.dofsMovingLink(c.link);
      const long closes = std::count_if(dofs.begin(), dofs.end(), [&](int k) { return std::abs(closing[k]) > 1e-9; });
      if (dofs.size() < 3) continue;
      EXPECT_GE(closes, 2) << name << ": the finger of " << tree.links()[static_cast<std::size_t>(c.link)].name
                           << " closes by " << closes << " of its " << dofs.size() << " DOFs";
    }
  }
}

TEST(HandModel, a_minimal_file_loads) {
  EXPECT_EQ(errorOf(kMinimal), "");
}

TEST(HandModel, eigengrasps_fitted_by_pca_load_from_their_own_file) {
  // Postures along a known direction over two joints; fit, save, and name the file in a hand.yaml.
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd X(50, 2);
  for (int i = 0; i < 50; ++i) {
    const double a = n(rng);
    X.row(i) << 0.5 + 0.3 * a + 0.001 * n(rng), 0.4 + 0.4 * a + 0.001 * n(rng);
  }
  const PcaFit fit = fitPca(X, 1);
  const auto dir = test::tempDir("pca_hand");
  fs::copy_file(test::datasets() / "hands/human20/human20.urdf", dir / "human20.urdf",
                fs::copy_options::overwrite_existing);
  saveEigengraspYaml(fit.subspace, {"index_mcp", "index_pip"}, dir / "eigen.yaml", fit.variance_explained, "test");
  std::string yaml = kMinimal;
  const auto at = yaml.find("eigengrasps:");
  yaml = yaml.substr(0, at) + "eigengrasps: eigen.yaml\nclosing: [1, 1]\n";
  test::writeFile(dir / "hand.yaml", yaml);
  const HandModel hand = HandModel::load(dir / "hand.yaml");
  ASSERT_EQ(hand.eigengrasps().dimension(), 1);
  EXPECT_LT((hand.eigengrasps().basis() - fit.subspace.basis()).norm(), 1e-9);
  EXPECT_LT((hand.eigengrasps().origin() - fit.subspace.origin()).norm(), 1e-9);
  EXPECT_NEAR(hand.eigengrasps().amplitudeMax()[0], fit.subspace.amplitudeMax()[0], 1e-9);
  EXPECT_GT(std::abs(hand.eigengrasps().basis()(0, 1) / hand.eigengrasps().basis()(0, 0)), 1.2);  // 0.4/0.3
}

TEST(HandModel, bad_files_get_one_line_naming_file_and_problem) {
  struct Case {
    std::string yaml, expect;
  };
  const std::string m = kMinimal;
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = m;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<Case> cases = {
      {"name: [unclosed", "malformed YAML"},
      {replace("description: human20.urdf", "description: nosuch.urdf"), "nosuch.urdf"},
      {replace("palm_link: palm", "palm_link: wrist"), "unknown link 'wrist'"},
      {replace("[index_mcp, index_pip]", "[index_mcp, elbow]"), "'elbow'"},
      {replace("values: [1, 1]", "values: [1, 1, 1]"), "has 3 values, the hand has 2 posture joints"},
      {replace("values: [1, 1]", "values: {index_mcp: 1, knee: 2}"), "unknown joint 'knee'"},
      {replace("origin: [0.1, 0.2]", "origin: [0.1, .nan]"), "not finite"},
      {replace("range: [-1, 1]", "range: [1, -1]"), "min > max"},
      {replace("closing: [1, 1]", "closing: [0, 0]"), "closing"},
      {replace("closing: [1, 1]\n", ""), "closing: missing"},
      {m + "virtual_contacts:\n  - {link: nose, position: [0, 0, 0], normal: [0, 1, 0]}\n", "unknown link 'nose'"},
      {m + "virtual_contacts:\n  - {link: palm, position: [0, 0], normal: [0, 1, 0]}\n", "expected [x, y, z]"},
      {m + "virtual_contacts:\n  - {link: palm, position: [0, 0, 0], normal: [0, 1, 0], edges: 2}\n", "edges"},
      {m + "soft_contacts: 0.005\n", "soft_contacts: expected a map"},
      {m + "soft_contacts: {links: [palm]}\n", "torsional_friction: missing"},
      {m + "soft_contacts: {torsional_friction: -0.001}\n", "torsional_friction: expected a length"},
      {m + "soft_contacts: {torsional_friction: 0.005, links: [nose]}\n", "unknown link 'nose'"},
      {m + "soft_contacts: {torsional_friction: 0.005, radius: 1}\n", "radius"},
  };
  for (const auto& c : cases) {
    const std::string what = errorOf(c.yaml);
    EXPECT_NE(what.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << what;
    EXPECT_NE(what.find("hand.yaml"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_THROW(HandModel::load("/nonexistent/hand.yaml"), Error);
}

TEST(HandModel, virtual_contacts_carry_their_cone_edges_and_unit_ranges_stay_as_written) {
  const auto dir = test::tempDir("hand_edges");
  fs::copy_file(test::datasets() / "hands/human20/human20.urdf", dir / "human20.urdf",
                fs::copy_options::overwrite_existing);
  std::string yaml = kMinimal;
  yaml.replace(yaml.find("  origin: [0.1, 0.2]"), 0, "  normalize: true\n");
  yaml.replace(yaml.find("values: [1, 1]"), 14, "values: [3, 4]");
  yaml +=
      "virtual_contacts:\n  - {link: palm, position: [0, 0, 0], normal: [0, 1, 0], edges: 20}\n  - {link: palm, "
      "position: [0, 0, 0], normal: [0, 1, 0]}\n";
  test::writeFile(dir / "hand.yaml", yaml);
  const HandModel hand = HandModel::load(dir / "hand.yaml");
  ASSERT_EQ(hand.contacts().size(), 2u);
  EXPECT_EQ(hand.contacts()[0].cone_edges, 20);
  EXPECT_EQ(hand.contacts()[1].cone_edges, 8);  // GraspIt!'s PointContact
  EXPECT_NEAR(hand.eigengrasps().basis().row(0).norm(), 1.0, 1e-12);
  EXPECT_EQ(hand.eigengrasps().amplitudeMax()[0], 1.0);  // ±1 on the unit vector (0.6, 0.8), not ±5
}

TEST(HandModel, nan_amplitudes_and_wrong_sizes_are_rejected) {
  const HandModel hand = HandModel::load(handFile("human20"));
  HandState state(hand);
  EXPECT_THROW(state.setAmplitudes(Eigen::Vector2d(std::nan(""), 0.0)), Error);
  EXPECT_THROW(state.setAmplitudes(Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(state.setPosture(Eigen::VectorXd::Zero(3)), Error);
}

TEST(LinkGeometry, every_surface_point_lies_within_the_cover_radius_of_a_sample) {
  // Random points on every link's collision surface (area-weighted triangles, uniform barycentrics): each
  // must be within cover_radius of a sample, the bound the legality and closing tests rely on.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* name : {"human20", "monkey20", "shadow", "barrett", "panda_gripper", "allegro"}) {
    const HandModel hand = HandModel::load(handFile(name));
    for (std::size_t l = 0; l < hand.linkGeometry().size(); ++l) {
      const LinkGeometry& g = hand.linkGeometry()[l];
      if (!g.collision) continue;
      ASSERT_FALSE(g.samples.empty());
      EXPECT_LE(g.samples.size(), 160u);
      EXPECT_EQ(g.cluster_begin.back(), static_cast<int>(g.samples.size()));
      const auto& v = g.collision->vertices();
      const auto& f = g.collision->faces();
      double worst = 0.0;
      for (int k = 0; k < 300; ++k) {
        const auto& t = f[static_cast<std::size_t>(u(rng) * static_cast<double>(f.size())) % f.size()];
        double a = u(rng), b = u(rng);
        if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
        const Vec3 p = v[t[0]] + a * (v[t[1]] - v[t[0]]) + b * (v[t[2]] - v[t[0]]);
        double nearest = 1e9;
        for (const auto& s : g.samples) nearest = std::min(nearest, (p - s).norm());
        worst = std::max(worst, nearest);
      }
      EXPECT_LE(worst, g.cover_radius) << name << " link " << hand.tree().links()[l].name;
      // The samples are spread over the surface: far tighter than the link's own size.
      EXPECT_LT(g.cover_radius, 0.5 * g.sphere_radius + 0.01) << name << " link " << hand.tree().links()[l].name;
    }
  }
}

TEST(HandModel, soft_contacts_are_selected_per_hand_or_per_link) {
  const auto dir = test::tempDir("hand_soft");
  fs::copy_file(test::datasets() / "hands/human20/human20.urdf", dir / "human20.urdf",
                fs::copy_options::overwrite_existing);
  const std::string contacts =
      "virtual_contacts:\n  - {link: index3, position: [0, 0, 0], normal: [0, 1, 0]}\n  - {link: palm, position: [0, "
      "0, 0], normal: [0, 1, 0]}\n";
  test::writeFile(dir / "point.yaml", std::string(kMinimal) + contacts);
  const HandModel point = HandModel::load(dir / "point.yaml");
  EXPECT_FALSE(point.hasSoftContacts());
  for (const auto& vc : point.contacts()) EXPECT_EQ(vc.torsion, 0.0);
  // Per link: only the listed link is soft, and its virtual contacts carry its γ.
  test::writeFile(dir / "link.yaml",
                  std::string(kMinimal) + contacts + "soft_contacts: {torsional_friction: 0.004, links: [index3]}\n");
  const HandModel link = HandModel::load(dir / "link.yaml");
  EXPECT_TRUE(link.hasSoftContacts());
  const int distal = link.tree().linkIndex("index3"), palm = link.tree().linkIndex("palm");
  EXPECT_EQ(link.linkTorsion(distal), 0.004);
  EXPECT_EQ(link.linkTorsion(palm), 0.0);
  EXPECT_EQ(link.contacts()[0].torsion, 0.004);
  EXPECT_EQ(link.contacts()[1].torsion, 0.0);
  EXPECT_EQ(link.linkTorsion(-1), 0.0);
  // Per hand: every link.
  test::writeFile(dir / "hand.yaml", std::string(kMinimal) + contacts + "soft_contacts: {torsional_friction: 0.002}\n");
  const HandModel all = HandModel::load(dir / "hand.yaml");
  for (std::size_t l = 0; l < all.tree().links().size(); ++l) EXPECT_EQ(all.linkTorsion(static_cast<int>(l)), 0.002);
  // The shipped parallel jaw presses soft pads.
  const HandModel panda = HandModel::load(handFile("panda_gripper"));
  EXPECT_GT(panda.linkTorsion(panda.tree().linkIndex("panda_leftfinger")), 0.0);
  EXPECT_GT(panda.linkTorsion(panda.tree().linkIndex("panda_rightfinger")), 0.0);
  EXPECT_EQ(panda.linkTorsion(panda.palmLink()), 0.0);
}
