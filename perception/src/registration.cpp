// Registration of a known model to a scene cluster: FPFH features, a prerejective consensus, then ICP
// (PCL's). The other PCL TU; ICP's templates are the slowest headers to compile, so they live here alone.
// The normals and features are our own, computed as PCL's NormalEstimation and FPFHEstimation compute
// them: PCL's features library costs every process that links it ~90 ms of symbol relocation at start.
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/console/print.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "eigengrasp/core/convex_hull.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/perception/point_cloud.hpp"
#include "features.hpp"
#include "grid_search.hpp"
#include "planar.hpp"

namespace eigengrasp {

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using detail::Features;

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

Features features(const Cloud::Ptr& cloud, const RegistrationOptions& o) { return detail::fpfhOf(cloud, detail::normalsOf(cloud, o.normal_radius), o.feature_radius); }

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

// The points ICP moves: a cloud's first `most`, spread over it (every k-th). ICP's correspondences are
// nearly all of a registration's time, and a pose is as well pinned by 600 points as by 2 500; the fit
// is still measured on every point.
constexpr std::size_t kIcpPoints = 600;
Cloud::Ptr spread(const Cloud::Ptr& cloud, std::size_t most) {
  if (cloud->size() <= most) return cloud;
  Cloud::Ptr out(new Cloud);
  const std::size_t step = (cloud->size() + most - 1) / most;
  for (std::size_t i = 0; i < cloud->size(); i += step) out->points.push_back((*cloud)[i]);
  out->width = static_cast<std::uint32_t>(out->size());
  out->height = 1;
  return out;
}

// A cloud with its nearest-point grids, built once for the reaches registration asks of it (a model's
// and a prepared cluster's serve every registration they take part in; the grids are only read).
struct Gridded {
  Cloud::Ptr cloud;
  std::vector<std::shared_ptr<detail::GridSearch>> grids;
  Gridded(Cloud::Ptr c, std::initializer_list<double> reaches) : cloud(std::move(c)) {
    for (double r : reaches) grids.push_back(build(r));
  }
  // The grid of that reach: the one built, else a new one.
  std::shared_ptr<detail::GridSearch> grid(double reach) const {
    for (const auto& g : grids)
      if (g->reach() == reach) return g;
    return build(reach);
  }

private:
  std::shared_ptr<detail::GridSearch> build(double reach) const {
    auto g = std::make_shared<detail::GridSearch>(reach);
    g->setInputCloud(cloud);
    return g;
  }
};
// The reaches asked of a registration cloud: the fit and ICP's correspondences on the fine cloud (and
// refinePose's); the consensus and the coarse fit, and the coarse ICP of registerModel and of
// registerOnPlane, on the coarse one.
Gridded fineGridded(Cloud::Ptr c, const RegistrationOptions& o) { return Gridded(std::move(c), {o.inlier_distance, 3.0 * o.voxel, 2.0 * o.voxel}); }
Gridded coarseGridded(Cloud::Ptr c, const RegistrationOptions& o) { return Gridded(std::move(c), {1.5 * o.coarse_voxel, 3.0 * o.voxel, 3.0 * o.coarse_voxel}); }

// ICP of the scene onto the model (correspondences up to `reach`, for at most kIcpPoints of the scene),
// and the fit of a result measured on grids of both clouds.
struct Refiner {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  std::shared_ptr<const detail::GridSearch> model_grid, scene_grid;
  const Cloud::Ptr src, dst;
  double inlier_distance;
  Refiner(const Gridded& model, const Gridded& scene, double reach, const RegistrationOptions& o)
      : model_grid(model.grid(o.inlier_distance)), scene_grid(scene.grid(o.inlier_distance)), src(model.cloud), dst(scene.cloud),
        inlier_distance(o.inlier_distance) {
    icp.setInputSource(spread(dst, kIcpPoints));
    icp.setInputTarget(src);
    icp.setMaxCorrespondenceDistance(reach);
    icp.setSearchMethodTarget(model.grid(reach), true);  // built on the model already: not again at each align
    icp.setMaximumIterations(o.icp_iterations);
    // Converged when a step moves the cluster by under 0.1 mm and turns it by under 0.03° (cosine):
    // PCL's default (with 1e-9) ran nearly every ICP to its iteration limit.
    icp.setTransformationEpsilon(1e-8);  // squared translation, m²
    icp.setTransformationRotationEpsilon(1.0 - 1e-7);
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
    const auto [f, e] = fitOf(*dst, *model_grid, T, inlier_distance);
    c.fitness = f, c.inlier_rmse = e;
    c.coverage = fitOf(*src, *scene_grid, T.inverse(), inlier_distance).first;
    c.T_scene_model.matrix() = T.inverse().cast<double>();
    const Eigen::JacobiSVD<Mat3> svd(c.T_scene_model.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);  // float accumulation
    c.T_scene_model.linear() = svd.matrixU() * svd.matrixV().transpose();
    return c;
  }
};

// ICP coarse to fine: on the coarse clouds for 3/5 of icp_iterations (within `coarse_reach`), then on the
// fine ones for all of them (within 3 fine voxels). A pose whose coarse fit leaves over
// 20 % of the cluster's coarse points beyond 1.5 coarse voxels of the model is dropped there: a fit that
// explains min_fitness (80 %) of the cluster within 5 mm at the fine level explains nearly all of it
// within 15 mm at the coarse one (on the Kinect frame with 10 models, no pose with a coarse fit under 0.95
// reached 0.8 fine; in bench/single_view, 4 of 391 did from 0.65–0.8, and the table is unchanged without
// them). Fine ICP is most of a registration's time, and most of the (cluster, model) pairs a scene tries
// are not the object.
struct CoarseToFine {
  static constexpr double kGate = 0.8;
  static RegistrationOptions stage(const RegistrationOptions& o, bool coarse) {
    RegistrationOptions s = o;
    if (coarse) s.icp_iterations = std::max(1, o.icp_iterations * 3 / 5), s.inlier_distance = 1.5 * o.coarse_voxel;
    return s;
  }
  Refiner coarse, fine;
  const std::function<bool(const Transform&)>& plausible;
  double best_coarse = 0.0;  // the best coarse fit seen, for the reason when every pose is dropped
  int refuted = 0;           // coarse poses past the gate that `plausible` refused
  CoarseToFine(const Gridded& model_coarse, const Gridded& scene_coarse, const Gridded& model_fine, const Gridded& scene_fine, double coarse_reach,
               const RegistrationOptions& o)
      : coarse(model_coarse, scene_coarse, coarse_reach, stage(o, true)), fine(model_fine, scene_fine, 3.0 * o.voxel, stage(o, false)), plausible(o.plausible) {}
  // The refined candidate from a guess (scene → model), or none when the coarse fit (or the caller's
  // plausibility test) drops it.
  std::optional<RegistrationCandidate> operator()(const Eigen::Matrix4f& guess) {
    const Eigen::Matrix4f T = coarse.refine(guess);
    const double f = fitOf(*coarse.dst, *coarse.model_grid, T, coarse.inlier_distance).first;
    best_coarse = std::max(best_coarse, f);
    if (f < kGate) return std::nullopt;
    if (plausible) {
      Transform T_scene_model;
      T_scene_model.matrix() = T.inverse().cast<double>();
      if (!plausible(T_scene_model)) return ++refuted, std::nullopt;
    }
    return fine.candidate(fine.refine(T));
  }
};
}  // namespace

struct RegistrationModel::Data {
  PointCloud cloud;
  Gridded fine, coarse;
  Features features;
};

RegistrationModel::RegistrationModel(const PointCloud& model, const RegistrationOptions& o) {
  if (model.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  quietPcl();
  Gridded coarse = coarseGridded(toPcl(model, voxelDownsample(model, o.coarse_voxel)), o);
  Features f = features(coarse.cloud, o);
  data_ = std::make_shared<const Data>(Data{model, fineGridded(toPcl(model, voxelDownsample(model, o.voxel)), o), std::move(coarse), std::move(f)});
}

const PointCloud& RegistrationModel::cloud() const { return data_->cloud; }

namespace {
constexpr int kSimilar = 5;  // a scene point's correspondences: its most similar model features
using Similar = std::array<int, kSimilar>;

// Each scene feature's most similar model features (squared L2 over the 33 bins, as |a|² + |b|² − 2a·b
// by one matrix product: the clouds are a few hundred points each).
std::vector<Similar> similarFeatures(const Features& S, const Features& M) {
  const Eigen::VectorXf m2 = M.rowwise().squaredNorm();
  const Eigen::MatrixXf dot = S * M.transpose();  // scene × model
  std::vector<Similar> out(static_cast<std::size_t>(S.rows()));
  std::vector<std::pair<float, int>> d(static_cast<std::size_t>(M.rows()));
  const std::size_t k = std::min<std::size_t>(kSimilar, d.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t j = 0; j < d.size(); ++j) d[j] = {m2(static_cast<Eigen::Index>(j)) - 2.0f * dot(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), static_cast<int>(j)};
    std::partial_sort(d.begin(), d.begin() + static_cast<long>(k), d.end());  // |a|² is the same for every j
    for (std::size_t c = 0; c < kSimilar; ++c) out[i][c] = d[std::min(c, k - 1)].second;
  }
  return out;
}

// The prerejective consensus (scene → model): three scene points and, for each, one of its similar
// model points, kept when every edge of the two triangles agrees within `similarity`; their rigid
// transform (Umeyama) scored by the scene points it puts within 1.5 coarse voxels of the model. The
// most inliers win (ties: the smaller error), at least inlier_fraction of the scene. A count that can no
// longer win stops early, and so does one that fails a bail-out test on the first points of a random
// order. False when no pose reached the fraction.
bool consensus(const Cloud& scene, const std::vector<Similar>& similar, const RegistrationModel::Data& m, const RegistrationOptions& o, std::mt19937& rng,
               Eigen::Matrix4f& best_T) {
  const std::size_t n = scene.size();
  if (n < 3 || m.coarse.cloud->size() < 3) return false;
  const float reach2 = static_cast<float>(2.25 * o.coarse_voxel * o.coarse_voxel);
  const std::shared_ptr<const detail::GridSearch> grid = m.coarse.grid(1.5 * o.coarse_voxel);  // the inliers' reach
  const std::size_t need = static_cast<std::size_t>(std::ceil(o.inlier_fraction * static_cast<double>(n)));
  std::uniform_int_distribution<std::size_t> point(0, n - 1);
  std::uniform_int_distribution<int> pick(0, kSimilar - 1);
  std::size_t best = 0;
  double best_err = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> order(n);  // the scene points in a random order, for the preliminary test
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  pcl::Indices idx;
  std::vector<float> d2;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    std::size_t i[3] = {point(rng), point(rng), point(rng)};
    const int j[3] = {similar[i[0]][static_cast<std::size_t>(pick(rng))], similar[i[1]][static_cast<std::size_t>(pick(rng))],
                      similar[i[2]][static_cast<std::size_t>(pick(rng))]};
    if (i[0] == i[1] || i[1] == i[2] || i[0] == i[2]) continue;
    Eigen::Matrix3f S, M;
    for (int a = 0; a < 3; ++a) {
      S.col(a) = scene[i[a]].getVector3fMap();
      M.col(a) = (*m.coarse.cloud)[static_cast<std::size_t>(j[a])].getVector3fMap();
    }
    bool alike = true;
    for (int a = 0; a < 3 && alike; ++a) {
      const int b = (a + 1) % 3;
      const float ls = (S.col(a) - S.col(b)).norm(), lm = (M.col(a) - M.col(b)).norm();
      alike = ls > 1e-6f && lm > 1e-6f && std::min(ls, lm) / std::max(ls, lm) >= static_cast<float>(o.similarity);
    }
    if (!alike) continue;
    const Eigen::Matrix4f T = Eigen::umeyama(S, M, false);
    if (!T.allFinite()) continue;
    std::size_t count = 0;
    double err = 0.0;
    const std::size_t floor = std::max(need, best);
    for (std::size_t t = 0; t < n; ++t) {
      if (count + (n - t) < floor) break;  // cannot reach the fraction, nor beat the best
      // A bail-out test (Capel, BMVC 2005) on the first points of the random order: at 32, 64, 128, 256
      // and 512 points, a pose whose inliers fall 2.5 standard deviations short of the share it must
      // reach (the fraction, or the best so far) is dropped. A pose that would reach it is dropped so
      // with a chance under 1 % a test.
      if (t >= 32 && (t & (t - 1)) == 0 && t <= 512) {
        const double p = static_cast<double>(floor) / static_cast<double>(n), td = static_cast<double>(t);
        if (static_cast<double>(count) < td * p - 2.5 * std::sqrt(td * p * (1.0 - p))) break;
      }
      const std::size_t p = order[t];
      const Eigen::Vector3f q = T.topLeftCorner<3, 3>() * scene[p].getVector3fMap() + T.topRightCorner<3, 1>();
      if (grid->nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, idx, d2) == 1 && d2[0] <= reach2) ++count, err += d2[0];
    }
    if (count < need) continue;
    if (count > best || (count == best && err < best_err)) best = count, best_err = err, best_T = T;
  }
  return best > 0;
}
}  // namespace

RegistrationResult registerModel(const PointCloud& model, const PointCloud& scene, const RegistrationOptions& o) {
  if (model.empty() || scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  return registerModel(RegistrationModel(model, o), scene, o);
}

RegistrationResult registerModel(const RegistrationModel& model, const PointCloud& scene, const RegistrationOptions& o) {
  if (scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  return registerModel(model, RegistrationModel(scene, o), o);
}

RegistrationResult registerModel(const RegistrationModel& model, const RegistrationModel& scene, const RegistrationOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const RegistrationModel::Data& m = model.data();
  RegistrationResult r;
  const Cloud::Ptr src = m.fine.cloud;
  const Cloud::Ptr dst = scene.data().fine.cloud;
  if (src->size() < 10 || dst->size() < 10) {
    r.reason = "fewer than 10 points after downsampling (model " + std::to_string(src->size()) + ", scene " + std::to_string(dst->size()) + ")";
    return r;
  }
  // The coarse pose on sparser clouds (features and the consensus cost grow with the points), ICP on the
  // finer ones. The scene cluster is aligned onto the model (not the other way): a cluster shows one side
  // of the object, so most of its points have a model point near them, while most of a complete model's
  // points have none.
  const Cloud::Ptr dstC = scene.data().coarse.cloud;
  const std::vector<Similar> similar = similarFeatures(scene.data().features, m.features);
  // A few coarse hypotheses (the consensus is random; near-symmetric objects have several plausible
  // ones), each refined by ICP; the one that explains most of the cluster wins.
  CoarseToFine refiner(m.coarse, scene.data().coarse, m.fine, scene.data().fine, 3.0 * o.voxel, o);
  double fitness = -1.0, rmse = 0.0;
  bool converged = false;
  for (int h = 0; h < std::max(1, o.hypotheses); ++h) {
    std::mt19937 rng(o.seed + 7919u * static_cast<unsigned>(h));
    Eigen::Matrix4f coarse;
    if (!consensus(*dstC, similar, m, o, rng, coarse)) continue;
    converged = true;
    // The refined transform maps the scene onto the model. Fitness on the scene's side, for the same
    // reason: the share of the cluster's points that the placed model explains (ties: the smaller RMS).
    // The other side, coverage: how much of the model the scene shows (a small cluster is explained by
    // any larger model; a real view covers a fair part of it).
    const std::optional<RegistrationCandidate> refined = refiner(coarse);
    if (!refined) continue;
    const RegistrationCandidate& c = *refined;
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
  else if (!r.ok && converged && r.candidates.empty() && refiner.refuted > 0)
    r.reason = "every coarse pose that fits the cluster fills space the view saw through (" + std::to_string(refiner.refuted) + " refused before refining)";
  else if (!r.ok && converged && r.candidates.empty())
    r.reason = "poor fit: at best " + std::to_string(static_cast<int>(100 * refiner.best_coarse)) + " % of the scene's coarse points within " +
               std::to_string(1e3 * 1.5 * o.coarse_voxel) + " mm of the placed model (at least " + std::to_string(static_cast<int>(100 * CoarseToFine::kGate)) +
               " % needed to refine it)";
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
  return registerOnPlane(RegistrationModel(model, o), scene, plane, o);
}

std::vector<RestingPose> restingPoses(const Mesh& mesh) {
  if (mesh.empty()) throw Error(ErrorCode::InvalidArgument, "resting poses", "an empty mesh");
  const Mesh hull = convexHull(mesh.vertices());
  const Vec3 com = mesh.centerOfMass();
  struct Facet {
    Vec3 normal;
    double area = 0.0;
    std::vector<Vec3> points;
  };
  std::vector<Facet> facets;
  const auto& v = hull.vertices();
  for (const auto& f : hull.faces()) {
    const Vec3 a = v[static_cast<std::size_t>(f[0])], b = v[static_cast<std::size_t>(f[1])], c = v[static_cast<std::size_t>(f[2])];
    Vec3 n = (b - a).cross(c - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0.0)) continue;
    n.normalize();
    if (n.dot(a - com) < 0.0) n = -n;  // outward
    Facet* into = nullptr;
    for (Facet& g : facets)
      if (g.normal.dot(n) > std::cos(M_PI / 180.0)) into = &g;
    if (!into) facets.push_back({n, 0.0, {}}), into = &facets.back();
    into->area += area;
    into->points.insert(into->points.end(), {a, b, c});
  }
  std::vector<RestingPose> out;
  double total = 0.0;
  for (const Facet& g : facets) {
    const Vec3 e1 = g.normal.unitOrthogonal(), e2 = g.normal.cross(e1);
    std::vector<Eigen::Vector2d> q;
    for (const Vec3& p : g.points) q.emplace_back(p.dot(e1), p.dot(e2));
    if (!detail::insideBy(detail::convexHull2d(std::move(q)), {com.dot(e1), com.dot(e2)}, 0.002)) continue;
    out.push_back({Eigen::Quaterniond::FromTwoVectors(g.normal, -Vec3::UnitZ()).toRotationMatrix(), g.area});
    total += g.area;
  }
  for (auto& r : out) r.share /= total;
  return out;
}

std::vector<RegistrationCandidate> registerOnPlane(const RegistrationModel& registration_model, const PointCloud& scene, const Plane& plane,
                                                   const RegistrationOptions& o, const Mat3& rest, int refine) {
  if (scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  const PointCloud& model = registration_model.cloud();
  std::vector<RegistrationCandidate> out;
  const Cloud::Ptr src = registration_model.data().fine.cloud;
  const Cloud::Ptr dst = toPcl(scene, voxelDownsample(scene, o.voxel));
  if (src->size() < 10 || dst->size() < 10) return out;
  // The plane's frame: n up (towards the objects), e1, e2 across it.
  Vec3 n = plane.normal.normalized();
  Vec3 mean_scene = Vec3::Zero();
  for (const Vec3& p : scene.points) mean_scene += p;
  mean_scene /= static_cast<double>(scene.points.size());
  if (plane.signedDistance(mean_scene) < 0.0) n = -n;
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  // The model's resting frame (its own, turned by `rest`): z up, its footprint in x–y.
  std::vector<Vec3> rested;
  rested.reserve(model.points.size());
  for (const Vec3& p : model.points) rested.push_back(rest * p);
  double model_low = std::numeric_limits<double>::infinity();
  Vec3 model_mean = Vec3::Zero();
  for (const Vec3& p : rested) model_low = std::min(model_low, p.z()), model_mean += p;
  model_mean /= static_cast<double>(rested.size());
  double round_model = 1.0, round_scene = 1.0;
  const Vec3 a_model = footprintAxis(rested, Vec3::UnitX(), Vec3::UnitY(), round_model);
  const Vec3 a_scene = footprintAxis(scene.points, e1, e2, round_scene);
  // The cluster's footprint centre on the plane: its points' mean; and for a round model, also the
  // centre of the circle through the footprint's outline (a bowl seen from one side shows its inside and
  // its front wall, whose mean is off its axis; its rim's outline is still a circle about it).
  const Vec3 on_plane = mean_scene - plane.signedDistance(mean_scene) / plane.normal.norm() * plane.normal.normalized();
  std::vector<Vec3> centres{on_plane};
  if (round_model > 0.6) {
    std::vector<Eigen::Vector2d> footprint;
    for (const Vec3& p : scene.points) footprint.emplace_back(p.dot(e1), p.dot(e2));
    const Eigen::Vector2d c = detail::circleCentre(detail::convexHull2d(std::move(footprint)));
    const Vec3 circle = c.x() * e1 + c.y() * e2 + n * n.dot(on_plane);
    if ((circle - on_plane).norm() > 0.5 * o.voxel) centres.push_back(circle);
  }
  std::vector<double> yaws;  // about n, turning the model's axis onto the scene's
  const double base = std::atan2(a_scene.dot(e2), a_scene.dot(e1)) - std::atan2(a_model.y(), a_model.x());
  const int turns = round_model > 0.6 || round_scene > 0.6 ? 8 : 2;
  for (int k = 0; k < turns; ++k) yaws.push_back(base + 2.0 * M_PI * k / turns);
  // Coarse to fine: ICP on the coarse clouds with a wide reach (the guess is a footprint's), then on the
  // fine ones with the reach registerModel's refinement has.
  CoarseToFine refiner(registration_model.data().coarse, Gridded(toPcl(scene, voxelDownsample(scene, o.coarse_voxel)), {}), registration_model.data().fine,
                       Gridded(dst, {}), 3.0 * o.coarse_voxel, o);
  // Resting frame → scene: z onto n, turned by a yaw, its footprint centre on one of the cluster's, its
  // base on the plane (and the model frame → scene: that after `rest`).
  Mat3 B;
  B << e1, e2, n;
  const Vec3 centre_model(model_mean.x(), model_mean.y(), model_low);
  std::vector<std::pair<double, Eigen::Matrix4f>> guesses;  // (fit as it stands, scene → model)
  for (const Vec3& centre : centres)
    for (double yaw : yaws) {
      const Mat3 R = B * Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
      Transform T = Transform::Identity();
      T.linear() = R * rest;
      T.translation() = centre - R * centre_model;
      guesses.emplace_back(0.0, T.inverse(Eigen::Isometry).matrix().cast<float>());
    }
  // Only the `refine` guesses that fit best as they stand (the share of the cluster's coarse points within
  // 1.5 coarse voxels of the placed model), and none that leaves half of them beyond, when asked: ICP is
  // nearly all of the cost. (In bench/single_view every resting guess that refined to a fit explained
  // ≥ 0.7 as it stood; on the Kinect frame 25 of 29 background clusters' best guesses explained under 0.5.)
  if (refine > 0) {
    for (auto& [fit, T] : guesses) fit = fitOf(*refiner.coarse.dst, *refiner.coarse.model_grid, T, refiner.coarse.inlier_distance).first;
    std::stable_sort(guesses.begin(), guesses.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    while (!guesses.empty() && (guesses.size() > static_cast<std::size_t>(refine) || guesses.back().first < 0.5)) guesses.pop_back();
  }
  for (const auto& [fit, T] : guesses)
    if (auto c = refiner(T)) out.push_back(*c);
  std::stable_sort(out.begin(), out.end(), [](const RegistrationCandidate& a, const RegistrationCandidate& b) { return a.fitness > b.fitness; });
  return out;
}

RegistrationCandidate refinePose(const RegistrationModel& model, const PointCloud& scene, const Transform& T_scene_model, const RegistrationOptions& o) {
  if (scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  Refiner refiner(model.data().fine, Gridded(toPcl(scene, voxelDownsample(scene, o.voxel)), {}), 2.0 * o.voxel, o);
  return refiner.candidate(refiner.refine(T_scene_model.inverse(Eigen::Isometry).matrix().cast<float>()));
}

RegistrationCandidate measurePose(const RegistrationModel& model, const PointCloud& scene, const Transform& T_scene_model, const RegistrationOptions& o) {
  if (scene.empty()) throw Error(ErrorCode::InvalidArgument, "registration", "an empty model or scene cloud");
  const Refiner refiner(model.data().fine, Gridded(toPcl(scene, voxelDownsample(scene, o.voxel)), {}), 2.0 * o.voxel, o);
  return refiner.candidate(T_scene_model.inverse(Eigen::Isometry).matrix().cast<float>());
}

}  // namespace eigengrasp
