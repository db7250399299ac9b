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
  ASSERT_EQ(j["nodes"].size(), 2u);
  EXPECT_EQ(j["nodes"][0]["name"], "box \"one\"");
  // The node's column-major matrix is the body's pose.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(j["nodes"][0]["matrix"][4 * c + r].get<double>(), T.matrix()(r, c), 1e-12);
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
