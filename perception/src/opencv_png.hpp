#pragma once
// (private to perception) A BGR cv::Mat written as PNG through core's savePng.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "eigengrasp/core/renderer.hpp"

namespace eigengrasp {

inline void writeBgrPng(const cv::Mat& bgr, const std::filesystem::path& path) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image out;
  out.width = rgb.cols;
  out.height = rgb.rows;
  out.rgb.resize(static_cast<std::size_t>(rgb.cols) * static_cast<std::size_t>(rgb.rows) * 3);
  for (int y = 0; y < rgb.rows; ++y) std::copy(rgb.ptr<std::uint8_t>(y), rgb.ptr<std::uint8_t>(y) + 3 * rgb.cols, out.rgb.begin() + 3 * static_cast<std::ptrdiff_t>(y) * rgb.cols);
  savePng(out, path);
}

}  // namespace eigengrasp
