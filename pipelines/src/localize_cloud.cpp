#include "eigengrasp/pipelines/localize_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <atomic>
#include <exception>
#include <future>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include <Eigen/Eigenvalues>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/perception/symmetry.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

// What localizeCloud makes of a model when it first needs it, each made once (call_once: the workers
// share it).
class ModelCache {
public:
  // A way the model rests on the table: its rotation into the resting frame (+z up), how tall it is
  // there, and its footprint's widths (every 2° over a half turn).
  struct Rest {
    Mat3 rotation{Mat3::Identity()};
    double height = 0.0;
    std::array<double, 90> widths{};
  };
  template <class T>
  struct Once {
    std::once_flag flag;
    T value{};
    template <class Make>
    const T& get(Make make) {
      std::call_once(flag, [&] { value = make(); });
      return value;
    }
  };
  Once<std::shared_ptr<const ModelSymmetry>> symmetry, near;  // its own (when the model has none given), its near ones
  Once<Rest> upright;                                         // standing as scanned
  Once<std::vector<Rest>> rests;                              // on its other stable faces
  Once<bool> compact;                                         // of revolution, about as long as wide
  Once<std::shared_ptr<const PoseVerifier>> coarse_view;      // its points every centimetre, for a quick view check
};

namespace {
double diagonal(const PointCloud& pc) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const auto& p : pc.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}
// A footprint's widths: its extent across each direction in the plane, every 2° over a half turn.
using Widths = decltype(ModelCache::Rest::widths);
template <class Project>
Widths widthsOf(std::size_t n, Project at) {
  Widths lo, hi;
  lo.fill(std::numeric_limits<double>::infinity()), hi.fill(-std::numeric_limits<double>::infinity());
  std::array<Eigen::Vector2d, 90> dir;
  for (std::size_t k = 0; k < dir.size(); ++k) dir[k] = {std::cos(M_PI * static_cast<double>(k) / 90.0), std::sin(M_PI * static_cast<double>(k) / 90.0)};
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = at(i);
    for (std::size_t k = 0; k < dir.size(); ++k) {
      const double d = dir[k].dot(q);
      lo[k] = std::min(lo[k], d), hi[k] = std::max(hi[k], d);
    }
  }
  Widths w;
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = n ? hi[k] - lo[k] : 0.0;
  return w;
}

// A model resting on the table turned by `rest` (then its +z up).
ModelCache::Rest restingOn(const PointCloud& model, const Mat3& rest) {
  ModelCache::Rest r;
  r.rotation = rest;
  double lo = 1e9, hi = -1e9;
  for (const Vec3& p : model.points) lo = std::min(lo, (rest * p).z()), hi = std::max(hi, (rest * p).z());
  r.height = hi - lo;
  r.widths = widthsOf(model.points.size(), [&](std::size_t i) { return Eigen::Vector2d((rest * model.points[i]).head<2>()); });
  return r;
}

// The table under a cluster: its plane with the cluster's side up. A solid object stands on it: a pose
// whose model reaches more than kMaxSink below its top is not one (a mug lying with its hidden handle
// turned down into the table fits the view as well as the true one, the table occluding the handle).
struct Table {
  Plane plane;
  Vec3 up;
  double side = 1.0;  // the sign that makes signedDistance / |n| a height on the cluster's side
  Table(const Plane& p, const PointCloud& part) : plane(p) {
    Vec3 mean = Vec3::Zero();
    for (const Vec3& q : part.points) mean += q;
    side = (plane.signedDistance(mean / static_cast<double>(std::max<std::size_t>(1, part.points.size()))) < 0.0 ? -1.0 : 1.0) / plane.normal.norm();
    up = side * plane.normal;
  }
  double height(const Vec3& q) const { return side * plane.signedDistance(q); }
  /// The model's lowest point at a pose, above the top (m; < 0: sunk into the table).
  double lowest(const RegistrationModel& m, const Transform& T) const {
    double low = std::numeric_limits<double>::infinity();
    for (const Vec3& q : m.cloud().points) low = std::min(low, height(T * q));
    return low;
  }
};
constexpr double kMaxSink = 0.01;  // m: restOnTable sets a pose sunk by up to this onto the table

// A cluster seen on the table: its highest point above it, and its footprint's widths (in the table's
// frame with its up towards the cluster: a footprint seen from below would be mirrored).
struct ClusterExtent {
  double height = 0.0;
  Widths widths{};
  ClusterExtent(const PointCloud& part, const Table& table) {
    const Vec3 e1 = table.up.unitOrthogonal(), e2 = table.up.cross(e1);
    for (const Vec3& p : part.points) height = std::max(height, std::abs(table.height(p)));
    widths = widthsOf(part.points.size(), [&](std::size_t i) { return Eigen::Vector2d(part.points[i].dot(e1), part.points[i].dot(e2)); });
  }
};

// Could the cluster be the model resting on the plane so? It cannot rise higher above the plane than the
// model is tall there, nor can its footprint be wider than the model's across any direction, for some
// turn of the model about the plane's normal (1 cm of slack for noise: the cluster is part of the model's
// view); nor can it rise much less: a camera above the table sees a resting object's top, so the
// cluster's highest point is the model's (a quarter and 1 cm of slack: a rim seen edge-on, a top lost to
// dropouts).
bool fitsResting(const ModelCache::Rest& m, const ClusterExtent& c) {
  if (c.height > m.height + 0.01 || c.height < 0.75 * m.height - 0.01) return false;
  const std::size_t k = c.widths.size();
  // The turns are tried every 2°: the nearest is within 1°, which narrows a width by up to the model's
  // largest width × sin 1° (6 mm across a hammer's handle).
  const double slack = 0.01 + *std::max_element(m.widths.begin(), m.widths.end()) * std::sin(M_PI / 180.0);
  for (std::size_t turn = 0; turn < k; ++turn) {
    bool fits = true;
    for (std::size_t i = 0; i < k && fits; ++i) fits = c.widths[i] <= m.widths[(i + turn) % k] + slack;
    if (fits) return true;
  }
  return false;
}

// The faces a model rests on other than its base (restingPoses; the upright hypotheses cover the base),
// largest first, at most six, each with its extent there.
std::vector<ModelCache::Rest> restsOf(const CloudModel& m) {
  std::vector<RestingPose> poses = restingPoses(*m.mesh);
  std::stable_sort(poses.begin(), poses.end(), [](const RestingPose& a, const RestingPose& b) { return a.share > b.share; });
  std::vector<ModelCache::Rest> out;
  // A face is told by the way it turns the model's z (the turns about the table's normal are searched):
  // one within 20° of the base's or of a larger face's adds nothing ICP would not reach from there.
  std::vector<Vec3> downs{-Vec3::UnitZ()};  // in the model's frame
  for (const RestingPose& r : poses) {
    const Vec3 down = r.rotation.transpose() * -Vec3::UnitZ();
    if (std::any_of(downs.begin(), downs.end(), [&](const Vec3& d) { return d.dot(down) > std::cos(20.0 * M_PI / 180.0); })) continue;
    downs.push_back(down);
    out.push_back(restingOn(m.cloud, r.rotation));
    if (out.size() == 6) break;
  }
  return out;
}

// How well the view supports a pose: its supported rays, less five for each violating one.
int viewScore(const PoseCheck& c) { return c.supported - 5 * c.violating; }
// A confirmed pose the view faults in places (over 0.4 % of its rays see through it): worth a nudge.
bool faulted(const PoseCheck& c) { return c.ok() && c.violating > 0.004 * (c.supported + c.violating); }
// How much worse a moved pose may explain its cluster than the pose it moves (a share of the points): the
// view barely tells a flat object's fit slid along its face, the fit does.
constexpr double kFitSlack = 0.02;


// A confirmed pose, moved to the best of the given moves (each a pose from the current one) that the view
// supports better, then polished by ICP; the polished pose, or else the moved one, is taken when the view
// confirms it and supports it better than the pose itself (ICP weighs every point alike and may pull back
// to where the view faulted it), and it explains the cluster no worse than by 2 % of the points (the view
// barely tells a flat object's fit slid along its face). With `possible` (a pose the table allows), a
// pose it rules out is never taken, and a start it rules out is no bar: the best possible move replaces
// it if the view confirms that and it explains the cluster at all (min_fitness). Bounded: the moves'
// checks, one ICP and two checks more.
template <class Moves, class Possible>
void moveToView(const RegistrationModel& m, const PointCloud& part, const RangeImage& view, const PoseVerifier& verifier, const RegistrationOptions& options,
                RegistrationCandidate& h, PoseCheck& check, const Moves& moves, const Possible& possible) {
  const bool start_possible = possible(h.T_scene_model);
  const int start_score = start_possible ? viewScore(check) : std::numeric_limits<int>::min();
  int best = start_score;
  Transform best_pose = h.T_scene_model;
  bool moved = false;
  // A move tried: its score, and the best pose so far.
  moves(h.T_scene_model, [&](const Transform& T) {
    const int score = viewScore(verifier.check(view, T));
    if (score > best && possible(T)) best = score, best_pose = T, moved = true;
    return std::pair<int, Transform>{score, best_pose};
  });
  if (!moved) return;
  const double floor = start_possible ? std::max(options.min_fitness, h.fitness - kFitSlack) : options.min_fitness;
  for (const bool polish : {true, false}) {
    const RegistrationCandidate c = polish ? refinePose(m, part, best_pose, options) : measurePose(m, part, best_pose, options);
    const PoseCheck again = verifier.check(view, c.T_scene_model);
    if (again.ok() && viewScore(again) > start_score && c.fitness >= floor && possible(c.T_scene_model)) {
      h = c, check = again;
      return;
    }
  }
}
template <class Moves>
void moveToView(const RegistrationModel& m, const PointCloud& part, const RangeImage& view, const PoseVerifier& verifier, const RegistrationOptions& options,
                RegistrationCandidate& h, PoseCheck& check, const Moves& moves) {
  moveToView(m, part, view, verifier, options, h, check, moves, [](const Transform&) { return true; });
}

// A model nearly of revolution (a mug): a fit of the surface barely weighs the feature that breaks the
// symmetry (the handle), so the turn about the axis is the view's: every 6°, then every 1° about the best.
// 70 checks (turns that sink the model into the table, when one is given, are not tried). Returns whether
// the view leaves the turn open: a turn a scan step (6°) or more from the best
// that the view supports nearly as well (within 1 % of the supported rays: the handle hidden in both).
bool turnToView(const RegistrationModel& m, const SymmetryAxis& axis, const PointCloud& part, const RangeImage& view, const PoseVerifier& verifier,
                const RegistrationOptions& options, const Table* table, RegistrationCandidate& h, PoseCheck& check) {
  // A turn into the table is no pose (the table hides what sinks into it, so the view cannot refute it).
  auto possible = [&](const Transform& T) { return !table || table->lowest(m, T) >= -kMaxSink; };
  std::vector<std::pair<double, int>> scores;  // angle, score
  if (possible(h.T_scene_model)) scores.emplace_back(0.0, viewScore(check));
  const int supported = check.supported;
  moveToView(
      m, part, view, verifier, options, h, check,
      [&](const Transform& T0, const auto& tryPose) {
        auto turned = [&](double angle) {
          Transform S = Transform::Identity();
          S.linear() = Eigen::AngleAxisd(angle, axis.axis).toRotationMatrix();
          S.translation() = axis.point - S.linear() * axis.point;
          return T0 * S;
        };
        constexpr double deg = M_PI / 180.0;
        double best_angle = 0.0;
        Transform best = T0;
        for (int k = 1; k < 60; ++k) {
          const Transform T = turned(6.0 * k * deg);
          if (!possible(T)) continue;
          const auto [score, b] = tryPose(T);
          scores.emplace_back(6.0 * k * deg, score);
          if (!b.isApprox(best)) best = b, best_angle = 6.0 * k * deg;
        }
        for (int k = -5; k <= 5; ++k) {
          if (k == 0 || std::abs(best_angle + k * deg) <= 1e-9) continue;
          if (const Transform T = turned(best_angle + k * deg); possible(T)) tryPose(T);
        }
      },
      possible);
  int top = std::numeric_limits<int>::min();
  double top_angle = 0.0;
  for (const auto& [angle, score] : scores)
    if (score > top) top = score, top_angle = angle;
  for (const auto& [angle, score] : scores) {
    const double apart = std::abs(std::remainder(angle - top_angle, 2.0 * M_PI));
    if (apart >= 5.9 * M_PI / 180.0 && score >= top - std::max(10, supported / 100)) return true;
  }
  return false;
}

// Any other confirmed pose the view faults in places: quarter and half turns about the model's principal
// axes, then a local search of small turns (about the model's centre) and shifts, 4° and 3 mm then 2°
// and 1.5 mm, each step taken while the view supports it better. At most 9 + 2 × 4 × 12 checks.
// The principal axes of a model's points about its centre (columns): a box or a brick nearly carried
// onto itself by a quarter or half turn about one fits its cluster either way, and the view tells which.
Mat3 principalAxes(const PointCloud& model, const Vec3& centre) {
  Mat3 C = Mat3::Zero();
  for (const Vec3& p : model.points) C += (p - centre) * (p - centre).transpose();
  return Eigen::SelfAdjointEigenSolver<Mat3>(C).eigenvectors();
}

void nudgeToView(const RegistrationModel& m, const Vec3& centre, const Mat3& axes, const PointCloud& part, const RangeImage& view, const PoseVerifier& verifier,
                 const RegistrationOptions& options, RegistrationCandidate& h, PoseCheck& check) {
  moveToView(m, part, view, verifier, options, h, check, [&](const Transform& T0, const auto& tryPose) {
    Transform current = T0;
    for (int a = 0; a < 3; ++a)
      for (const double turn : {0.5 * M_PI, M_PI, 1.5 * M_PI}) {
        Transform S = Transform::Identity();
        S.linear() = Eigen::AngleAxisd(turn, axes.col(a)).toRotationMatrix();
        S.translation() = centre - S.linear() * centre;
        current = tryPose(T0 * S).second;
      }
    for (const auto& [angle, shift] : {std::pair{4.0 * M_PI / 180.0, 0.003}, std::pair{2.0 * M_PI / 180.0, 0.0015}})
      for (int round = 0; round < 4; ++round) {
        const Transform before = current;
        for (int k = 0; k < 12; ++k) {
          const double sign = k % 2 ? -1.0 : 1.0;
          const Vec3 axis = Vec3::Unit((k / 2) % 3);
          Transform S = Transform::Identity();
          if (k < 6) {
            S.linear() = Eigen::AngleAxisd(sign * angle, axis).toRotationMatrix();
            S.translation() = centre - S.linear() * centre;
          } else {
            S.translation() = sign * shift * (before.linear().transpose() * axis);  // along the view's axes
          }
          current = tryPose(before * S).second;
        }
        if (current.isApprox(before)) break;
      }
  });
}
// An object standing on the table touches it. A confirmed pose whose lowest point floats above the plane
// or sinks into it by 1.5–10 mm is moved along the normal onto it (the table is fitted to tens of
// thousands of points; a small cluster's fit slides along its axis with the depth noise), and kept when
// the view still confirms it and supports it no worse than by 1 % of its rays, and it explains its cluster
// no worse than by 2 % of the points (a slightly tilted fit of a flat object touches the table at one
// end, while its middle is where it was). Farther above, the object rests on something else (or the fit is
// wrong, which the view has judged): it is left; sunk deeper, the pose is refused (localizeCloud).
// Returns the model's lowest point above the table at the pose it leaves (m; 0 when it set it on it).
double restOnTable(const RegistrationModel& m, const Table& table, const PointCloud& part, const RangeImage& view, const PoseVerifier& verifier,
                   const RegistrationOptions& options, RegistrationCandidate& h, PoseCheck& check) {
  const double low = table.lowest(m, h.T_scene_model);
  if (!(std::abs(low) >= 0.0015 && std::abs(low) <= kMaxSink)) return low;
  Transform T = h.T_scene_model;
  T.translation() -= low * table.up;
  const PoseCheck moved = verifier.check(view, T);
  if (!moved.ok() || viewScore(moved) < viewScore(check) - check.supported / 100) return low;
  const RegistrationCandidate c = measurePose(m, part, T, options);
  if (c.fitness < std::max(options.min_fitness, h.fitness - kFitSlack)) return low;  // nor may it explain the cluster worse
  h = c, check = moved;
  return 0.0;
}
}  // namespace

std::shared_ptr<ModelCache> makeModelCache() { return std::make_shared<ModelCache>(); }

std::vector<CloudModel> loadCloudModels(const std::string& folder) {
  std::vector<CloudModel> models;
  if (folder.empty()) return models;
  if (!fs::is_directory(folder)) throw Error(ErrorCode::FileNotFound, folder, "no such models folder");
  auto extension = [](const fs::path& file) {  // lower case
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
  };
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder))
    if (const std::string ext = extension(e.path()); ext == ".pcd" || ext == ".ply" || ext == ".obj" || ext == ".stl") files.push_back(e.path());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) { return a.stem().string() < b.stem().string(); });
  if (files.empty()) throw Error(ErrorCode::InvalidArgument, folder, "no model (PCD, PLY, OBJ, STL) in the folder");
  // Each model on its own (its mesh or cloud, samples, view checker and registration features), the files
  // shared out to one worker a core; a file's error is rethrown here, the first file's first.
  models.resize(files.size());
  std::vector<std::exception_ptr> errors(files.size());
  std::atomic<std::size_t> next{0};
  auto load = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < files.size();) {
      try {
        const fs::path& file = files[k];
        const std::string ext = extension(file);
        CloudModel m{file.stem().string(), file, {}, nullptr, 0.0, nullptr, ext == ".pcd" || ext == ".ply", nullptr, nullptr, std::make_shared<ModelCache>()};
        if (m.scanned) {
          m.cloud = loadPointCloud(file);
          m.mesh = std::make_shared<const Mesh>(convexHullMesh(m.cloud.points));  // a cloud model's hull, its frame
        } else {
          m.mesh = std::make_shared<const Mesh>(loadMesh(file).mesh);
          m.cloud = sampleSurface(*m.mesh, 0.003);
        }
        m.diagonal = diagonal(m.cloud);
        // A mesh is rendered by rays; a scanned model by its own points (its hull would bulge).
        m.verifier = m.scanned ? std::make_shared<const PoseVerifier>(m.cloud) : std::make_shared<const PoseVerifier>(m.mesh);
        m.registration = std::make_shared<const RegistrationModel>(m.cloud);
        models[k] = std::move(m);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  const std::size_t workers = std::min<std::size_t>(files.size(), std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(load);
  load();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return models;
}

CloudObjects localizeCloud(const PointCloud& cloud, const std::vector<CloudModel>& models, bool unknown_as_hull, const TabletopOptions& options,
                           const TerminationCondition& stop, int threads, bool resting_faces) {
  if (threads < 0 || threads > 256) throw Error(ErrorCode::InvalidArgument, "localize", "threads must be in [0, 256]");
  CloudObjects r;
  // What the sensor saw, for the pose checks: a range image of the whole cloud, made on a second thread
  // while the first segments (they read the cloud and nothing else; the image's exception, if any, is
  // rethrown here by get()).
  std::future<RangeImage> view_later = std::async(threads == 1 ? std::launch::deferred : std::launch::async, [&cloud] { return RangeImage(cloud); });
  const auto t0 = std::chrono::steady_clock::now();
  try {
    r.seg = segmentTabletop(cloud, options);
  } catch (...) {
    if (view_later.valid()) view_later.wait();  // the thread reads `cloud`: it ends before the cloud may
    throw;
  }
  r.segmentation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RangeImage view = view_later.get();
  const RegistrationOptions registration;
  // Per model, once: a view checker where the caller made the model without one.
  std::vector<std::shared_ptr<const PoseVerifier>> verifiers;
  std::vector<std::shared_ptr<const RegistrationModel>> prepared;
  std::vector<Mat3> axes;  // principal, about the centre of mass
  // What is made of a model when first needed: kept in its own cache (for later calls too), or in one for
  // this call.
  std::vector<std::shared_ptr<ModelCache>> caches;
  for (const CloudModel& m : models) {
    verifiers.push_back(m.verifier ? m.verifier : std::make_shared<const PoseVerifier>(m.cloud));
    prepared.push_back(m.registration ? m.registration : std::make_shared<const RegistrationModel>(m.cloud, registration));
    axes.push_back(principalAxes(m.cloud, m.mesh->centerOfMass()));
    caches.push_back(m.cache ? m.cache : makeModelCache());
  }
  auto cacheOf = [&](const CloudModel& m) -> ModelCache& { return *caches[static_cast<std::size_t>(&m - models.data())]; };
  // A found model's symmetry (a mesh's from its triangles), unless the caller gave it.
  auto symmetryOf = [&](const CloudModel& m) {
    return m.symmetry ? m.symmetry : cacheOf(m).symmetry.get([&m] {
      return std::make_shared<const ModelSymmetry>(m.scanned ? detectSymmetry(m.cloud) : detectSymmetry(*m.mesh));
    });
  };
  // A found model's near-symmetries: its symmetries when a tenth of its surface may break them (the foam
  // brick's quarter turns, broken by its hole; a mug's handle makes a near axis instead, and the view
  // turns it).
  auto nearSymmetryOf = [&](const CloudModel& m) {
    return cacheOf(m).near.get([&m] {
      SymmetryOptions o;
      o.outlier_share = 0.10;
      return std::make_shared<const ModelSymmetry>(m.scanned ? detectSymmetry(m.cloud, o) : detectSymmetry(*m.mesh, o));
    });
  };
  // A model of revolution nearly as long as it is wide (within a third): an apple, not a can or a bowl.
  // A tilt of its axis moves its surface by little, so the view may leave the axis open.
  auto compactOf = [&](const CloudModel& m) {
    return cacheOf(m).compact.get([&] {
      const ModelSymmetry& sym = *symmetryOf(m);
      const SymmetryAxis* ax = sym.continuousAxis();
      if (!ax) return false;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo, across = 0.0;
      for (const Vec3& p : m.cloud.points) {
        const Vec3 r = p - ax->point;
        const double along = r.dot(ax->axis);
        lo = std::min(lo, along), hi = std::max(hi, along), across = std::max(across, (r - along * ax->axis).norm());
      }
      const double ratio = (hi - lo) / (2.0 * across);
      return ratio > 0.75 && ratio < 1.0 / 0.75;
    });
  };
  // The model's points every centimetre, splatted into the view: a check of a coarse pose costs
  // microseconds (the full check renders up to 200 000 rays).
  auto coarseViewOf = [&](const CloudModel& m) {
    return cacheOf(m).coarse_view.get([&m] {
      PointCloud sparse;
      for (const int i : voxelDownsample(m.cloud, 0.01)) sparse.points.push_back(m.cloud.points[static_cast<std::size_t>(i)]);
      return std::make_shared<const PoseVerifier>(sparse.empty() ? m.cloud : sparse);
    });
  };
  auto uprightOf = [&](const CloudModel& m) -> const ModelCache::Rest& { return cacheOf(m).upright.get([&m] { return restingOn(m.cloud, Mat3::Identity()); }); };
  auto restsFor = [&](const CloudModel& m) -> const std::vector<ModelCache::Rest>& { return cacheOf(m).rests.get([&m] { return restsOf(m); }); };
  // One cluster's work: its report, and the object it makes (if any). Clusters are independent (each
  // registration draws from its own seeded generator), so the workers' order changes nothing.
  struct Outcome {
    bool done = false;
    ClusterReport report;
    std::optional<LocalizedObject> object;
    int model = -1;  // the registered object's model
  };
  const std::size_t n = r.seg.clusters.size();
  std::vector<Outcome> outcomes(n);
  auto work = [&](std::size_t k) {
    Outcome& out = outcomes[k];
    PointCloud part;
    for (int i : r.seg.clusters[k]) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    Vec3 c = Vec3::Zero();
    for (const auto& p : part.points) c += p;
    c /= static_cast<double>(part.points.size());
    ClusterReport cj{static_cast<int>(k), part.points.size(), c, {}};
    // Known models first: the best accepted fit.
    RegistrationResult best;
    PoseCheck best_check;
    const CloudModel* best_model = nullptr;
    bool best_open = false;
    std::vector<RegistrationAttempt>& tried = cj.registration;
    const double part_diagonal = diagonal(part);
    std::optional<RegistrationModel> part_prepared;
    std::optional<ClusterExtent> part_extent;  // on the table, once for every model tried on it
    std::optional<Table> table;                 // … and the table under it
    if (r.seg.status == TabletopResult::Status::Ok) table.emplace(r.seg.plane, part);
    for (const auto& m : models) {
      // A cluster far smaller or larger than the model is not it (a view shows at least a third of it).
      const double ratio = part_diagonal / std::max(m.diagonal, 1e-9);
      if (ratio < 0.3 || ratio > 1.5) {
        tried.push_back({m.name, false, true, 0.0, 0.0, 0.0, 0.0, "size does not match (cluster / model extent " + std::to_string(ratio) + ")", false, {}, Transform::Identity(), false});
        continue;
      }
      const std::size_t mi = static_cast<std::size_t>(&m - models.data());
      // Nor can so few points cover the model's share: a scene point covers the model's points within the
      // inlier distance, at most ~9 of its 3 mm samples.
      if (static_cast<double>(part.points.size()) * 9.0 < registration.min_coverage * static_cast<double>(m.cloud.points.size())) {
        tried.push_back({m.name, false, true, 0.0, 0.0, 0.0, 0.0,
                         "too few points (" + std::to_string(part.points.size()) + ") to show " + std::to_string(static_cast<int>(100 * registration.min_coverage)) +
                             " % of the model",
                         false, {}, Transform::Identity(), false});
        continue;
      }
      const RegistrationModel& rm = *prepared[mi];
      if (!part_prepared) part_prepared.emplace(part, registration);  // the cluster's features, once for every model
      // Before the fine ICP, a coarse pose whose model points stand more than 2 cm in front of what the
      // sensor saw on a quarter of their observable rays is refused: at the end a pose may do so on 5 % at
      // 6 mm + 6 mm·r², and a coarse pose that will refine to a true one is within about a centimetre.
      RegistrationOptions ro = registration;
      ro.plausible = [&view, cv = coarseViewOf(m)](const Transform& T) {
        PoseCheckOptions loose;
        loose.tolerance = 0.02;
        const PoseCheck c = cv->check(view, T, loose);
        return !(c.violating >= 10 && c.violating > 0.25 * (c.supported + c.violating));
      };
      RegistrationResult reg = registerModel(rm, *part_prepared, ro);
      RegistrationAttempt a{m.name, reg.ok, false, reg.fitness, reg.coverage, reg.inlier_rmse, reg.seconds, reg.reason, false, {}, reg.T_scene_model, false};
      // A fit is only a hypothesis: the placed model must also be what the sensor saw. Every refined
      // hypothesis that fits is checked against the view, best fit first; when none is confirmed, more
      // coarse hypotheses are drawn once (a box's faces and a can's ends fit several ways).
      const PoseVerifier* verifier = verifiers[mi].get();
      auto confirm = [&](const RegistrationResult& rr) {
        for (RegistrationCandidate h : rr.candidates) {
          bool open_turn = false;
          if (h.fitness < registration.min_fitness || h.coverage < registration.min_coverage) continue;
          PoseCheck c = verifier->check(view, h.T_scene_model);
          // A confirmed pose of a model nearly of revolution: the view decides the turn about its axis, or
          // says it cannot. Any confirmed pose the view faults in places is nudged to where it fits better.
          if (c.ok())
            if (const auto sym = symmetryOf(m); sym->near_axis)
              open_turn = turnToView(rm, *sym->near_axis, part, view, *verifier, registration, table ? &*table : nullptr, h, c);
          if (faulted(c)) nudgeToView(rm, m.mesh->centerOfMass(), axes[mi], part, view, *verifier, registration, h, c);
          if (c.ok() && table)
            if (const double low = restOnTable(rm, *table, part, view, *verifier, registration, h, c); low < -kMaxSink) {
              c.status = PoseCheckStatus::InsideSupport;
              c.reason = "the model would sink " + std::to_string(static_cast<int>(std::lround(-1e3 * low))) + " mm into the table";
            }
          const bool first = !a.checked;
          a.checked = true;
          if (c.ok() || first || (!a.check.ok() && c.confidence > a.check.confidence)) {
            a.check = c;
            a.T_camera_object = h.T_scene_model, a.fitness = h.fitness, a.coverage = h.coverage, a.inlier_rmse = h.inlier_rmse;
          }
          if (c.ok()) {
            a.open_turn = open_turn;
            return true;
          }
        }
        return false;
      };
      bool confirmed = confirm(reg);
      // More coarse hypotheses only where one fitted and the view refuted it (a fit of the wrong way round).
      if (!confirmed && a.checked) {
        RegistrationOptions more = ro;
        more.hypotheses = 6;
        more.seed = registration.seed + 101;
        const RegistrationResult again = registerModel(rm, *part_prepared, more);
        a.seconds += again.seconds;
        confirmed = confirm(again);
      }
      if (!confirmed && table && !part_extent) part_extent.emplace(part, *table);
      if (!confirmed && table && fitsResting(uprightOf(m), *part_extent)) {
        // Resting on the table, upright: hypotheses features cannot give (flat faces, thin objects).
        const auto t_plane = std::chrono::steady_clock::now();
        RegistrationResult upright;
        upright.candidates = registerOnPlane(rm, part, r.seg.plane, registration);
        a.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_plane).count();
        confirmed = confirm(upright);
      }
      // Resting on another face (a box on its side, a bottle lying down): the same, the model turned onto
      // each face whose extent there the cluster fits, largest face first.
      if (!confirmed && resting_faces && table)
        for (const ModelCache::Rest& rest : restsFor(m)) {
          if (confirmed) break;
          if (!fitsResting(rest, *part_extent)) continue;
          const auto t_rest = std::chrono::steady_clock::now();
          RegistrationResult rested;
          rested.candidates = registerOnPlane(rm, part, r.seg.plane, registration, rest.rotation, 1);
          a.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_rest).count();
          confirmed = confirm(rested);
        }
      a.ok = confirmed;
      if (a.checked && !a.ok) a.reason = a.check.reason;
      if (a.ok) a.reason.clear();
      if (a.ok && (!best_model || a.fitness > best.fitness))
        best.T_scene_model = a.T_camera_object, best.fitness = a.fitness, best.inlier_rmse = a.inlier_rmse, best_check = a.check, best_model = &m, best_open = a.open_turn;
      tried.push_back(std::move(a));
    }
    LocalizedObject o;
    o.cluster = static_cast<int>(k);
    if (best_model) {
      o.id = o.name = best_model->name;
      o.mesh = best_model->mesh;
      o.mesh_path = best_model->file;
      o.T_camera_object = best.T_scene_model;
      o.source = "registration";
      o.fitness = best.fitness;
      o.inlier_rmse = best.inlier_rmse;
      o.confidence = best_check.confidence;
      o.symmetry = symmetryOf(*best_model);
      if (best_open) {
        // The view leaves the turn about the near axis open: the pose is one up to turns about it.
        ModelSymmetry open = *o.symmetry;
        open.axes.insert(open.axes.begin(), *open.near_axis);
        open.rotations = {Mat3::Identity()};
        open.open_in_view = true;
        o.symmetry = std::make_shared<const ModelSymmetry>(std::move(open));
      } else if (const SymmetryKind kind = o.symmetry->kind(); kind == SymmetryKind::Discrete || (kind == SymmetryKind::Continuous && compactOf(*best_model))) {
        // A turn the view and the fit support about as well as the pose (the view's score within 2 % of
        // the pose's supported rays, the fit within kFitSlack): the view cannot tell the two apart, and
        // the report says so.
        // - A model with a discrete symmetry (a box, a brick): a turn by one of its near-symmetries (its
        //   symmetries when a tenth of its surface may break them): the pose is one up to those.
        // - A nearly round model of revolution (an apple, compactOf): its axis tilted 5°, 10°, 20° and 30°
        //   four ways, each staying tilted by half that once polished: the largest such tilt is how far the
        //   axis is open in this view (ModelSymmetry::axis_open).
        // Only for models with a symmetry: the near ones take another detection, and a model with none
        // (the milk carton) would pay it at every first find.
        const std::size_t bi = static_cast<std::size_t>(best_model - models.data());
        const int floor = viewScore(best_check) - std::max(5, best_check.supported / 50);
        // The turned pose polished by ICP first (the pivot is fitted, and a few millimetres off it the
        // turned pose would fit worse than it can); nothing when the view or the fit tell it apart, or it
        // sinks into the table; else how far it turned the given axis (0 without one), rad.
        auto asWell = [&](const Mat3& S, const Vec3& pivot, const SymmetryAxis* axis, double min_tilt = 0.0) -> std::optional<double> {
          Transform turn = Transform::Identity();
          turn.linear() = S;
          turn.translation() = pivot - S * pivot;
          const RegistrationCandidate h = refinePose(*prepared[bi], part, best.T_scene_model * turn, registration);
          if (table && table->lowest(*prepared[bi], h.T_scene_model) < -kMaxSink) return std::nullopt;
          double tilted = 0.0;
          if (axis) {
            const Vec3 was = best.T_scene_model.linear() * axis->axis, now = h.T_scene_model.linear() * axis->axis;
            tilted = std::acos(std::clamp(was.dot(now), -1.0, 1.0));
            if (tilted < min_tilt) return std::nullopt;  // it came back
          }
          const PoseCheck c = verifiers[bi]->check(view, h.T_scene_model);
          if (!(c.ok() && viewScore(c) >= floor && h.fitness >= best.fitness - kFitSlack)) return std::nullopt;
          return tilted;
        };
        if (kind == SymmetryKind::Discrete) {
          const auto near = nearSymmetryOf(*best_model);
          bool ambiguous = false;
          if (near->kind() == SymmetryKind::Discrete && near->rotations.size() > o.symmetry->rotations.size()) {
            Vec3 pivot = Vec3::Zero();  // the point the near-symmetries leave in place: their axes' mean point
            for (const SymmetryAxis& ax : near->axes) pivot += ax.point;
            pivot /= static_cast<double>(near->axes.size());
            for (const Mat3& S : near->rotations) {
              if (ambiguous) break;
              if (std::any_of(o.symmetry->rotations.begin(), o.symmetry->rotations.end(),
                              [&](const Mat3& R) { return Eigen::AngleAxisd(R.transpose() * S).angle() < 2.0 * M_PI / 180.0; }))
                continue;  // a symmetry already
              ambiguous = asWell(S, pivot, nullptr).has_value();
            }
          }
          if (ambiguous) {
            ModelSymmetry open = *near;
            open.open_in_view = true;
            o.symmetry = std::make_shared<const ModelSymmetry>(std::move(open));
          }
        } else {
          const SymmetryAxis& ax = *o.symmetry->continuousAxis();
          const Vec3 u = ax.axis.unitOrthogonal(), w = ax.axis.cross(u);
          double open_tilt = 0.0;
          for (const double tilt : {5.0 * M_PI / 180.0, 10.0 * M_PI / 180.0, 20.0 * M_PI / 180.0, 30.0 * M_PI / 180.0})
            for (const Vec3& d : {u, w, Vec3(-u), Vec3(-w)})
              if (const auto t = asWell(Eigen::AngleAxisd(tilt, d).toRotationMatrix(), ax.point, &ax, 0.5 * tilt)) open_tilt = std::max(open_tilt, *t);
          if (open_tilt > 0.0) {
            ModelSymmetry open = *o.symmetry;
            open.open_in_view = true;
            open.axis_open = open_tilt;
            o.symmetry = std::make_shared<const ModelSymmetry>(std::move(open));
          }
        }
      }
      out.object = std::move(o);
      out.model = static_cast<int>(best_model - models.data());
    } else if (unknown_as_hull) {
      // Reconstructed: the cluster's convex hull, in a frame at its centroid.
      // A single view shows one side: the hull of the seen points and their drop onto the table (the
      // object stands on it, and nothing the sensor saw lies under it) completes the hidden side.
      std::vector<Vec3> local;
      const bool extrude = r.seg.status == TabletopResult::Status::Ok;
      const Vec3 n = r.seg.plane.normal.normalized();
      for (const auto& p : part.points) {
        local.push_back(p - c);
        if (extrude) local.push_back(p - r.seg.plane.signedDistance(p) / r.seg.plane.normal.norm() * n - c);
      }
      o.completion = extrude ? "extruded_to_table" : "";
      o.id = "cluster_" + std::to_string(k);
      o.name = "unknown";
      o.mesh = std::make_shared<const Mesh>(convexHullMesh(local));
      o.T_camera_object = makeTransform(c, Mat3::Identity());
      o.source = "reconstructed";
      o.reconstructed = true;
      out.object = std::move(o);
    }
    out.report = std::move(cj);
    out.done = true;
  };
  // Workers take the clusters in order; `stop` is asked before each (steps: the clusters started, and
  // the objects found so far). An exception stops the other workers and is rethrown here, the first
  // cluster's first.
  const std::size_t workers = std::min<std::size_t>(n, threads > 0 ? static_cast<std::size_t>(threads) : std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::atomic<int> found{0};
  std::atomic<bool> halt{false};
  std::mutex lock;
  std::vector<std::exception_ptr> errors(n);
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= n || halt) return;
      {
        const std::lock_guard<std::mutex> hold(lock);
        if (const StopReason why = stop.why({static_cast<long>(k), found.load()}); why != StopReason::None) {
          if (r.stopped == StopReason::None) r.stopped = why;
          halt = true;
          return;
        }
      }
      try {
        work(k);
        if (outcomes[k].object) ++found;
      } catch (...) {
        errors[k] = std::current_exception();
        halt = true;
      }
    }
  };
  if (workers <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  // One object seen as two clusters (split where a depth edge cut it): two registrations of one model
  // whose placed centres lie within a third of its extent are one object, reported once, for the earlier
  // cluster. Its pose is refined on both clusters' points and checked again (when the view refutes that
  // joint pose, it starts from the one of the two the view confirms better), and nudged by the view on
  // both. The later cluster's attempt becomes a rejection that names the earlier one.
  auto pointsOf = [&](std::size_t k) {
    PointCloud p;
    for (int i : r.seg.clusters[k]) p.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
    return p;
  };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n && outcomes[a].object && outcomes[a].model >= 0; ++b) {
      Outcome &A = outcomes[a], &B = outcomes[b];
      if (!B.object || B.model != A.model) continue;
      const CloudModel& m = models[static_cast<std::size_t>(A.model)];
      const Vec3 c = m.mesh->centerOfMass();
      if ((A.object->T_camera_object * c - B.object->T_camera_object * c).norm() > m.diagonal / 3.0) continue;
      PointCloud both = pointsOf(a);
      for (const Vec3& p : pointsOf(b).points) both.points.push_back(p);
      const RegistrationModel& rm = *prepared[static_cast<std::size_t>(A.model)];
      const PoseVerifier& verifier = *verifiers[static_cast<std::size_t>(A.model)];
      const Transform start = A.object->confidence >= B.object->confidence ? A.object->T_camera_object : B.object->T_camera_object;
      RegistrationCandidate h = refinePose(rm, both, start, registration);
      PoseCheck check = verifier.check(view, h.T_scene_model);
      if (!check.ok() || h.fitness < registration.min_fitness) {
        // The joint pose refuted: start from the pose of the two the view confirms better, measured on both.
        h = measurePose(rm, both, B.object->confidence > A.object->confidence ? B.object->T_camera_object : A.object->T_camera_object, registration);
        check = verifier.check(view, h.T_scene_model);
      }
      // Seen whole at last: the view refines it on both parts, as each part's was.
      if (faulted(check)) nudgeToView(rm, c, axes[static_cast<std::size_t>(A.model)], both, view, verifier, registration, h, check);
      if (check.ok()) {
        A.object->T_camera_object = h.T_scene_model, A.object->fitness = h.fitness, A.object->inlier_rmse = h.inlier_rmse;
        A.object->confidence = check.confidence;
        for (RegistrationAttempt& t : A.report.registration)
          if (t.ok && t.model == m.name) t.T_camera_object = h.T_scene_model, t.check = check, t.fitness = h.fitness, t.coverage = h.coverage;
      } else if (B.object->confidence > A.object->confidence) {
        A.object->T_camera_object = B.object->T_camera_object, A.object->fitness = B.object->fitness, A.object->inlier_rmse = B.object->inlier_rmse;
        A.object->confidence = B.object->confidence;
      }
      for (RegistrationAttempt& t : B.report.registration)
        if (t.ok && t.model == m.name) t.ok = false, t.reason = "the same object as cluster " + std::to_string(a) + " (its other part)";
      B.object.reset();
      B.model = -1;
    }
  for (Outcome& o : outcomes) {
    if (!o.done) continue;
    r.clusters.push_back(std::move(o.report));
    if (o.object) r.objects.push_back(std::move(*o.object));
  }
  return r;
}

}  // namespace eigengrasp
