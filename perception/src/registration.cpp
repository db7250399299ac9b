// Registration of a known model to a scene cluster: FPFH + SampleConsensusPrerejective, then ICP (PCL).
// The other PCL TU; ICP's templates are the slowest headers to compile, so they live here alone.
#include <pcl/features/fpfh.h>
#include <pcl/common/centroid.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>

#include <chrono>
#include <cmath>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "grid_search.hpp"

namespace eigengrasp {

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr toPcl(const PointCloud& c, const std::vector<int>& idx) {
  Cloud::Ptr out(new Cloud);
  for (int i : idx) {
    const Vec3& p = c.points[static_cast<std::size_t>(i)];
    out->points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  out->width = static_cast<std::uint32_t>(out->points.size());
  out->height = 1;
  return out;
}

pcl::PointCloud<pcl::FPFHSignature33>::Ptr features(const Cloud::Ptr& cloud, const RegistrationOptions& o) {
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setRadiusSearch(o.normal_radius);
  // Normals point out of the object, away from the cloud's centroid: the same rule for a model sampled
  // all round and for a scene cluster seen from one side (whose visible normals face the camera).
  Eigen::Vector4f c;
  pcl::compute3DCentroid(*cloud, c);
  ne.setViewPoint(c.x(), c.y(), c.z());
  ne.compute(*normals);
  for (auto& n : normals->points) n.normal_x = -n.normal_x, n.normal_y = -n.normal_y, n.normal_z = -n.normal_z;
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr f(new pcl::PointCloud<pcl::FPFHSignature33>);
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fe;
  fe.setInputCloud(cloud);
  fe.setInputNormals(normals);
  fe.setRadiusSearch(o.feature_radius);
  fe.compute(*f);
  return f;
}

// Share of `source` points (moved by T) with a `target` point within the target grid's reach, and
// their RMS distance.
std::pair<double, double> fitOf(const Cloud& source, const detail::GridSearch& target, const Eigen::Matrix4f& T, double dist) {
  int inliers = 0;
  double sq = 0.0;
  pcl::Indices k;
  std::vector<float> d2;
  for (const auto& p : source.points) {
    const Eigen::Vector4f q = T * Eigen::Vector4f(p.x, p.y, p.z, 1.0f);
    if (target.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, k, d2) == 1 && d2[0] <= dist * dist) {
      ++inliers;
      sq += d2[0];
    }
  }
  return {source.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(source.size()), inliers ? std::sqrt(sq / inliers) : 0.0};
}
}  // namespace

RegistrationResult registerModel(const PointCloud& model, const PointCloud& scene, const RegistrationOptions& o) {
  if (model.empty() || scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  const auto t0 = std::chrono::steady_clock::now();
  RegistrationResult r;
  const Cloud::Ptr src = toPcl(model, voxelDownsample(model, o.voxel));
  const Cloud::Ptr dst = toPcl(scene, voxelDownsample(scene, o.voxel));
  if (src->size() < 10 || dst->size() < 10) {
    r.reason = "fewer than 10 points after downsampling (model " + std::to_string(src->size()) + ", scene " + std::to_string(dst->size()) + ")";
    return r;
  }
  // The coarse pose on sparser clouds (features and the consensus cost grow with the points), ICP on the
  // finer ones.
  const Cloud::Ptr srcC = toPcl(model, voxelDownsample(model, o.coarse_voxel));
  const Cloud::Ptr dstC = toPcl(scene, voxelDownsample(scene, o.coarse_voxel));
  const auto fs = features(srcC, o), fd = features(dstC, o);
  pcl::SampleConsensusPrerejective<pcl::PointXYZ, pcl::PointXYZ, pcl::FPFHSignature33> align;
  // The scene cluster is aligned onto the model (not the other way): a cluster shows one side of the object,
  // so most of its points have a model point near them, while most of a complete model's points have none.
  align.setInputSource(dstC);
  align.setSourceFeatures(fd);
  align.setInputTarget(srcC);
  align.setTargetFeatures(fs);
  align.setMaximumIterations(o.ransac_iterations);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(5);
  align.setSimilarityThreshold(static_cast<float>(o.similarity));
  align.setMaxCorrespondenceDistance(1.5 * o.coarse_voxel);
  align.setInlierFraction(static_cast<float>(o.inlier_fraction));
  align.setSearchMethodTarget(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new detail::GridSearch(1.5 * o.coarse_voxel)));
  // A few coarse hypotheses (the consensus is random; near-symmetric objects have several plausible
  // ones), each refined by ICP; the one that explains most of the cluster wins.
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputSource(dst);
  icp.setInputTarget(src);
  icp.setMaxCorrespondenceDistance(3.0 * o.voxel);
  icp.setSearchMethodTarget(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new detail::GridSearch(3.0 * o.voxel)));
  icp.setMaximumIterations(o.icp_iterations);
  icp.setTransformationEpsilon(1e-9);
  // Grids of both fine clouds, built once for every fit measured below.
  detail::GridSearch model_grid(o.inlier_distance), scene_grid(o.inlier_distance);
  model_grid.setInputCloud(src);
  scene_grid.setInputCloud(dst);
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  double fitness = -1.0, rmse = 0.0;
  bool converged = false;
  for (int h = 0; h < std::max(1, o.hypotheses); ++h) {
    std::srand(o.seed + 7919u * static_cast<unsigned>(h));  // PCL's sample consensus draws with rand()
    Cloud coarse;
    align.align(coarse);
    if (!align.hasConverged()) continue;
    converged = true;
    Cloud fine;
    icp.align(fine, align.getFinalTransformation());
    const Eigen::Matrix4f Th = icp.hasConverged() ? icp.getFinalTransformation() : align.getFinalTransformation();
    // T maps the scene onto the model. Fitness on the scene's side, for the same reason: the share of
    // the cluster's points that the placed model explains (ties: the smaller RMS).
    const auto [f, e] = fitOf(*dst, model_grid, Th, o.inlier_distance);
    if (f > fitness + 1e-9 || (std::abs(f - fitness) <= 1e-9 && e < rmse)) fitness = f, rmse = e, T = Th;
  }
  if (fitness < 0.0) fitness = 0.0;
  // The other side: how much of the model the scene shows. A small cluster is explained by any larger
  // model; a real view covers a fair part of it.
  r.coverage = fitOf(*src, scene_grid, T.inverse(), o.inlier_distance).first;
  T = T.inverse().eval();
  r.fitness = fitness;
  r.inlier_rmse = rmse;
  r.T_scene_model.matrix() = T.cast<double>();
  // Re-orthonormalise (float accumulation).
  const Eigen::JacobiSVD<Mat3> svd(r.T_scene_model.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  r.T_scene_model.linear() = svd.matrixU() * svd.matrixV().transpose();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ok = fitness >= o.min_fitness && r.coverage >= o.min_coverage;
  if (!r.ok && fitness >= o.min_fitness)
    r.reason = "the scene shows only " + std::to_string(static_cast<int>(100 * r.coverage)) + " % of the model (at least " +
               std::to_string(static_cast<int>(100 * o.min_coverage)) + " % needed): the cluster is a smaller thing";
  else if (!r.ok)
    r.reason = "poor fit: " + std::to_string(static_cast<int>(100 * fitness)) + " % of the scene points within " + std::to_string(1e3 * o.inlier_distance) +
               " mm of the placed model (at least " + std::to_string(static_cast<int>(100 * o.min_fitness)) + " % needed)" +
               (converged ? "" : "; the coarse alignment did not converge");
  return r;
}

}  // namespace eigengrasp
