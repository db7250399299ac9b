// Registration of a known model to a scene cluster: FPFH + SampleConsensusPrerejective, then ICP (PCL).
// The other PCL TU; ICP's templates are the slowest headers to compile, so they live here alone.
#include <pcl/features/fpfh.h>
#include <pcl/common/centroid.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/console/print.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "grid_search.hpp"

namespace eigengrasp {

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// PCL's ICP warns on stderr when a hypothesis has too few correspondences; that hypothesis is scored
// (and dropped) like any other, so the warning is noise in a command's output. Set once.
void quietPcl() {
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
}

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

// ICP of the scene onto the model (correspondences up to `reach`), and the fit of a result measured on
// grids of both clouds built once.
struct Refiner {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  detail::GridSearch model_grid, scene_grid;
  const Cloud::Ptr src, dst;
  double inlier_distance;
  Refiner(const Cloud::Ptr& model, const Cloud::Ptr& scene, double reach, const RegistrationOptions& o)
      : model_grid(o.inlier_distance), scene_grid(o.inlier_distance), src(model), dst(scene), inlier_distance(o.inlier_distance) {
    icp.setInputSource(dst);
    icp.setInputTarget(src);
    icp.setMaxCorrespondenceDistance(reach);
    icp.setSearchMethodTarget(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new detail::GridSearch(reach)));
    icp.setMaximumIterations(o.icp_iterations);
    icp.setTransformationEpsilon(1e-9);
    model_grid.setInputCloud(src);
    scene_grid.setInputCloud(dst);
  }
  // Refined from a guess (scene → model); the guess itself when ICP does not converge.
  Eigen::Matrix4f refine(const Eigen::Matrix4f& guess) {
    Cloud fine;
    icp.align(fine, guess);
    return icp.hasConverged() ? icp.getFinalTransformation() : guess;
  }
  // A scene → model transform as a candidate: its fits both ways, the model placed in the scene.
  RegistrationCandidate candidate(const Eigen::Matrix4f& T) const {
    RegistrationCandidate c;
    const auto [f, e] = fitOf(*dst, model_grid, T, inlier_distance);
    c.fitness = f, c.inlier_rmse = e;
    c.coverage = fitOf(*src, scene_grid, T.inverse(), inlier_distance).first;
    c.T_scene_model.matrix() = T.inverse().cast<double>();
    const Eigen::JacobiSVD<Mat3> svd(c.T_scene_model.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);  // float accumulation
    c.T_scene_model.linear() = svd.matrixU() * svd.matrixV().transpose();
    return c;
  }
};
}  // namespace

RegistrationResult registerModel(const PointCloud& model, const PointCloud& scene, const RegistrationOptions& o) {
  if (model.empty() || scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  quietPcl();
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
  Refiner refiner(src, dst, 3.0 * o.voxel, o);
  double fitness = -1.0, rmse = 0.0;
  bool converged = false;
  for (int h = 0; h < std::max(1, o.hypotheses); ++h) {
    std::srand(o.seed + 7919u * static_cast<unsigned>(h));  // PCL's sample consensus draws with rand()
    Cloud coarse;
    align.align(coarse);
    if (!align.hasConverged()) continue;
    converged = true;
    // The refined transform maps the scene onto the model. Fitness on the scene's side, for the same
    // reason: the share of the cluster's points that the placed model explains (ties: the smaller RMS).
    // The other side, coverage: how much of the model the scene shows (a small cluster is explained by
    // any larger model; a real view covers a fair part of it).
    const RegistrationCandidate c = refiner.candidate(refiner.refine(align.getFinalTransformation()));
    if (c.fitness > fitness + 1e-9 || (std::abs(c.fitness - fitness) <= 1e-9 && c.inlier_rmse < rmse)) {
      fitness = c.fitness, rmse = c.inlier_rmse;
      r.coverage = c.coverage;
      r.T_scene_model = c.T_scene_model;
    }
    r.candidates.push_back(c);
  }
  std::stable_sort(r.candidates.begin(), r.candidates.end(), [](const RegistrationCandidate& a, const RegistrationCandidate& b) { return a.fitness > b.fitness; });
  if (fitness < 0.0) fitness = 0.0;
  r.fitness = fitness;
  r.inlier_rmse = rmse;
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

namespace {
// The principal axis of points projected on a plane (unit, in the plane) and how elongated they are
// (the second eigenvalue over the first).
Vec3 footprintAxis(const std::vector<Vec3>& pts, const Vec3& e1, const Vec3& e2, double& roundness) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Vec3& p : pts) mean += Eigen::Vector2d(p.dot(e1), p.dot(e2));
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const Vec3& p : pts) {
    const Eigen::Vector2d q = Eigen::Vector2d(p.dot(e1), p.dot(e2)) - mean;
    C += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  roundness = es.eigenvalues()[1] > 0.0 ? es.eigenvalues()[0] / es.eigenvalues()[1] : 1.0;
  const Eigen::Vector2d a = es.eigenvectors().col(1);
  return (a.x() * e1 + a.y() * e2).normalized();
}
}  // namespace

std::vector<RegistrationCandidate> registerOnPlane(const PointCloud& model, const PointCloud& scene, const Plane& plane, const RegistrationOptions& o) {
  if (model.empty() || scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  quietPcl();
  std::vector<RegistrationCandidate> out;
  const Cloud::Ptr src = toPcl(model, voxelDownsample(model, o.voxel));
  const Cloud::Ptr dst = toPcl(scene, voxelDownsample(scene, o.voxel));
  if (src->size() < 10 || dst->size() < 10) return out;
  // The plane's frame: n up (towards the objects), e1, e2 across it.
  Vec3 n = plane.normal.normalized();
  Vec3 mean_scene = Vec3::Zero();
  for (const Vec3& p : scene.points) mean_scene += p;
  mean_scene /= static_cast<double>(scene.points.size());
  if (plane.signedDistance(mean_scene) < 0.0) n = -n;
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  // The model's own frame: z up, its footprint in x–y.
  double model_low = std::numeric_limits<double>::infinity();
  Vec3 model_mean = Vec3::Zero();
  for (const Vec3& p : model.points) model_low = std::min(model_low, p.z()), model_mean += p;
  model_mean /= static_cast<double>(model.points.size());
  double round_model = 1.0, round_scene = 1.0;
  const Vec3 a_model = footprintAxis(model.points, Vec3::UnitX(), Vec3::UnitY(), round_model);
  const Vec3 a_scene = footprintAxis(scene.points, e1, e2, round_scene);
  // The cluster's footprint centre on the plane.
  const Vec3 on_plane = mean_scene - plane.signedDistance(mean_scene) / plane.normal.norm() * plane.normal.normalized();
  std::vector<double> yaws;  // about n, turning the model's axis onto the scene's
  const double base = std::atan2(a_scene.dot(e2), a_scene.dot(e1)) - std::atan2(a_model.y(), a_model.x());
  const int turns = round_model > 0.6 || round_scene > 0.6 ? 8 : 2;
  for (int k = 0; k < turns; ++k) yaws.push_back(base + 2.0 * M_PI * k / turns);
  Refiner refiner(src, dst, 3.0 * o.coarse_voxel, o);
  for (double yaw : yaws) {
    // Model frame → scene: z onto n, turned by yaw, its footprint centre on the cluster's, its base on
    // the plane.
    Mat3 B;
    B << e1, e2, n;
    const Mat3 R = B * Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 centre_model(model_mean.x(), model_mean.y(), model_low);
    Transform T = Transform::Identity();
    T.linear() = R;
    T.translation() = on_plane - R * centre_model;
    out.push_back(refiner.candidate(refiner.refine(T.inverse(Eigen::Isometry).matrix().cast<float>())));  // (scene → model)
  }
  std::stable_sort(out.begin(), out.end(), [](const RegistrationCandidate& a, const RegistrationCandidate& b) { return a.fitness > b.fitness; });
  return out;
}

RegistrationCandidate refinePose(const PointCloud& model, const PointCloud& scene, const Transform& T_scene_model, const RegistrationOptions& o) {
  if (model.empty() || scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  quietPcl();
  const Cloud::Ptr src = toPcl(model, voxelDownsample(model, o.voxel));
  const Cloud::Ptr dst = toPcl(scene, voxelDownsample(scene, o.voxel));
  Refiner refiner(src, dst, 2.0 * o.voxel, o);
  return refiner.candidate(refiner.refine(T_scene_model.inverse(Eigen::Isometry).matrix().cast<float>()));
}

}  // namespace eigengrasp
