// Speed of the foundation: FK, closest point, rays, collision and auto-grasp (docs/PERFORMANCE.md).
// Run: build/bench/bench_core --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <random>

#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/robot_description.hpp"
#include "eigengrasp/hand/auto_grasp.hpp"

using namespace eigengrasp;

namespace {
const std::string kData = EIGENGRASP_DATASETS_DIR;

std::shared_ptr<const Mesh> mug() {
  static const auto m = std::make_shared<const Mesh>(loadMesh(kData + "/objects/mug/mesh.obj").mesh);
  return m;
}

// Points within `spread` of the mug's surface: a vertex pushed along its normal by a random amount.
std::vector<Vec3> pointsNearMug(double spread, int n) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::size_t> pick(0, mug()->numVertices() - 1);
  std::uniform_real_distribution<double> offset(-spread, spread);
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    const std::size_t v = pick(rng);
    points.push_back(mug()->vertices()[v] + offset(rng) * mug()->vertexNormals()[v]);
  }
  return points;
}
}  // namespace

static void BM_ForwardKinematics_Human20(benchmark::State& state) {
  const KinematicTree tree = loadUrdf(kData + "/hands/human20/human20.urdf");
  KinematicData data = tree.makeData();
  Eigen::VectorXd q = 0.5 * (tree.lowerLimits() + tree.upperLimits());
  for (auto _ : state) {
    tree.forwardKinematics(q, data);
    benchmark::DoNotOptimize(data.T_root_link.back());
    q[1] += 1e-9;
  }
}
BENCHMARK(BM_ForwardKinematics_Human20);

static void BM_ForwardKinematics_Shadow(benchmark::State& state) {
  const KinematicTree tree = loadMjcf(kData + "/hands/shadow/right_hand.xml");
  KinematicData data = tree.makeData();
  Eigen::VectorXd q = 0.5 * (tree.lowerLimits() + tree.upperLimits());
  for (auto _ : state) {
    tree.forwardKinematics(q, data);
    benchmark::DoNotOptimize(data.T_root_link.back());
  }
}
BENCHMARK(BM_ForwardKinematics_Shadow);

// Closest point on the 16k-triangle mug. Arg 0: unbounded radius; arg N: radius N mm.
static void BM_ClosestPoint_Mug16k(benchmark::State& state) {
  Scene scene;
  const int body = scene.addBody(mug());
  const auto points = pointsNearMug(0.02, 4096);
  const double radius = state.range(0) == 0 ? std::numeric_limits<double>::infinity() : state.range(0) * 1e-3;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scene.closestPoint(points[i++ & 4095], body, radius));
  }
  state.SetLabel(std::to_string(mug()->numFaces()) + " triangles, points within 2 cm of the surface");
}
BENCHMARK(BM_ClosestPoint_Mug16k)->Arg(0)->Arg(5)->Arg(20);

// Points within 1 mm of the surface (contact queries). Arg: radius in mm (0: unbounded).
static void BM_ClosestPoint_Mug16k_Near(benchmark::State& state) {
  Scene scene;
  const int body = scene.addBody(mug());
  const auto points = pointsNearMug(0.001, 4096);
  const double radius = state.range(0) == 0 ? std::numeric_limits<double>::infinity() : state.range(0) * 1e-3;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(scene.closestPoint(points[i++ & 4095], body, radius));
}
BENCHMARK(BM_ClosestPoint_Mug16k_Near)->Arg(0)->Arg(2);

static void BM_RayPacket_Mug16k(benchmark::State& state) {
  Scene scene;
  scene.addBody(mug());
  scene.commit();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  std::vector<Ray> rays(1024);
  for (auto& r : rays) {
    r.origin = Vec3(u(rng), -0.3, 0.04 + u(rng));
    r.direction = Vec3(0, 1, 0);
  }
  std::vector<RayHit> hits(rays.size());
  for (auto _ : state) {
    scene.castRays(rays, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rays.size()));
}
BENCHMARK(BM_RayPacket_Mug16k);

namespace {
struct MugGrasp {
  HandModel hand = HandModel::load(kData + "/hands/human20/hand.yaml");
  HandScene hs = HandScene::build(hand, mug(), Transform::Identity(), false);
  HandState start{hand};
  explicit MugGrasp(bool fully_open = false) {
    // The demo's pre-grasp: open hand (EG1 = -2), approaching along +y, 1 cm before the mug.
    start.setAmplitudes(Eigen::Vector2d(-2.0, 0.0));
    if (fully_open) start.setPosture(hand.openPosture());
    const Vec3 z = Vec3::UnitY();
    const RayHit hit = hs.scene.castRay({mug()->centerOfMass() - z, z, 0.0, 2.0}, hs.object);
    start.setPalmPose(frameFromZAxis(hit.point - 0.01 * z, z) * hand.T_palm_approach().inverse());
  }
};
}  // namespace

// Arg 0: the demo's pre-grasp (EG1 = -2); arg 1: every closing joint at its open limit (longer closing).
static void BM_AutoGrasp_Human20_Mug(benchmark::State& state) {
  MugGrasp g(state.range(0) == 1);
  AutoGraspResult r;
  for (auto _ : state) {
    HandState s = g.start;
    r = autoGrasp(s, g.hs);
    benchmark::DoNotOptimize(r.contacts.data());
  }
  state.counters["contacts"] = static_cast<double>(r.contacts.size());
  state.counters["iterations"] = r.iterations;
  state.counters["queries"] = r.distance_queries;
}
BENCHMARK(BM_AutoGrasp_Human20_Mug)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The part of auto-grasp that proves the start is collision-free (exact Scene::collide per link).
static void BM_AutoGrasp_StartCheck_Human20_Mug(benchmark::State& state) {
  MugGrasp g;
  AutoGraspOptions one;
  one.max_iterations = 1;
  for (auto _ : state) {
    HandState s = g.start;
    benchmark::DoNotOptimize(autoGrasp(s, g.hs, one).iterations);
  }
}
BENCHMARK(BM_AutoGrasp_StartCheck_Human20_Mug)->Unit(benchmark::kMillisecond);

static void BM_Collide_Link_Mug(benchmark::State& state) {
  MugGrasp g;
  HandState s = g.start;
  autoGrasp(s, g.hs);
  g.hs.update(s);
  for (auto _ : state) {
    double d = 0;
    for (int body : g.hs.link_bodies)
      if (body >= 0) d += g.hs.scene.collide(body, g.hs.object).penetration_depth;
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel("all 21 links against the mug, closed grasp");
}
BENCHMARK(BM_Collide_Link_Mug)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
