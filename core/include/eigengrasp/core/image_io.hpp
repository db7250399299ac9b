#pragma once
/// \file image_io.hpp
/// Reading PNG (libpng) and JPEG (libjpeg) images, RGB or grey. (OpenCV's imgcodecs would bring GDAL,
/// GDCM and a hundred more libraries into every process for the same two formats.)
#include <cstdint>
#include <filesystem>
#include <vector>

#include "eigengrasp/core/renderer.hpp"

namespace eigengrasp {

/// An 8-bit grey image, row-major, no padding.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]; }
};

/// A PNG or JPEG file (by its signature, not its name) as 8-bit RGB; alpha is dropped, 16-bit samples
/// are cut to 8. Throws FileNotFound, or ParseError for another format or a corrupt file.
Image loadImage(const std::filesystem::path& path);

/// The same as grey: grey files as they are, colour ones as Y = 0.299 R + 0.587 G + 0.114 B (rounded, as
/// OpenCV's cvtColor; a JPEG is decoded straight to its luma).
GrayImage loadGrayImage(const std::filesystem::path& path);

}  // namespace eigengrasp
