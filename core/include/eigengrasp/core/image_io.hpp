#pragma once
/// \file image_io.hpp
/// Reading PNG (libpng) and JPEG (libjpeg) images, RGB or grey. (OpenCV's imgcodecs would bring GDAL,
/// GDCM and a hundred more libraries into every process for the same two formats.)
#include <cstdint>
#include <filesystem>
#include <vector>

#include "eigengrasp/core/renderer.hpp"

namespace eigengrasp {

/// The largest image read: 16384 px a side and 64 megapixels (8K video is 33). A file that declares more
/// is refused before any pixel is allocated (a 65 500 × 65 500 JPEG header would ask for 12 GiB).
constexpr int kMaxImageSide = 16384;
constexpr long long kMaxImagePixels = 64LL * 1024 * 1024;

/// An 8-bit grey image, row-major, no padding.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]; }
};

/// A PNG or JPEG file (by its signature, not its name) as 8-bit RGB; alpha is dropped, 16-bit samples
/// are cut to 8. Throws FileNotFound, or ParseError for another format, a corrupt file or one over the
/// size limits above.
Image loadImage(const std::filesystem::path& path);

/// The same as grey: grey files as they are, colour ones as Y = 0.299 R + 0.587 G + 0.114 B (rounded, as
/// OpenCV's cvtColor; a JPEG is decoded straight to its luma).
GrayImage loadGrayImage(const std::filesystem::path& path);

}  // namespace eigengrasp
