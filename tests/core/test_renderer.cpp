#include <gtest/gtest.h>

#include <fstream>

#include "eigengrasp/core/renderer.hpp"
#include "test_support.hpp"

using namespace eigengrasp;

TEST(Renderer, draws_the_body_in_its_colour_on_the_background) {
  Scene scene;
  const int box = scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3::Constant(0.1))));
  scene.setColor(box, Vec3(1.0, 0.0, 0.0));
  scene.commit();
  Camera cam;
  cam.eye = Vec3(0, -1, 0);
  cam.target = Vec3::Zero();
  cam.width = cam.height = 64;
  const Image img = render(scene, cam);
  ASSERT_EQ(img.rgb.size(), 64u * 64u * 3u);
  auto px = [&](int x, int y) { return &img.rgb[3 * (y * 64 + x)]; };
  const std::uint8_t* centre = px(32, 32);
  EXPECT_GT(centre[0], 100);  // red, lit
  EXPECT_EQ(centre[1], 0);
  EXPECT_EQ(centre[2], 0);
  const std::uint8_t* corner = px(0, 0);
  EXPECT_GT(corner[1], 150);  // light background
}

TEST(Renderer, views_tile_side_by_side_and_save_as_png) {
  Scene scene;
  scene.addBody(std::make_shared<const Mesh>(makeSphere(0.05)));
  scene.commit();
  const auto views = standardViews(scene.bounds(), 32);
  ASSERT_EQ(views.size(), 4u);
  const Image img = renderViews(scene, views);
  EXPECT_EQ(img.width, 128);
  EXPECT_EQ(img.height, 32);
  const auto path = test::tempDir("png") / "views.png";
  savePng(img, path);
  std::ifstream in(path, std::ios::binary);
  char sig[8];
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}
