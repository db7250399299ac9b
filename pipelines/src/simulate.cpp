#include "eigengrasp/pipelines/simulate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/dexgraspbench.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "support.hpp"

namespace eigengrasp {

std::shared_ptr<const SimulationModel> makeSimulationModel(const HandModel& hand, const Mesh& object,
                                                           const std::string& object_name,
                                                           const SimulateOptions& options,
                                                           ConvexDecomposition* decomposition) {
  ConvexDecomposition d = decomposeConvexCached(object, options.decomposition, options.cache_dir);
  auto model = std::make_shared<const SimulationModel>(hand, d, options.settings, object_name);
  if (decomposition) *decomposition = std::move(d);
  return model;
}

std::vector<SimGrasp> simGrasps(const PlannedGrasps& planned, std::size_t max) {
  const std::size_t n = max > 0 ? std::min(planned.size(), max) : planned.size();
  std::vector<SimGrasp> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    SimGrasp g = simGrasp(planned.T_object_palm[i], planned.grasp[i], planned.contacts[i]);
    if (i < planned.squeeze.size())
      g.pre_grasp = planned.closing_start[i], g.squeeze = planned.squeeze[i];  // the grasp's own physics
    out.push_back(std::move(g));
  }
  return out;
}

SimulateReport simulateGrasps(const HandModel& hand, const Mesh& object, const std::string& object_name,
                              const std::vector<SimGrasp>& grasps, const SimulateOptions& options,
                              const TerminationCondition& stop) {
  SimulateReport r;
  r.hand = hand.name();
  for (const Link& l : hand.tree().links()) r.link_names.push_back(l.name);
  r.object = object_name;
  r.settings = options.settings;
  const auto t0 = std::chrono::steady_clock::now();
  auto model = makeSimulationModel(hand, object, object_name, options, &r.decomposition);
  r.model = model;
  r.model_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const SimGrasp& g : grasps)  // bad postures are bad input: found before any thread starts
    if (g.grasp.size() != hand.postureSize() || (g.pre_grasp.size() && g.pre_grasp.size() != hand.postureSize()) ||
        (g.squeeze.size() && g.squeeze.size() != hand.postureSize()))
      throw Error(ErrorCode::InvalidArgument, object_name, "a grasp's posture does not fit " + hand.name());
  r.results.assign(grasps.size(), SimResult{});
  std::vector<char> ran(grasps.size(), 0);  // written by the threads (vector<bool> packs bits: not per element)
  r.seconds.assign(grasps.size(), 0.0);
  SimulationDataPool pool(model);
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::atomic<bool> halt{false};
  std::mutex error_mutex;
  std::string error;
  auto work = [&] {
    try {
      for (;;) {
        if (halt.load()) return;
        if (stop.why({done.load(), 0}) != StopReason::None) {
          halt = true;
          return;
        }
        const std::size_t i = next++;
        if (i >= grasps.size()) return;
        const auto a = std::chrono::steady_clock::now();
        r.results[i] = pool.simulate(grasps[i]);
        r.seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        ran[i] = 1;
        ++done;
      }
    } catch (const std::exception& e) {  // never out of a thread
      std::lock_guard<std::mutex> lock(error_mutex);
      error = e.what();
      halt = true;
    }
  };
  const int n = std::max(1, std::min<int>(options.threads, static_cast<int>(grasps.size())));
  std::vector<std::thread> threads;
  for (int t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (!error.empty()) throw Error(ErrorCode::Internal, "simulation", error);
  r.run = done.load();
  r.simulated.assign(ran.begin(), ran.end());
  r.stopped = stop.why({r.run, 0});
  if (r.run == static_cast<int>(grasps.size())) r.stopped = StopReason::None;
  for (const auto& res : r.results) r.held += res.held();
  return r;
}

Mesh scaledMesh(const Mesh& mesh, double scale) {
  std::vector<Vec3> v = mesh.vertices();
  for (Vec3& p : v) p *= scale;
  return Mesh(std::move(v), mesh.faces());
}

SimulateReport simulateDexGraspBench(const HandModel& hand, const Mesh& object, const std::string& object_name,
                                     const DexGraspBenchGrasps& file, const std::string& where,
                                     const SimulateOptions& options, const TerminationCondition& stop) {
  std::vector<double> scale;
  for (const auto& g : file.grasps) scale.push_back(g.obj_scale);
  return simulateAtScales(hand, object, object_name, dexGraspBenchSimGrasps(file, hand, where), scale, options, stop);
}

SimulateReport simulateAtScales(const HandModel& hand, const Mesh& object, const std::string& object_name,
                                const std::vector<SimGrasp>& all, const std::vector<double>& scale,
                                const SimulateOptions& options, const TerminationCondition& stop) {
  if (scale.size() != all.size()) throw Error(ErrorCode::InvalidArgument, object_name, "a scale for every grasp");
  std::vector<double> scales;  // the distinct ones, in the grasps' order: one model each
  for (double s : scale)
    if (std::find(scales.begin(), scales.end(), s) == scales.end()) scales.push_back(s);
  SimulateReport out;
  int done_before = 0;
  for (std::size_t si = 0; si < scales.size(); ++si) {
    std::vector<SimGrasp> group;
    std::vector<std::size_t> index;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (scale[k] == scales[si]) group.push_back(all[k]), index.push_back(k);
    const Mesh scaled = scaledMesh(object, scales[si]);
    // The stop counts grasps over the whole file.
    const TerminationCondition group_stop([&stop, done_before](const TerminationCondition::Progress& p) {
      return stop.why({p.steps + done_before, p.solutions});
    });
    SimulateReport r = simulateGrasps(hand, scaled, object_name, group, options, group_stop);
    if (si == 0) {
      out = r;
      out.results.assign(all.size(), SimResult{});
      out.simulated.assign(all.size(), false);
      out.seconds.assign(all.size(), 0.0);
      out.object_scale.assign(all.size(), 1.0);
      out.held = out.run = 0;
      out.model_seconds = 0.0;
    }
    for (std::size_t k = 0; k < index.size(); ++k) {
      out.results[index[k]] = r.results[k];
      out.simulated[index[k]] = r.simulated[k];
      out.seconds[index[k]] = r.seconds[k];
      out.object_scale[index[k]] = scales[si];
    }
    out.held += r.held;
    out.run += r.run;
    done_before += r.run;
    out.model_seconds += r.model_seconds;
    if (r.stopped != StopReason::None) {
      out.stopped = r.stopped;
      break;
    }
  }
  return out;
}

std::string simulationJson(const SimulateReport& r) {
  using nlohmann::ordered_json;
  const double deg = 180.0 / M_PI;
  ordered_json j;
  j["format"] = "eigengrasp.simulation/2";
  j["hand"] = r.hand;
  j["object"] = r.object;
  const SimSettings& s = r.settings;
  j["protocol"] = toString(s.protocol);
  j["settings"] = {{"timestep_s", s.timestep},
                   {"friction", {s.friction, s.torsional_friction}},
                   {"cone", "elliptic"},
                   {"condim", 4},
                   {"impratio", s.impratio},
                   {"noslip_iterations", s.noslip_iterations},
                   {"kp", s.kp},
                   {"prismatic_kp", s.prismatic_kp},
                   {"prismatic_damping", s.prismatic_damping},
                   {"prismatic_scale_m_per_rad", s.prismatic_scale},
                   {"joint_damping", s.joint_damping},
                   {"object_mass_kg", s.object_mass},
                   {"force_n", s.force_per_mass * s.object_mass},
                   {"push_s", s.test_steps * s.timestep},
                   {"pre_open_rad", s.pre_open},
                   {"squeeze_rad", s.squeeze},
                   {"squeeze_recipe", toString(s.squeeze_recipe)},
                   {"plan_friction", s.plan_friction},
                   {"squeeze_safety", s.squeeze_safety},
                   {"max_squeeze_offset_rad", s.max_squeeze_offset},
                   {"squeeze_depth_m", s.squeeze_depth},
                   {"max_translation_m", s.max_translation},
                   {"max_rotation_deg", s.max_rotation * deg},
                   {"max_penetration_m", s.max_penetration},
                   {"stop_at_rest", s.rest_checks > 0}};
  if (s.protocol == SimProtocol::Tabletop) j["settings"]["lift_m"] = s.lift_height;
  const auto& d = r.decomposition;
  j["object_model"] = {{"pieces", d.pieces.size()},
                       {"convex", d.convex},
                       {"deviation_m",
                        {{"max", d.deviation.max},
                         {"p95", d.deviation.p95},
                         {"mean", d.deviation.mean},
                         {"single_hull_max", d.deviation.single_hull_max}}},
                       {"model_seconds", r.model_seconds}};
  if (r.model) {
    j["object_model"]["dropped_pieces"] = r.model->droppedPieces();  // slivers MuJoCo refused
    j["object_model"]["dropped_volume_fraction"] = r.model->droppedVolumeFraction();
  }
  std::vector<double> ms;
  for (int i = 0; i < static_cast<int>(r.results.size()); ++i)
    if (r.simulated[static_cast<std::size_t>(i)]) ms.push_back(1e3 * r.seconds[static_cast<std::size_t>(i)]);
  double median = 0.0;
  if (!ms.empty()) {
    std::sort(ms.begin(), ms.end());
    median = ms[ms.size() / 2];
  }
  j["summary"] = {{"grasps", r.results.size()},
                  {"simulated", r.run},
                  {"held", r.held},
                  {"held_rate", r.run ? static_cast<double>(r.held) / r.run : 0.0},
                  {"median_ms", median},
                  {"stopped", toString(r.stopped)}};
  ordered_json grasps = ordered_json::array();
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    const SimResult& x = r.results[i];
    ordered_json g;
    g["index"] = i;
    g["held"] = x.held();
    g["outcome"] = r.simulated[i] ? toString(x.outcome) : "not_run";
    g["reason"] = r.simulated[i] ? x.reason : std::string("the stop fired first");
    if (x.failed_direction >= 0)
      g["failed_direction"] = pushDirectionName(x.failed_direction);
    else
      g["failed_direction"] = nullptr;
    g["translation_m"] = x.translation;
    g["rotation_deg"] = x.rotation * deg;
    g["penetration_m"] = x.penetration;
    if (!r.object_scale.empty()) g["obj_scale"] = r.object_scale[i];
    g["contacts"] = x.contacts;
    g["squeeze"] = {
        {"recipe", toString(x.squeeze_recipe)}, {"force_plan", toString(x.force_plan)}, {"margin_n", x.force_margin}};
    g["contact_links"] = ordered_json::array();
    for (int l : x.contact_links)
      if (l >= 0 && l < static_cast<int>(r.link_names.size()))
        g["contact_links"].push_back(r.link_names[static_cast<std::size_t>(l)]);
    g["steps"] = x.steps;
    g["seconds"] = r.seconds[i];
    ordered_json pushes = ordered_json::array();
    for (const PushResult& p : x.pushes)
      pushes.push_back({{"direction", pushDirectionName(p.direction)},
                        {"held", p.held},
                        {"translation_m", p.translation},
                        {"rotation_deg", p.rotation * deg},
                        {"steps", p.steps}});
    g["pushes"] = pushes;
    grasps.push_back(g);
  }
  j["grasps"] = grasps;
  return j.dump(2) + "\n";
}

void saveSimulation(const std::filesystem::path& path, const SimulateReport& report) {
  io::writeFile(path, simulationJson(report));
}

}  // namespace eigengrasp
