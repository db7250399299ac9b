// Single-view localisation of YCB objects on a table (issue 18): a Kinect-like view rendered with
// Embree, then `localizeCloud` with the scene's models, and every reported pose held against the truth.
//
// The generator: 1–3 YCB objects (google_16k meshes, standing as scanned, random yaw, apart) on a table;
// a 640 × 480 pinhole camera (f = 525 px) 0.6–0.9 m away, 35–60° above the table, looking at its
// centre. Depth noise σ(z) = k·z² with k drawn in 1–3 mm/m² per scene; dropouts where the ray grazes the
// surface (over 78° from its normal), at depth edges (a neighbour 3 cm nearer or farther, or missing,
// with probability 0.7) and in the projector's shadow (a projector 7.5 cm to the camera's right).
//
// A reported pose is correct when the model's centre (of mass; of a symmetric model, the point its
// symmetry leaves in place) is within 5 mm of the truth's and the
// rotation within 5° up to the symmetry the output reports, and the placed model's surface lies within
// 2 mm of the true one on average (ADD-S, which holds the reported symmetry against the true surface: a
// symmetry is a turn that moves the surface by no more than that); any other reported pose is wrong.
//
// Run: build/bench/single_view [--seeds N] [--objects a,b,...] [--scene P/S] [--poses upright|stable] [--noise K_MM] [-v]
//   (--poses stable: each object rests on a face of its convex hull drawn by area, centre of mass over it)
//   (default: every YCB object in ../shared/data, 2 scenes each, the noise drawn per scene)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/grasp_wrench_space.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/pipelines/localize_cloud.hpp"
#include "eigengrasp/perception/symmetry.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
struct Model {
  std::string name;
  CloudModel cloud_model;
  double base = 0.0;  // the mesh's lowest z: it stands on the table there
  // --poses stable: the faces of its convex hull it can rest on (the centre of mass above the face) as
  // the rotation that turns the face's outward normal down, each with its share of the hull's area.
  std::vector<RestingPose> rests;
};

double diagonalOf(const PointCloud& pc) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const auto& p : pc.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

struct Placed {
  int model;
  Transform T_world_object;
};

// The view: camera frame (x right, y down, z forward), viewpoint at the origin.
PointCloud render(const std::vector<Model>& models, const std::vector<Placed>& placed, const Transform& T_world_camera, double k_noise, std::mt19937_64& rng) {
  Scene scene;
  scene.addBody(std::make_shared<const Mesh>(makeBox(Vec3(1.5, 1.5, 0.02)).transformed(makeTransform(Vec3(0, 0, -0.01), Mat3::Identity()))), Transform::Identity(), "table");
  for (const Placed& p : placed) scene.addBody(models[static_cast<std::size_t>(p.model)].cloud_model.mesh, p.T_world_object, models[static_cast<std::size_t>(p.model)].name);
  scene.commit();
  constexpr int W = 640, H = 480;
  constexpr double f = 525.0, cx = 319.5, cy = 239.5;
  std::vector<Ray> rays(W * H);
  std::vector<Vec3> dirs(W * H);
  const Vec3 origin = T_world_camera.translation();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Vec3 d = Vec3((u - cx) / f, (v - cy) / f, 1.0).normalized();
      dirs[static_cast<std::size_t>(v * W + u)] = d;
      rays[static_cast<std::size_t>(v * W + u)] = {origin, T_world_camera.linear() * d, 0.0, 5.0};
    }
  std::vector<RayHit> hits(rays.size());
  scene.castRays(rays, hits);
  std::vector<double> z(rays.size(), std::nan(""));
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (hits[i].hit && std::abs(rays[i].direction.dot(hits[i].normal)) >= std::cos(78.0 * M_PI / 180.0)) z[i] = hits[i].t * dirs[i].z();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Vec3 projector = T_world_camera * Vec3(0.075, 0.0, 0.0);
  PointCloud cloud;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * W + u);
      if (std::isnan(z[i])) continue;
      bool edge = false;
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const double zn = z[static_cast<std::size_t>(vv * W + uu)];
        edge = edge || std::isnan(zn) || std::abs(zn - z[i]) > 0.03;
      }
      if (edge && u01(rng) < 0.7) continue;
      const Vec3 point = origin + hits[i].t * rays[i].direction;
      const Vec3 to = point - projector;
      const RayHit shadow = scene.castRay({projector, to.normalized(), 0.0, to.norm() - 2e-3});
      if (shadow.hit) continue;
      const double sigma = 1e-3 * k_noise * z[i] * z[i];
      const double zn = z[i] + sigma * n01(rng);
      cloud.points.push_back(dirs[i] * (zn / dirs[i].z()));
    }
  return cloud;
}

// Mean distance of the model's samples, placed at T, to the model's surface at the truth (ADD-S).
double adds(const Model& m, const Transform& T, const Transform& T_true) {
  Scene s;
  const int b = s.addBody(m.cloud_model.mesh, T_true, m.name);
  s.commit();
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < m.cloud_model.cloud.points.size(); i += 7, ++n) sum += s.closestPoint(T * m.cloud_model.cloud.points[i], b, 1.0).distance;
  return n ? sum / n : 0.0;
}
// Unknown objects (--hulls HAND): the scene's first object planned on its completed hull (the cluster's
// points and their drop onto the table, localizeCloud's) and on its true mesh, 1 s each, the table a
// support plane; the hull's first grasp then placed on the true object at its true pose, from its
// pre-grasp, closed (autoGrasp) and its ε measured there.
struct HullStudy {
  int scenes = 0, no_hull = 0, on_hull = 0, on_mesh = 0, transferred = 0, transfer_collides = 0, transfer_closure = 0;
  double hull_s = 0.0, mesh_s = 0.0;
  static std::optional<PlannedGrasp> plan(const HandModel& hand, const std::shared_ptr<const Mesh>& mesh, const Transform& T_world_frame, double& seconds) {
    PlannerOptions o;
    o.max_grasps = 1;
    o.support_planes.push_back({T_world_frame.linear().transpose() * Vec3::UnitZ(), -T_world_frame.translation().z()});
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult r = GraspPlanner(hand, mesh, o).plan({}, TerminationCondition::timeBudget(1.0));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.grasps.empty()) return std::nullopt;
    return r.grasps.front();
  }
  void run(const HandModel& hand, const PointCloud& cloud, const std::string& name, const Mesh& truth_mesh, const Transform& T_world_object,
           const Transform& T_world_camera, bool verbose) {
    ++scenes;
    const CloudObjects found = localizeCloud(cloud, {}, true);
    const Vec3 centre = T_world_camera.inverse(Eigen::Isometry) * (T_world_object * truth_mesh.centerOfMass());
    const LocalizedObject* hull = nullptr;
    for (const LocalizedObject& o : found.objects)
      if ((o.T_camera_object.translation() - centre).norm() < 0.05 && (!hull || (o.T_camera_object.translation() - centre).norm() < (hull->T_camera_object.translation() - centre).norm()))
        hull = &o;
    if (!hull) {
      ++no_hull;
      return;
    }
    const Transform T_world_hull = T_world_camera * hull->T_camera_object;
    const std::optional<PlannedGrasp> g = plan(hand, hull->mesh, T_world_hull, hull_s);
    const auto mesh = std::shared_ptr<const Mesh>(std::shared_ptr<const Mesh>{}, &truth_mesh);
    const bool mesh_ok = plan(hand, mesh, T_world_object, mesh_s).has_value();
    on_mesh += mesh_ok;
    if (!g) {
      if (verbose) std::printf("  %s: no grasp on the hull (the mesh: %s)\n", name.c_str(), mesh_ok ? "found" : "none");
      return;
    }
    ++on_hull;
    // The hull's grasp on the true object.
    HandState state(hand);
    state.setPosture(g->pre_grasp);
    state.setPalmPose(T_world_object.inverse(Eigen::Isometry) * T_world_hull * g->T_object_palm);
    const HandScene hs = HandScene::build(hand, mesh, Transform::Identity(), false);
    ++transferred;
    if (penetratingLink(state, hs) >= 0) {
      ++transfer_collides;
      if (verbose) std::printf("  %s: the hull's grasp collides with the true object\n", name.c_str());
      return;
    }
    const AutoGraspResult r = centerOnObject(state, hs, autoGrasp(state, hs), {});
    std::vector<WrenchContact> wc;
    for (const auto& c : r.contacts) wc.push_back({c.point, c.normal, c.mu, c.torsion});
    const GraspQuality q = evaluateGrasp(wc, 8, truth_mesh.centerOfMass(), truth_mesh.maxRadius());
    transfer_closure += q.force_closure;
    if (verbose) std::printf("  %s: hull ε %.3f; on the true object %s, ε %.3f\n", name.c_str(), g->quality.epsilon, q.force_closure ? "force closure" : "no closure", q.epsilon);
  }
  void print(const std::string& hand) const {
    std::printf("\ncompleted hulls, %s, 1 s a plan, %d scenes (%d without a hull near the object):\n", hand.c_str(), scenes, no_hull);
    std::printf("| planned on | grasp found | mean plan time |\n|---|---|---|\n");
    std::printf("| the completed hull | %d / %d | %.0f ms |\n", on_hull, scenes - no_hull, 1e3 * hull_s / std::max(1, scenes - no_hull));
    std::printf("| the true mesh | %d / %d | %.0f ms |\n", on_mesh, scenes - no_hull, 1e3 * mesh_s / std::max(1, scenes - no_hull));
    std::printf("the hull's grasps on the true object: %d of %d in force closure after closing, %d collide with it at the pre-grasp\n", transfer_closure, transferred,
                transfer_collides);
  }
};
}  // namespace

int main(int argc, char** argv) {
  int seeds = 2;
  double noise = -1.0;
  bool verbose = false;
  std::string hulls_hand;  // --hulls HAND: plan on each scene's completed hull and on the true mesh
  std::vector<std::string> names;
  int only_primary = -1, only_seed = -1;  // --scene P/S: just that scene (as numbered in -v)
  bool stable = false;                    // --poses stable: each object on a random stable face, not as scanned
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--seeds" && a + 1 < argc) seeds = std::atoi(argv[++a]);
    else if (s == "--noise" && a + 1 < argc) noise = std::atof(argv[++a]);
    else if (s == "-v") verbose = true;
    else if (s == "--poses" && a + 1 < argc && (std::string(argv[a + 1]) == "stable" || std::string(argv[a + 1]) == "upright")) stable = std::string(argv[++a]) == "stable";
    else if (s == "--scene" && a + 1 < argc && std::sscanf(argv[a + 1], "%d/%d", &only_primary, &only_seed) == 2) ++a;
    else if (s == "--hulls" && a + 1 < argc) hulls_hand = argv[++a];
    else if (s == "--objects" && a + 1 < argc) {
      std::stringstream ss(argv[++a]);
      for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
    } else {
      std::fprintf(stderr, "single_view: unknown argument '%s' (--seeds N --objects a,b --scene P/S --poses upright|stable --noise K_MM --hulls HAND -v)\n", s.c_str());
      return 2;
    }
  }
  if (seeds < 0 || seeds > 1000) {
    std::fprintf(stderr, "single_view: --seeds must be in [1, 1000]\n");
    return 2;
  }
  const fs::path ycb = fs::path(EIGENGRASP_SHARED_DATA) / "ycb-elpis/ycb";
  if (!fs::is_directory(ycb)) {
    std::printf("single_view: skipped: no YCB set at %s\n", ycb.string().c_str());
    return 0;
  }
  if (names.empty()) {
    for (const auto& e : fs::directory_iterator(ycb))
      if (fs::exists(e.path() / "google_16k/textured.obj")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
  }
  std::vector<Model> models;
  for (const std::string& n : names) {
    Model m;
    m.name = n;
    const fs::path file = ycb / n / "google_16k/textured.obj";
    auto mesh = std::make_shared<const Mesh>(loadMesh(file).mesh);
    PointCloud samples = sampleSurface(*mesh, 0.003);
    const double diag = diagonalOf(samples);
    m.base = mesh->bounds().min.z();
    if (stable) m.rests = restingPoses(*mesh);
    m.cloud_model = CloudModel{n, file, std::move(samples), mesh, diag, std::make_shared<const PoseVerifier>(mesh), false, nullptr, nullptr, makeModelCache()};
    const auto ts = std::chrono::steady_clock::now();
    m.cloud_model.symmetry = std::make_shared<const ModelSymmetry>(detectSymmetry(*mesh));
    m.cloud_model.registration = std::make_shared<const RegistrationModel>(m.cloud_model.cloud);
    const ModelSymmetry& sym = *m.cloud_model.symmetry;
    if (verbose) std::printf("%s: symmetry %s (%zu rotations)%s, %.0f ms\n", n.c_str(), sym.describe().c_str(), sym.rotations.size(), sym.near_axis ? ", nearly of revolution" : "", 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
    models.push_back(std::move(m));
  }
  std::optional<HandModel> hull_hand;
  if (!hulls_hand.empty()) hull_hand = HandModel::load(resolveHandFile(hulls_hand));
  HullStudy hulls;
  std::map<std::string, std::array<int, 4>> per;  // trials, correct, wrong, missed
  int trials = 0, correct = 0, wrong = 0, missed = 0;
  double seconds = 0.0;
  int scenes = 0;
  std::printf("%d objects, %d scenes each\n", static_cast<int>(models.size()), seeds);
  for (std::size_t primary = 0; primary < models.size(); ++primary)
    for (int seed = 0; seed < seeds; ++seed) {
      std::mt19937_64 rng(1000003ULL * primary + static_cast<unsigned>(seed));
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      // 1–3 objects, 22 cm apart along a line across the table, each at a random yaw.
      std::vector<int> in_scene{static_cast<int>(primary)};
      const int extra = seed % 3;
      for (int k = 0; k < extra && models.size() > 1; ++k) {
        int o;
        do o = static_cast<int>(u01(rng) * models.size()) % static_cast<int>(models.size());
        while (std::find(in_scene.begin(), in_scene.end(), o) != in_scene.end());
        in_scene.push_back(o);
      }
      std::vector<Placed> placed;
      for (std::size_t k = 0; k < in_scene.size(); ++k) {
        const Model& m = models[static_cast<std::size_t>(in_scene[k])];
        const double x = 0.22 * (static_cast<double>(k) - 0.5 * static_cast<double>(in_scene.size() - 1)) + 0.02 * (u01(rng) - 0.5);
        const Vec3 com = m.cloud_model.mesh->centerOfMass();
        Mat3 R = Eigen::AngleAxisd(2 * M_PI * u01(rng), Vec3::UnitZ()).toRotationMatrix();
        double base = m.base;  // the lowest point, set on the table
        if (stable && !m.rests.empty()) {
          // A stable face drawn by its area, then the random yaw.
          double pick = u01(rng);
          std::size_t r = 0;
          while (r + 1 < m.rests.size() && pick > m.rests[r].share) pick -= m.rests[r++].share;
          R = R * m.rests[r].rotation;
          base = std::numeric_limits<double>::infinity();
          for (const Vec3& p : m.cloud_model.mesh->vertices()) base = std::min(base, (R * p).z());
        }
        const Vec3 c = R * com;  // the centre of mass over (x, y)
        placed.push_back({in_scene[k], makeTransform(Vec3(x - c.x(), 0.02 * (u01(rng) - 0.5) - c.y(), -base), R)});
      }
      const double dist = 0.6 + 0.3 * u01(rng), elev = (35.0 + 25.0 * u01(rng)) * M_PI / 180.0, azim = 2 * M_PI * u01(rng);
      const Vec3 eye(dist * std::cos(elev) * std::cos(azim), dist * std::cos(elev) * std::sin(azim), dist * std::sin(elev));
      const Vec3 zc = (Vec3(0, 0, 0.05) - eye).normalized(), xc = zc.cross(Vec3::UnitZ()).normalized(), yc = zc.cross(xc);
      Mat3 Rc;
      Rc << xc, yc, zc;
      const Transform T_world_camera = makeTransform(eye, Rc);
      const double k = noise > 0.0 ? noise : 1.0 + 2.0 * u01(rng);
      const PointCloud cloud = render(models, placed, T_world_camera, k, rng);
      if (only_primary >= 0 && (static_cast<int>(primary) != only_primary || seed != only_seed)) continue;
      if (!hulls_hand.empty()) {
        hulls.run(*hull_hand, cloud, models[primary].name, *models[primary].cloud_model.mesh, placed.front().T_world_object, T_world_camera, verbose);
        continue;
      }
      std::vector<CloudModel> scene_models;
      for (int o : in_scene) scene_models.push_back(models[static_cast<std::size_t>(o)].cloud_model);
      const auto t0 = std::chrono::steady_clock::now();
      const CloudObjects found = localizeCloud(cloud, scene_models, false);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++scenes;
      if (verbose) {
        std::printf("scene %zu/%d: %zu points, %s; %zu clusters\n", primary, seed, cloud.points.size(), found.seg.reason.c_str(), found.clusters.size());
        for (const auto& c : found.clusters)
          for (const auto& t : c.registration) {
            std::printf("    cluster %d (%zu points): %s %s: %s\n", c.index, c.points, t.model.c_str(), t.ok ? "ok" : "rejected", t.reason.c_str());
            for (const Placed& p : placed) {
              const Model& m = models[static_cast<std::size_t>(p.model)];
              if (m.name != t.model || !t.checked) continue;
              const Transform truth = T_world_camera.inverse(Eigen::Isometry) * p.T_world_object;
              const Vec3 com = m.cloud_model.mesh->centerOfMass();
              std::printf("      against the truth: %.1f mm, %.1f°, ADD-S %.1f mm; check %d supported, %d violating, %d occluded\n",
                          1e3 * (t.T_camera_object * com - truth * com).norm(),
                          Eigen::AngleAxisd(t.T_camera_object.linear().transpose() * truth.linear()).angle() * 180 / M_PI, 1e3 * adds(m, t.T_camera_object, truth),
                          t.check.supported, t.check.violating, t.check.occluded);
              const PoseCheck at_truth = m.cloud_model.verifier->check(RangeImage(cloud), truth);
              PointCloud part;
              for (int i : found.seg.clusters[static_cast<std::size_t>(c.index)]) part.points.push_back(cloud.points[static_cast<std::size_t>(i)]);
              const RegistrationCandidate fit = measurePose(*m.cloud_model.registration, part, truth);
              std::printf("      the truth's check: %d supported, %d violating, %d occluded; fitness %.2f\n", at_truth.supported, at_truth.violating, at_truth.occluded,
                          fit.fitness);
            }
          }
      }
      const Transform T_camera_world = T_world_camera.inverse(Eigen::Isometry);
      for (const Placed& p : placed) {
        const Model& m = models[static_cast<std::size_t>(p.model)];
        auto& row = per[m.name];
        ++row[0], ++trials;
        const Transform truth = T_camera_world * p.T_world_object;
        // Each object is placed once a scene: a second report of it (a cluster split in two) is wrong
        // whatever its pose.
        const LocalizedObject* got = nullptr;
        int reports = 0;
        for (const auto& o : found.objects)
          if (o.name == m.name) got = got ? got : &o, ++reports;
        if (reports > 1) {
          row[2] += reports - 1, wrong += reports - 1;
          std::printf("  %s (scene %zu/%d, k %.1f): WRONG, reported %d times\n", m.name.c_str(), primary, seed, k, reports);
        }
        if (!got) {
          ++row[3], ++missed;
          if (verbose) std::printf("  %s (scene %zu/%d, k %.1f): not found\n", m.name.c_str(), primary, seed, k);
          continue;
        }
        // The centre: a point the reported symmetry leaves in place (its axes' point), else the centre of
        // mass (which a scan's open or uneven mesh may put off the axis).
        const Vec3 com = got->symmetry && !got->symmetry->none() ? got->symmetry->axes.front().point : m.cloud_model.mesh->centerOfMass();
        const double dt = (got->T_camera_object * com - truth * com).norm();
        // Up to the symmetry the output reports; ADD-S holds that symmetry against the true surface.
        const double dr = got->symmetry ? rotationErrorUpToSymmetry(*got->symmetry, got->T_camera_object.linear(), truth.linear())
                                        : Eigen::AngleAxisd(got->T_camera_object.linear().transpose() * truth.linear()).angle();
        const double surface = adds(m, got->T_camera_object, truth);
        if (verbose) {
          const Vec3 dw = T_world_camera.linear() * (got->T_camera_object * com - truth * com);
          std::printf("    centre off by (%.1f, %.1f, %.1f) mm in the table's frame (z up)\n", 1e3 * dw.x(), 1e3 * dw.y(), 1e3 * dw.z());
        }
        const bool ok = dt <= 0.005 && dr <= 5.0 * M_PI / 180.0 && surface <= 0.002;
        ++row[ok ? 1 : 2], ++(ok ? correct : wrong);
        if (verbose || !ok) {
          std::string open;  // an axis the view left open: by how much, and the error it forgives
          if (got->symmetry && got->symmetry->axis_open > 0.0) {
            ModelSymmetry own = *got->symmetry;
            own.axis_open = 0.0;
            open = ", axis open " + std::to_string(std::lround(got->symmetry->axis_open * 180.0 / M_PI)) + "°, " +
                   std::to_string(std::lround(rotationErrorUpToSymmetry(own, got->T_camera_object.linear(), truth.linear()) * 180.0 / M_PI)) + "° off without";
          }
          std::printf("  %s (scene %zu/%d, k %.1f): %s, %.1f mm, %.1f° (symmetry %s%s), ADD-S %.1f mm, confidence %.2f, fitness %.2f\n", m.name.c_str(), primary, seed, k,
                      ok ? "correct" : "WRONG", 1e3 * dt, dr * 180.0 / M_PI, got->symmetry ? toString(got->symmetry->kind()) : "-", open.c_str(), 1e3 * surface,
                      got->confidence, got->fitness);
        }
      }
    }
  if (!hulls_hand.empty()) {
    hulls.print(hulls_hand);
    return 0;
  }
  std::printf("\n| object | objects placed | correct | wrong pose reported as found | not found |\n|---|---|---|---|---|\n");
  for (const auto& [n, r] : per) std::printf("| %s | %d | %d | %d | %d |\n", n.c_str(), r[0], r[1], r[2], r[3]);
  std::printf("| **all** | %d | %d (%.1f %%) | %d | %d |\n", trials, correct, 100.0 * correct / std::max(trials, 1), wrong, missed);
  std::printf("\nlocalizeCloud: %.0f ms a scene (mean)\n", 1e3 * seconds / std::max(1, scenes));
  return 0;
}
