#include "eigengrasp/core/renderer.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp {

std::vector<Camera> standardViews(const Bounds& bounds, int tile_size) {
  const Vec3 c = bounds.center();
  const double r = std::max(0.5 * bounds.size().norm(), 1e-3);
  const double fov = 0.6;
  const double dist = 1.15 * r / std::tan(0.5 * fov);
  auto view = [&](const Vec3& dir, const Vec3& up, const char* label) {
    Camera cam;
    cam.target = c;
    cam.eye = c + dist * dir.normalized();
    cam.up = up;
    cam.fov_y = fov;
    cam.width = cam.height = tile_size;
    cam.label = label;
    return cam;
  };
  return {view(Vec3(0, -1, 0), Vec3::UnitZ(), "front"), view(Vec3(1, 0, 0), Vec3::UnitZ(), "side"),
          view(Vec3(0, -0.02, 1), Vec3::UnitY(), "top"), view(Vec3(1, -1, 0.8), Vec3::UnitZ(), "oblique")};
}

Image render(const Scene& scene, const Camera& cam) {
  if (cam.width <= 0 || cam.height <= 0 || cam.width > 8192 || cam.height > 8192)
    throw Error(ErrorCode::InvalidArgument, "render", "image size must be 1..8192 pixels");
  const Vec3 forward = (cam.target - cam.eye).normalized();
  const Vec3 right = forward.cross(cam.up).normalized();
  const Vec3 up = right.cross(forward);
  const double half_h = std::tan(0.5 * cam.fov_y);
  const double half_w = half_h * cam.width / cam.height;
  const Vec3 key_light = (-forward + 0.6 * up - 0.4 * right).normalized();

  std::vector<Ray> rays(static_cast<std::size_t>(cam.width) * cam.height);
  // 4×4 pixel tiles so each packet of 16 rays is coherent.
  std::size_t k = 0;
  std::vector<std::pair<int, int>> pixel(rays.size());
  for (int ty = 0; ty < cam.height; ty += 4)
    for (int tx = 0; tx < cam.width; tx += 4)
      for (int y = ty; y < std::min(ty + 4, cam.height); ++y)
        for (int x = tx; x < std::min(tx + 4, cam.width); ++x) {
          const double u = (2.0 * (x + 0.5) / cam.width - 1.0) * half_w;
          const double v = (1.0 - 2.0 * (y + 0.5) / cam.height) * half_h;
          rays[k].origin = cam.eye;
          rays[k].direction = (forward + u * right + v * up).normalized();
          pixel[k++] = {x, y};
        }
  std::vector<RayHit> hits(rays.size());
  scene.castRays(rays, hits);

  Image img;
  img.width = cam.width;
  img.height = cam.height;
  img.rgb.resize(static_cast<std::size_t>(3) * cam.width * cam.height);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto [x, y] = pixel[i];
    Vec3 colour;
    if (!hits[i].hit) {
      colour = Vec3(0.93, 0.94, 0.96) - 0.12 * (static_cast<double>(y) / cam.height) * Vec3::Ones();
    } else {
      Vec3 n = hits[i].normal;
      if (n.dot(rays[i].direction) > 0.0) n = -n;  // two-sided
      const double lambert = 0.25 + 0.55 * std::max(0.0, n.dot(key_light)) + 0.25 * std::max(0.0, -n.dot(rays[i].direction));
      colour = std::min(lambert, 1.0) * scene.color(hits[i].body);
    }
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * (static_cast<std::size_t>(y) * cam.width + x) + c] =
          static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(colour[c], 0.0, 1.0)));
  }
  return img;
}

Image renderViews(const Scene& scene, const std::vector<Camera>& cameras) {
  if (cameras.empty()) throw Error(ErrorCode::InvalidArgument, "render", "no camera views given");
  std::vector<Image> tiles;
  int width = 0, height = 0;
  for (const auto& c : cameras) {
    tiles.push_back(render(scene, c));
    width += tiles.back().width;
    height = std::max(height, tiles.back().height);
  }
  Image out;
  out.width = width;
  out.height = height;
  out.rgb.assign(static_cast<std::size_t>(3) * width * height, 255);
  int x0 = 0;
  for (const auto& t : tiles) {
    for (int y = 0; y < t.height; ++y)
      std::memcpy(&out.rgb[3 * (static_cast<std::size_t>(y) * width + x0)], &t.rgb[3 * static_cast<std::size_t>(y) * t.width],
                  3 * static_cast<std::size_t>(t.width));
    x0 += t.width;
  }
  return out;
}

void savePng(const Image& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0) throw Error(ErrorCode::InvalidArgument, path.string(), "empty image");
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), 3 * image.width, nullptr)) {
    throw Error(ErrorCode::FileNotFound, path.string(), std::string("could not write PNG: ") + png.message);
  }
}

}  // namespace eigengrasp
