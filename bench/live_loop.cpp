// The live loop at a decoder's rates (issue 14): a simulated operator reaches for the mug, the hand
// moving towards it with a magnetic tracker's noise while the posture closes with a glove's noise, and
// the stream is replayed through `eigengrasp online --replay` in a fresh process at 30, 100 and 200 Hz.
//
// The operator: 6 reaches of 3 s, each towards a palm pose from the experiments' generative model (an
// approach direction over the mug's graspable sides, the palm facing the surface at 1 cm, a random
// roll), starting 15 cm back along the approach; the eigengrasp amplitudes go from an open preshape to
// a closed one; σ rises from 0.3 to 0.9 as the hand nears. Tracker noise 1.8 mm and 0.5° per sample,
// glove noise 5° per joint (projected onto the subspace), as in `eigengrasp experiment`.
//
// Reported per rate: the share of intents answered before the next one came, the latency from an
// intent to its first grasp (median, p95), how often consecutive answers jump between far-apart
// grasps (GraspIt!'s distanceOutsideApproach > 1 between them: > 45° or > 50 mm across the approach),
// and the CPU the planner process used (user + system over wall time, in cores).
//
// Run: build/bench/live_loop [--rates 30,100,200] [--reaches 6] [--threads 2] [--keep DIR]
#include <sys/resource.h>
#include <sys/time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/scene.hpp"
#include "eigengrasp/planning/search_space.hpp"
#include "eigengrasp/pipelines/operator_model.hpp"

using namespace eigengrasp;
using eigengrasp::bench::percentile;
namespace fs = std::filesystem;

namespace {


Transform poseOf(const nlohmann::json& j) {
  const auto& t = j["translation"];
  const auto& q = j["quaternion_wxyz"];
  Transform T = Transform::Identity();
  T.translation() = Vec3(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
  T.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>()).normalized().toRotationMatrix();
  return T;
}

// Writes the trace; returns the number of intents.
int writeTrace(const fs::path& path, double rate, int reaches, const HandModel& hand, const Mesh& mesh) {
  Scene scene;
  const int body = scene.addBody(std::make_shared<const Mesh>(mesh));
  scene.commit();
  const GraspSearchSpace space(hand, mesh.bounds());
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const EigengraspSubspace& eg = hand.eigengrasps();
  const NoiseModel& noise = noiseModel("glove");
  std::ofstream out(path);
  int seq = 0;
  double t = 0.0;
  const double dt = 1.0 / rate, reach_s = 3.0;
  for (int r = 0; r < reaches; ++r) {
    // Where the reach ends (the experiments' generative model, 1 cm before the surface), and a preshape
    // that closes from open to a grasp on the way.
    const Transform end_palm = approachPalm(hand, mesh, scene, body, 0.01, 0.01, rng);
    const Vec3 approach = (end_palm * hand.T_palm_approach()).linear().col(2);
    Eigen::VectorXd open(eg.dimension()), closed(eg.dimension());
    for (int k = 0; k < eg.dimension(); ++k) {
      const double lo = eg.amplitudeMin()[k], hi = eg.amplitudeMax()[k];
      open[k] = lo + 0.3 * (hi - lo);
      closed[k] = lo + (0.45 + 0.3 * u01(rng)) * (hi - lo);
    }
    const int n = static_cast<int>(reach_s * rate);
    for (int i = 0; i < n; ++i, t += dt) {
      const double s = static_cast<double>(i) / (n - 1);  // 0 → 1 along the reach
      Transform palm = end_palm;
      palm.translation() -= (0.15 * (1.0 - s)) * approach;  // 15 cm back along the approach, closing in
      const OperatorInput in = measure(hand, space, palm, open + s * (closed - open), noise, rng);
      const Eigen::Quaterniond q(in.T_object_palm.linear());
      nlohmann::json j;
      j["seq"] = ++seq;
      j["t"] = t;
      j["wrist"] = {{"translation", {in.T_object_palm.translation().x(), in.T_object_palm.translation().y(), in.T_object_palm.translation().z()}},
                    {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
      j["amplitudes"] = std::vector<double>(in.amplitudes.data(), in.amplitudes.data() + in.amplitudes.size());
      j["confidence"] = 0.3 + 0.6 * s;
      out << j.dump() << '\n';
    }
  }
  return seq;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> rates{30, 100, 200};
  int reaches = 6, threads = 2;
  std::string keep;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rates") && i + 1 < argc) {
      rates.clear();
      std::stringstream in(argv[++i]);
      for (std::string x; std::getline(in, x, ',');) rates.push_back(std::atof(x.c_str()));
    } else if (!std::strcmp(argv[i], "--reaches") && i + 1 < argc) reaches = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--keep") && i + 1 < argc) keep = argv[++i];
    else {
      std::fprintf(stderr, "live_loop: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  const std::string d = EIGENGRASP_DATASETS_DIR;
  const HandModel hand = HandModel::load(d + "/hands/human20/hand.yaml");
  const Mesh mug = loadMesh(d + "/objects/mug/mesh.obj").mesh;
  const fs::path dir = keep.empty() ? fs::temp_directory_path() / "eigengrasp_live_loop" : fs::path(keep);
  fs::create_directories(dir);
  std::printf("| rate | intents | answered before the next | latency median ms | p95 ms | jumps between far grasps | CPU (cores) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (double rate : rates) {
    const fs::path trace = dir / ("trace_" + std::to_string(static_cast<int>(rate)) + "hz.jsonl");
    const int intents = writeTrace(trace, rate, reaches, hand, mug);
    const std::string cmd = std::string(EIGENGRASP_CLI) + " online --object mug --max-grasps 1 --budget 2s --threads " + std::to_string(threads) +
                            " --replay " + trace.string() + " 2>/dev/null";
    struct rusage before{}, after{};
    getrusage(RUSAGE_CHILDREN, &before);
    const auto t0 = std::chrono::steady_clock::now();
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) {
      std::fprintf(stderr, "live_loop: cannot run %s\n", cmd.c_str());
      return 1;
    }
    std::map<long, double> first;  // intent → latency of its first grasp
    std::map<long, Transform> palm;
    char buf[1 << 16];
    std::string line;
    while (std::fgets(buf, sizeof buf, pipe)) {
      line += buf;
      if (line.empty() || line.back() != '\n') continue;
      const auto j = nlohmann::json::parse(line, nullptr, false);
      line.clear();
      if (j.is_discarded() || j.value("event", "") != "grasp") continue;
      const long intent = j["intent"].get<long>();
      if (first.count(intent)) continue;
      first[intent] = j["latency_s"].get<double>();
      palm[intent] = poseOf(j["T_object_palm"]);
    }
    pclose(pipe);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    getrusage(RUSAGE_CHILDREN, &after);
    const double cpu = (after.ru_utime.tv_sec - before.ru_utime.tv_sec) + 1e-6 * (after.ru_utime.tv_usec - before.ru_utime.tv_usec) +
                       (after.ru_stime.tv_sec - before.ru_stime.tv_sec) + 1e-6 * (after.ru_stime.tv_usec - before.ru_stime.tv_usec);
    std::vector<double> lat;
    for (const auto& [i, l] : first) lat.push_back(1e3 * l);
    int jumps = 0, pairs = 0;
    const Transform* prev = nullptr;
    for (const auto& [i, T] : palm) {
      if (prev) {
        ++pairs;
        if (distanceOutsideApproach(*prev * hand.T_palm_approach(), T * hand.T_palm_approach()) > 1.0) ++jumps;
      }
      prev = &T;
    }
    std::printf("| %.0f Hz | %d | %.1f %% | %.1f | %.1f | %.1f %% of %d consecutive answers | %.2f |\n", rate, intents,
                100.0 * static_cast<double>(first.size()) / intents, percentile(lat, 0.5), percentile(lat, 0.95),
                100.0 * jumps / std::max(pairs, 1), pairs, cpu / wall);
    std::fflush(stdout);
  }
  return 0;
}
