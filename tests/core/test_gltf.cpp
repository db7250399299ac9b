#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eigengrasp/core/gltf.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/error.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

namespace {
std::vector<std::uint8_t> unbase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) bits -= 8, out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
  }
  return out;
}
}  // namespace

TEST(Gltf, a_scene_round_trips_its_bodies_poses_and_vertices) {
  Scene scene;
  const Mesh box = makeBox(Vec3(0.1, 0.2, 0.3));
  const Transform T = makeTransform(Vec3(0.5, -0.25, 0.125), Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix());
  scene.setColor(scene.addBody(std::make_shared<const Mesh>(box), T, "box \"one\""), Vec3(0.2, 0.4, 0.6));
  scene.addBody(std::make_shared<const Mesh>(makeSphere(0.05)), Transform::Identity(), "ball");
  const auto path = test::tempDir("gltf") / "s.gltf";
  saveGltf(scene, path);
  std::ifstream f(path);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["asset"]["version"], "2.0");
  // The root turns z up into glTF's y up; the bodies hang below it.
  ASSERT_EQ(j["nodes"].size(), 3u);
  EXPECT_EQ(j["scenes"][0]["nodes"], nlohmann::json::array({0}));
  EXPECT_EQ(j["nodes"][0]["name"], "z_up_to_y_up");
  EXPECT_EQ(j["nodes"][0]["children"], nlohmann::json::array({1, 2}));
  const Eigen::Quaterniond up(j["nodes"][0]["rotation"][3].get<double>(), j["nodes"][0]["rotation"][0].get<double>(), j["nodes"][0]["rotation"][1].get<double>(),
                              j["nodes"][0]["rotation"][2].get<double>());
  EXPECT_NEAR((up * Vec3::UnitZ() - Vec3::UnitY()).norm(), 0.0, 1e-12);  // our z is glTF's y
  EXPECT_EQ(j["nodes"][1]["name"], "box \"one\"");
  // The node's column-major matrix is the body's pose.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(j["nodes"][1]["matrix"][4 * c + r].get<double>(), T.matrix()(r, c), 1e-12);
  // The buffer decodes to its declared length, and the first mesh's positions are the box's vertices.
  const std::string uri = j["buffers"][0]["uri"];
  const auto bytes = unbase64(uri.substr(uri.find(',') + 1));
  ASSERT_EQ(bytes.size(), j["buffers"][0]["byteLength"].get<std::size_t>());
  const auto& acc = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(acc["count"].get<std::size_t>(), box.vertices().size());
  const auto& bv = j["bufferViews"][acc["bufferView"].get<int>()];
  const std::size_t off = bv["byteOffset"];
  for (std::size_t i = 0; i < box.vertices().size(); ++i)
    for (int k = 0; k < 3; ++k) {
      float v;
      std::memcpy(&v, bytes.data() + off + (3 * i + static_cast<std::size_t>(k)) * 4, 4);
      EXPECT_NEAR(v, box.vertices()[i][k], 1e-7);
    }
  EXPECT_NEAR(acc["max"][1].get<double>(), 0.1, 1e-7);
  const auto& idx = j["accessors"][j["meshes"][0]["primitives"][0]["indices"].get<int>()];
  EXPECT_EQ(idx["count"].get<std::size_t>(), 3 * box.faces().size());
  EXPECT_NEAR(j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][2].get<double>(), 0.6, 1e-12);
  EXPECT_THROW(saveGltf(scene, "/no/such/dir/s.gltf"), Error);
}

TEST(Gltf, nodes_nest_animations_key_their_poses_and_every_normal_is_a_unit_vector) {
  // A mesh with a vertex no face uses (its area-weighted normal is zero): written with a unit normal.
  auto lonely = std::make_shared<const Mesh>(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}}, std::vector<std::array<int, 3>>{{0, 1, 2}});
  GltfDocument doc;
  doc.nodes.push_back({"base", -1, Transform::Identity(), nullptr, {}});
  doc.nodes.push_back({"link", 0, makeTransform(Vec3(0, 0, 0.3), Mat3::Identity()), lonely, {0.2, 0.3, 0.4}});
  GltfAnimation a{"reach", {0.0, 0.5, 1.0}, {}};
  GltfChannel ch{1, {}};
  for (double t : a.times) ch.T_parent_node.push_back(makeTransform(Vec3(0, 0, 0.3), Eigen::AngleAxisd(t, Vec3::UnitZ()).toRotationMatrix()));
  a.channels.push_back(ch);
  doc.animations.push_back(a);
  const auto j = nlohmann::json::parse(gltfText(doc));
  EXPECT_EQ(j["nodes"][1]["children"], nlohmann::json::array({2}));
  EXPECT_FALSE(j["nodes"][2].contains("matrix")) << "an animated node takes translation and rotation";
  ASSERT_EQ(j["animations"].size(), 1u);
  EXPECT_EQ(j["animations"][0]["channels"].size(), 2u);
  EXPECT_EQ(j["animations"][0]["channels"][1]["target"]["path"], "rotation");
  EXPECT_EQ(j["animations"][0]["channels"][1]["target"]["node"], 2);
  const std::string uri = j["buffers"][0]["uri"];
  const auto bytes = unbase64(uri.substr(uri.find(',') + 1));
  // Normals: every one of unit length.
  const auto& nacc = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"].get<int>()];
  const std::size_t off = j["bufferViews"][nacc["bufferView"].get<int>()]["byteOffset"];
  for (std::size_t i = 0; i < 4; ++i) {
    float v[3];
    std::memcpy(v, bytes.data() + off + 12 * i, 12);
    EXPECT_NEAR(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1.0, 1e-6) << "vertex " << i;
  }
  // The last rotation key is the last pose's (a turn of 1 rad about z).
  const auto& racc = j["accessors"][j["animations"][0]["samplers"][1]["output"].get<int>()];
  const std::size_t roff = j["bufferViews"][racc["bufferView"].get<int>()]["byteOffset"];
  float q[4];
  std::memcpy(q, bytes.data() + roff + 16 * 2, 16);
  EXPECT_NEAR(q[2], std::sin(0.5), 1e-6);
  EXPECT_NEAR(q[3], std::cos(0.5), 1e-6);
  // A parent after its child, and times that do not increase, are refused.
  GltfDocument bad = doc;
  bad.nodes[0].parent = 1;
  EXPECT_THROW(gltfText(bad), Error);
  bad = doc;
  bad.animations[0].times = {0.0, 0.0, 1.0};
  EXPECT_THROW(gltfText(bad), Error);
}
