#pragma once
// Normals and FPFH features (Rusu et al., ICRA 2009) of a PCL cloud, computed as PCL's NormalEstimation
// and FPFHEstimation compute them (tests/perception/test_features.cpp compares the two), on the grid
// search. Private to perception/src: PCL's features library costs every process that links it ~90 ms of
// symbol relocation at start-up, for two loops.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "grid_search.hpp"

namespace eigengrasp::detail {

using Features = Eigen::Matrix<float, Eigen::Dynamic, 33, Eigen::RowMajor>;  // a point's FPFH a row

// A point's normal: the least principal axis of its neighbours within `radius` (itself included),
// facing away from the cloud's centroid (the same rule for a model sampled all round and for a scene
// cluster seen from one side, whose visible normals face the camera). NaN with fewer than 3 neighbours.
inline std::vector<Eigen::Vector3f> normalsOf(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double radius) {
  GridSearch grid(radius);
  grid.setInputCloud(cloud);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : cloud->points) centroid += p.getVector3fMap().cast<double>();
  centroid /= static_cast<double>(std::max<std::size_t>(1, cloud->size()));
  std::vector<Eigen::Vector3f> normals(cloud->size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  pcl::Indices nb;
  std::vector<float> d2;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    if (grid.radiusSearch((*cloud)[i], radius, nb, d2) < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : nb) mean += (*cloud)[static_cast<std::size_t>(j)].getVector3fMap().cast<double>();
    mean /= static_cast<double>(nb.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int j : nb) {
      const Eigen::Vector3d q = (*cloud)[static_cast<std::size_t>(j)].getVector3fMap().cast<double>() - mean;
      C += q * q.transpose();
    }
    Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0);
    if (n.dot((*cloud)[i].getVector3fMap().cast<double>() - centroid) < 0.0) n = -n;
    normals[i] = n.cast<float>();
  }
  return normals;
}

// The pair features of Rusu et al. (ICRA 2009) in the Darboux frame of the point whose normal is more
// nearly along the pair's line (so both orders give the same): the normals' angle about that frame (f1),
// their tilt (f2) and the line's angle to the first normal (f3). False for a degenerate pair.
inline bool pairFeatures(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2, const Eigen::Vector3f& n2, float& f1, float& f2,
                  float& f3) {
  Eigen::Vector3f d = p2 - p1;
  const float len = d.norm();
  if (len == 0.0f) return false;
  const float a1 = n1.dot(d) / len, a2 = n2.dot(d) / len;
  Eigen::Vector3f u = n1, other = n2;
  if (std::acos(std::abs(a1)) > std::acos(std::abs(a2))) {
    u = n2, other = n1, d = -d;
    f3 = -a2;
  } else {
    f3 = a1;
  }
  Eigen::Vector3f v = d.cross(u);
  const float vn = v.norm();
  if (vn == 0.0f) return false;
  v /= vn;
  const Eigen::Vector3f w = u.cross(v);
  f2 = v.dot(other);
  f1 = std::atan2(w.dot(other), u.dot(other));
  return true;
}

// FPFH (33 bins: f1, f2, f3 in 11 each), as PCL computes it: each point's simple histogram over its
// neighbours within `radius` (each pair 100 / (neighbours − 1)), then a point's feature is its neighbours'
// simple histograms weighted by 1 / squared distance, each third scaled to sum to 100. Pairs with a NaN
// normal are left out (PCL would count them in the first bin).
inline Features fpfhOf(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const std::vector<Eigen::Vector3f>& normals, double radius) {
  constexpr int bins = 11;
  const std::size_t n = cloud->size();
  GridSearch grid(radius);
  grid.setInputCloud(cloud);
  std::vector<pcl::Indices> nb(n);
  std::vector<std::vector<float>> d2(n);
  for (std::size_t i = 0; i < n; ++i) grid.radiusSearch((*cloud)[i], radius, nb[i], d2[i]);
  Features spfh = Features::Zero(static_cast<Eigen::Index>(n), 3 * bins);
  auto bin = [](float x) { return std::clamp(static_cast<int>(std::floor(static_cast<float>(bins) * x)), 0, bins - 1); };
  for (std::size_t i = 0; i < n; ++i) {
    if (nb[i].size() < 2 || !normals[i].allFinite()) continue;
    const float step = 100.0f / static_cast<float>(nb[i].size() - 1);
    const Eigen::Vector3f p = (*cloud)[i].getVector3fMap();
    for (int j : nb[i]) {
      const std::size_t q = static_cast<std::size_t>(j);
      if (q == i || !normals[q].allFinite()) continue;
      float f1, f2, f3;
      if (!pairFeatures(p, normals[i], (*cloud)[q].getVector3fMap(), normals[q], f1, f2, f3)) continue;
      const Eigen::Index r = static_cast<Eigen::Index>(i);
      spfh(r, bin((f1 + static_cast<float>(M_PI)) / static_cast<float>(2.0 * M_PI))) += step;
      spfh(r, bins + bin((f2 + 1.0f) * 0.5f)) += step;
      spfh(r, 2 * bins + bin((f3 + 1.0f) * 0.5f)) += step;
    }
  }
  Features out = Features::Zero(static_cast<Eigen::Index>(n), 3 * bins);
  for (std::size_t i = 0; i < n; ++i) {
    auto row = out.row(static_cast<Eigen::Index>(i));
    for (std::size_t k = 0; k < nb[i].size(); ++k)
      if (d2[i][k] > 0.0f) row += spfh.row(nb[i][k]) / d2[i][k];
    for (int part = 0; part < 3; ++part) {
      const float sum = row.segment(part * bins, bins).sum();
      if (sum != 0.0f) row.segment(part * bins, bins) *= 100.0f / sum;
    }
  }
  return out;
}

}  // namespace eigengrasp::detail
