#pragma once
/// \file renderer.hpp
/// An offscreen ray-cast renderer on the Embree scene: Lambert shading, one colour per body, PNG out.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "eigengrasp/core/scene.hpp"

namespace eigengrasp {

/// A pinhole camera looking from eye at target.
struct Camera {
  Vec3 eye{0.0, -0.5, 0.2};
  Vec3 target{Vec3::Zero()};
  Vec3 up{Vec3::UnitZ()};
  double fov_y = 0.7;  ///< vertical field of view, rad
  int width = 400;
  int height = 400;
  std::string label;  ///< the view's name ("front", "side", ...)
};

/// An 8-bit RGB image, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Cameras around the scene bounds: front (−y), side (+x), top (+z) and an oblique view.
std::vector<Camera> standardViews(const Bounds& bounds, int tile_size = 400);

/// Renders one view. The scene must be committed.
Image render(const Scene& scene, const Camera& camera);
/// Renders the views side by side in one image (a row of tiles).
Image renderViews(const Scene& scene, const std::vector<Camera>& cameras);
/// Writes an image as PNG. Throws Error if the file cannot be written.
void savePng(const Image& image, const std::filesystem::path& path);

}  // namespace eigengrasp
