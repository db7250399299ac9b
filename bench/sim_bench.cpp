// Physics validation benchmarks (docs/PERFORMANCE.md, "Held in simulation"):
//   sim_bench held [SEEDS] [HANDS...]   the planner's first form-closure grasp (no validation; the default
//                                       4 chains on 2 threads, the trial's seed, 1 s; one trial at a time)
//                                       simulated on the force protocol, per hand and object; the time to
//                                       it and the simulation's per grasp; the early rest stop checked
//                                       against full 2 s pushes on every grasp
//   sim_bench throughput [SECONDS] [HANDS...]  planning with validation on 2 threads: grasps verified in
//                                       physics per second, per hand over the objects
//     (both take the planner's --closure-friction MU --min-epsilon E --plan-on mesh|hulls --budget S (held)
//      --energy NAME and the simulation's
//      --squeeze RAD --squeeze-recipe forces|balanced|closing|normals|bodex|scaled --plan-friction MU
//      --squeeze-safety K --squeeze-depth M --kp K --friction MU --pre-open RAD --search N
//      --protocol force|tabletop: tabletop plans above a table under the object and lifts it)
//   sim_bench recipes [SEEDS] [HANDS...]  the planner's first form-closure grasp of each trial, simulated
//                                       with every squeeze recipe, with the planner's own squeeze, with no
//                                       squeeze (squeeze = grasp) and with the palm 3 cm back along its
//                                       approach: held per hand and way
//   sim_bench decomposition            the convex decompositions of the objects: pieces, deviation, time
// Objects: the 24 YCB objects in ../shared/data when present, else the shipped mug and soup can.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/simulation/validate.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The object's narrowest width: the least extent of its vertices over 2000 directions spread over the
// half sphere (a Fibonacci lattice), m. What a parallel jaw must span.
double narrowestWidth(const Mesh& m) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double z = (k + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = k * 2.399963229728653;
    const Vec3 d(r * std::cos(phi), r * std::sin(phi), z);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& v : m.vertices()) lo = std::min(lo, v.dot(d)), hi = std::max(hi, v.dot(d));
    best = std::min(best, hi - lo);
  }
  return best;
}

std::vector<std::pair<std::string, fs::path>> objects() {
  std::vector<std::pair<std::string, fs::path>> out;
  const fs::path ycb = fs::path(EIGENGRASP_SHARED_DATA) / "ycb-elpis/ycb";
  std::error_code ec;
  if (fs::is_directory(ycb, ec)) {
    for (const auto& e : fs::directory_iterator(ycb))
      if (fs::exists(e.path() / "google_16k/textured.obj"))
        out.emplace_back(e.path().filename().string(), e.path() / "google_16k/textured.obj");
    std::sort(out.begin(), out.end());
  }
  if (out.empty()) out = {{"mug", resolveObjectFile("mug")}, {"soup_can", resolveObjectFile("soup_can")}};
  return out;
}

// The settings a run varies (flags anywhere after the mode): --energy NAME, --closure-friction MU,
// --min-epsilon E (the planner's); --squeeze RAD, --squeeze-along A, --squeeze-depth M, --kp K,
// --friction MU (the simulation's).
struct Variation {
  std::string energy;
  double closure_friction = 0.0, min_epsilon = 0.0, min_margin = 0.0, budget = 1.0;
  PlanOn plan_on = PlanOn::Mesh;
  SimSettings settings;
  PhysicsSearch search;  // the validation's gentler squeezes (--search N: the first N; 0: none)
};

std::vector<std::string> handsFrom(int argc, char** argv, int first, Variation* v = nullptr) {
  std::vector<std::string> h;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && i + 1 < argc && v) {
      const std::string val = argv[++i];
      if (a == "--energy")
        v->energy = val;
      else if (a == "--squeeze")
        v->settings.squeeze = std::stod(val);
      else if (a == "--squeeze-depth")
        v->settings.squeeze_depth = std::stod(val);
      else if (a == "--kp")
        v->settings.kp = std::stod(val);
      else if (a == "--friction")
        v->settings.friction = std::stod(val);
      else if (a == "--squeeze-recipe")
        v->settings.squeeze_recipe = requireSqueezeRecipe(val, a);
      else if (a == "--plan-friction")
        v->settings.plan_friction = std::stod(val);
      else if (a == "--squeeze-safety")
        v->settings.squeeze_safety = std::stod(val);
      else if (a == "--closure-friction")
        v->closure_friction = std::stod(val);
      else if (a == "--min-epsilon")
        v->min_epsilon = std::stod(val);
      else if (a == "--min-margin")
        v->min_margin = std::stod(val);
      else if (a == "--pre-open")
        v->settings.pre_open = std::stod(val);
      else if (a == "--protocol") {
        const auto p = parseSimProtocol(val);
        if (!p) throw std::invalid_argument("--protocol takes force or tabletop");
        v->settings.protocol = *p;
      } else if (a == "--search")
        v->search.variants.resize(std::min(v->search.variants.size(), static_cast<std::size_t>(std::stoul(val))));
      else if (a == "--budget")
        v->budget = std::stod(val);
      else if (a == "--plan-on") {
        const auto on = parsePlanOn(val);
        if (!on) throw std::invalid_argument("--plan-on takes mesh or hulls");
        v->plan_on = *on;
      } else
        throw std::invalid_argument("unknown flag " + a);
      continue;
    }
    h.push_back(a);
  }
  if (h.empty()) h = {"human20", "monkey20", "shadow", "barrett", "panda_gripper"};
  return h;
}

struct Trial {
  std::string hand, object;
  int seed;
};
struct Row {
  bool found = false, held = false, held_full = false;
  bool thumb = false;        // a contact on the thumb (a link named thumb…, th…, or …_th…)
  bool held_search = false;  // held as planned, or with one of the search's gentler squeezes
  SimOutcome outcome = SimOutcome::Unstable;
  int failed = -1;
  double plan_s = 0, sim_s = 0, sim_full_s = 0;
};

int held(int seeds, const std::vector<std::string>& hands, const Variation& var) {
  const auto objs = objects();
  std::map<std::string, std::shared_ptr<const HandModel>> hm;
  for (const auto& h : hands) hm[h] = std::make_shared<const HandModel>(HandModel::load(resolveHandFile(h)));
  std::map<std::string, std::shared_ptr<const Mesh>> meshes;
  std::map<std::string, ConvexDecomposition> pieces;
  std::map<std::string, std::shared_ptr<const Mesh>> shapes;  // the simulation's, to plan on with --plan-on hulls
  for (const auto& [name, path] : objs) {
    meshes[name] = std::make_shared<const Mesh>(loadMesh(path).mesh);
    pieces[name] = decomposeConvexCached(*meshes[name]);
    shapes[name] = std::make_shared<const Mesh>(simulatedShape(pieces[name]));
  }
  std::vector<Trial> trials;
  for (const auto& h : hands)
    for (const auto& o : objs)
      for (int s = 1; s <= seeds; ++s) trials.push_back({h, o.first, s});
  std::vector<Row> rows(trials.size());
  std::map<std::string, std::shared_ptr<const SimulationModel>> models, full_models;
  std::mutex mm;
  auto model = [&](const Trial& t, bool full) {
    std::lock_guard<std::mutex> lock(mm);
    auto& slot = (full ? full_models : models)[t.hand + "/" + t.object];
    if (!slot) {
      SimSettings s = var.settings;
      if (full) s.rest_checks = 0;
      slot = std::make_shared<const SimulationModel>(*hm[t.hand], pieces[t.object], s, t.object);
    }
    return slot;
  };
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  auto worker = [&] {
    for (std::size_t k; (k = next++) < trials.size();) {
      const Trial& t = trials[k];
      Row& r = rows[k];
      PlannerOptions po;
      po.max_grasps = 1, po.seed = static_cast<std::uint64_t>(t.seed);  // the default chains (4) on 2 threads
      if (!var.energy.empty()) po.energy = energyTypeFromString(var.energy);
      po.closure_friction = var.closure_friction, po.min_epsilon = var.min_epsilon, po.min_margin = var.min_margin;
      po.squeeze = squeezeOptions(var.settings);  // the planner's squeeze as the simulation's settings make it
      if (var.settings.protocol ==
          SimProtocol::Tabletop) {  // the table under the object: grasps from above and the sides
        double zmin = std::numeric_limits<double>::infinity();
        for (const Vec3& v : shapes[t.object]->vertices()) zmin = std::min(zmin, v.z());
        po.support_planes.push_back({Vec3::UnitZ(), zmin});
      }
      const GraspPlanner planner(*hm[t.hand], var.plan_on == PlanOn::Hulls ? shapes[t.object] : meshes[t.object], po);
      const auto a = Clock::now();
      const PlanResult pr =
          planner.plan({}, TerminationCondition::timeBudget(var.budget) || TerminationCondition::solutions(1));
      r.plan_s = since(a);
      if (pr.grasps.empty()) continue;
      r.found = true;
      for (const GraspContact& c : pr.grasps[0].contacts) {
        const std::string& link = hm[t.hand]->tree().links()[static_cast<std::size_t>(c.link)].name;
        r.thumb = r.thumb || link.find("thumb") != std::string::npos || link.rfind("th", 0) == 0 ||
                  link.find("_th") != std::string::npos;
      }
      const SimGrasp g = simGrasp(pr.grasps[0]);
      {
        const auto m = model(t, false);
        SimulationData d(*m);
        const auto b = Clock::now();
        const SimResult s = simulateGrasp(*m, d, g);
        r.sim_s = since(b);
        r.held = s.held(), r.outcome = s.outcome, r.failed = s.failed_direction;
        r.held_search = r.held;
        for (const auto& [start, press] : var.search.variants) {
          if (r.held_search) break;
          SimGrasp v = g;
          const SqueezePlan p = gentlerSqueeze(*hm[t.hand], pr.grasps[0].squeeze, pr.grasps[0].posture, start, press);
          v.pre_grasp = p.pre_grasp, v.squeeze = p.posture;
          r.held_search = simulateGrasp(*m, d, v).held();
        }
      }
      {
        const auto m = model(t, true);
        SimulationData d(*m);
        const auto b = Clock::now();
        r.held_full = simulateGrasp(*m, d, g).held();
        r.sim_full_s = since(b);
      }
      const int n = ++done;
      if (n % 20 == 0) std::fprintf(stderr, "\r%d/%zu trials", n, trials.size());
    }
  };
  const auto t0 = Clock::now();
  worker();  // one trial at a time: the planner has both cores, as a user's call would
  std::fprintf(stderr, "\r%zu trials in %.0f s\n", trials.size(), since(t0));

  // Per hand.
  std::printf(
      "| hand | trials | first grasp found | median first grasp | held in simulation | of the grasps found | median "
      "sim time | p95 | full 2 s pushes agree | thumb in contact (held) | held with the search "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> all_ms;
  for (const auto& h : hands) {
    int n = 0, found = 0, ok = 0, agree = 0, thumb = 0, thumb_held = 0, searched = 0;
    std::vector<double> ms, first_ms;
    for (std::size_t k = 0; k < trials.size(); ++k) {
      if (trials[k].hand != h) continue;
      ++n;
      if (!rows[k].found) continue;
      first_ms.push_back(1e3 * rows[k].plan_s);
      ++found, ok += rows[k].held, agree += rows[k].held == rows[k].held_full;
      thumb += rows[k].thumb, thumb_held += rows[k].thumb && rows[k].held, searched += rows[k].held_search;
      ms.push_back(1e3 * rows[k].sim_s);
      all_ms.push_back(1e3 * rows[k].sim_s);
    }
    auto ms_or_dash = [](const std::vector<double>& v, double p) {
      return v.empty() ? std::string("–")
                       : std::to_string(static_cast<int>(std::lround(bench::percentile(v, p)))) + " ms";
    };
    std::printf("| %s | %d | %d | %s | %.1f %% | %.1f %% | %s | %s | %d / %d | %d (%d) | %.1f %% |\n", h.c_str(), n,
                found, ms_or_dash(first_ms, 0.5).c_str(), 100.0 * ok / n, found ? 100.0 * ok / found : 0.0,
                ms_or_dash(ms, 0.5).c_str(), ms_or_dash(ms, 0.95).c_str(), agree, found, thumb, thumb_held,
                found ? 100.0 * searched / found : 0.0);
  }
  std::printf("\nall grasps: median simulation %.1f ms, p95 %.1f ms\n\n", bench::percentile(all_ms, 0.5),
              bench::percentile(all_ms, 0.95));
  // Per object (held % per hand).
  std::printf("| object |");
  for (const auto& h : hands) std::printf(" %s |", h.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < hands.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const auto& o : objs) {
    std::printf("| %s |", o.first.c_str());
    for (const auto& h : hands) {
      int n = 0, ok = 0;
      for (std::size_t k = 0; k < trials.size(); ++k)
        if (trials[k].hand == h && trials[k].object == o.first) ++n, ok += rows[k].held;
      std::printf(" %d/%d |", ok, n);
    }
    std::printf("\n");
  }
  // Parallel jaws: the objects whose narrowest width fits the opening (the measure).
  std::map<std::string, double> widths;  // each object's, found once
  for (const auto& h : hands) {
    const auto& jaws = hm[h]->jawPairs();
    if (jaws.empty()) continue;
    int fitting = 0, with_grasp = 0, grasps = 0, ok = 0;
    for (const auto& o : objs) {
      if (!widths.count(o.first)) widths[o.first] = narrowestWidth(*meshes[o.first]);
      if (widths[o.first] > jaws.front().opening) continue;
      ++fitting;
      bool any = false;
      for (std::size_t k = 0; k < trials.size(); ++k)
        if (trials[k].hand == h && trials[k].object == o.first && rows[k].found)
          any = true, ++grasps, ok += rows[k].held;
      with_grasp += any;
    }
    std::printf(
        "\n%s (opening %.1f mm): %d of %zu objects fit; %d of them got a grasp (%.0f %%); %d of their %d grasps held "
        "(%.1f %%)\n",
        h.c_str(), 1e3 * jaws.front().opening, fitting, objs.size(), with_grasp,
        fitting ? 100.0 * with_grasp / fitting : 0.0, ok, grasps, grasps ? 100.0 * ok / grasps : 0.0);
  }
  // Outcomes.
  std::printf(
      "\n| hand | held | slipped | ejected | penetrating | unstable | no grasp |\n|---|---|---|---|---|---|---|\n");
  for (const auto& h : hands) {
    std::map<std::string, int> c;
    for (std::size_t k = 0; k < trials.size(); ++k)
      if (trials[k].hand == h) ++c[rows[k].found ? toString(rows[k].outcome) : "none"];
    std::printf("| %s | %d | %d | %d | %d | %d | %d |\n", h.c_str(), c["held"], c["slipped"], c["ejected"],
                c["penetrating"], c["unstable"], c["none"]);
  }
  return 0;
}

int throughput(double seconds, const std::vector<std::string>& hands, const Variation& var) {
  const auto objs = objects();
  std::printf(
      "| hand | objects | grasps verified in physics | per second (2 threads) | form-closure grasps simulated | held "
      "of those |\n|---|---|---|---|---|---|\n");
  for (const auto& h : hands) {
    const HandModel hand = HandModel::load(resolveHandFile(h));
    long verified = 0, rejected = 0;
    double spent = 0;
    for (const auto& [name, path] : objs) {
      auto mesh = std::make_shared<const Mesh>(loadMesh(path).mesh);
      const auto t0 = Clock::now();  // the model's build counts: a user pays it
      PlannerOptions po;
      po.threads = 2, po.chains = 4, po.max_grasps = 100000, po.seed = 1;
      po.closure_friction = var.closure_friction, po.min_epsilon = var.min_epsilon, po.min_margin = var.min_margin;
      const ConvexDecomposition pieces = decomposeConvexCached(*mesh);
      po.accept =
          heldInSimulation(std::make_shared<const SimulationModel>(hand, pieces, var.settings, name), {}, var.search);
      const GraspPlanner planner(
          hand, var.plan_on == PlanOn::Hulls ? std::make_shared<const Mesh>(simulatedShape(pieces)) : mesh, po);
      const PlanResult r = planner.plan({}, TerminationCondition::timeBudget(seconds));
      spent += since(t0);
      verified += static_cast<long>(r.grasps.size());
      rejected += r.rejected;
    }
    std::printf("| %s | %zu | %ld | %.1f | %ld | %.1f %% |\n", h.c_str(), objs.size(), verified, verified / spent,
                verified + rejected, verified + rejected ? 100.0 * verified / (verified + rejected) : 0.0);
    std::fflush(stdout);
  }
  return 0;
}

// The ways a grasp is tested in `recipes`: each squeeze recipe, then the two controls.
struct Way {
  std::string name;
  std::optional<SqueezeRecipe> recipe;  // none: a control
  bool no_squeeze = false, back = false;
};

int recipes(int seeds, const std::vector<std::string>& hands, const Variation& var) {
  const auto objs = objects();
  const std::vector<Way> ways = {{"forces", SqueezeRecipe::Forces},
                                 {"balanced", SqueezeRecipe::Balanced},
                                 {"closing", SqueezeRecipe::Closing},
                                 {"normals", SqueezeRecipe::Normals},
                                 {"bodex", SqueezeRecipe::Bodex},
                                 {"scaled", SqueezeRecipe::Scaled},
                                 {"the planner's own", std::nullopt},
                                 {"no squeeze", std::nullopt, true},
                                 {"balanced, 3 cm back", SqueezeRecipe::Balanced, false, true}};
  std::printf("| hand | grasps |");
  for (const Way& w : ways) std::printf(" %s |", w.name.c_str());
  std::printf(" any recipe or its own | balanced: median margin |\n|---|---|");
  for (std::size_t i = 0; i <= ways.size() + 1; ++i) std::printf("---|");
  std::printf("\n");
  const auto t0 = Clock::now();
  for (const auto& h : hands) {
    const HandModel hand = HandModel::load(resolveHandFile(h));
    std::vector<int> held(ways.size(), 0);
    std::vector<double> margins;
    int grasps = 0, any = 0;  // any: held by some squeeze (a recipe's or the planner's own), as given
    for (const auto& [name, path] : objs) {
      auto mesh = std::make_shared<const Mesh>(loadMesh(path).mesh);
      const ConvexDecomposition pieces = decomposeConvexCached(*mesh);
      // One model per recipe (a control's grasp carries its own squeeze: the settings' model serves it).
      std::map<SqueezeRecipe, std::shared_ptr<const SimulationModel>> by_recipe;
      std::vector<std::shared_ptr<const SimulationModel>> models;
      for (const Way& w : ways) {
        SimSettings s = var.settings;
        if (w.recipe) s.squeeze_recipe = *w.recipe;
        auto& m = by_recipe[s.squeeze_recipe];
        if (!m) m = std::make_shared<const SimulationModel>(hand, pieces, s, name);
        models.push_back(m);
      }
      const auto shape = var.plan_on == PlanOn::Hulls ? std::make_shared<const Mesh>(simulatedShape(pieces)) : mesh;
      for (int seed = 1; seed <= seeds; ++seed) {
        PlannerOptions po;
        po.max_grasps = 1, po.seed = static_cast<std::uint64_t>(seed);
        po.closure_friction = var.closure_friction, po.min_epsilon = var.min_epsilon, po.min_margin = var.min_margin;
        const PlanResult pr =
            GraspPlanner(hand, shape, po)
                .plan({}, TerminationCondition::timeBudget(var.budget) || TerminationCondition::solutions(1));
        if (pr.grasps.empty()) continue;
        ++grasps;
        bool some = false;
        for (std::size_t w = 0; w < ways.size(); ++w) {
          SimGrasp g = simGrasp(pr.grasps[0]);                             // the planner's own pre-grasp and squeeze
          if (ways[w].recipe) g.squeeze.resize(0), g.pre_grasp.resize(0);  // the simulation's recipe instead
          if (ways[w].no_squeeze)
            g.pre_grasp = g.squeeze = g.grasp;  // DexGraspBench's control: pre-grasp = squeeze = grasp
          if (ways[w].back) {
            const Vec3 approach = (g.T_object_palm.linear() * hand.T_palm_approach().linear()).col(2);
            g.T_object_palm.pretranslate(-0.03 * approach);
          }
          SimulationData d(*models[w]);
          const SimResult r = simulateGrasp(*models[w], d, g);
          held[w] += r.held();
          some = some || (r.held() && !ways[w].no_squeeze && !ways[w].back);
          if (ways[w].recipe == SqueezeRecipe::Balanced && !ways[w].back) margins.push_back(r.force_margin);
        }
        any += some;
      }
      std::fprintf(stderr, "\r%s %s (%.0f s)      ", h.c_str(), name.c_str(), since(t0));
    }
    std::printf("| %s | %d |", h.c_str(), grasps);
    for (int k : held) std::printf(" %.1f %% |", grasps ? 100.0 * k / grasps : 0.0);
    std::printf(" %.1f %% |", grasps ? 100.0 * any / grasps : 0.0);
    std::printf(" %.2f N |\n", margins.empty() ? 0.0 : bench::percentile(margins, 0.5));
    std::fflush(stdout);
  }
  std::fprintf(stderr, "\n");
  return 0;
}

int decomposition() {
  std::printf(
      "| object | pieces | max outside the mesh | p95 | mean | one hull's max | time "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const auto& [name, path] : objects()) {
    const Mesh mesh = loadMesh(path).mesh;
    const auto t0 = Clock::now();
    const ConvexDecomposition d = decomposeConvex(mesh);  // uncached
    std::printf("| %s | %zu | %.1f mm | %.1f mm | %.1f mm | %.1f mm | %.0f ms |\n", name.c_str(), d.pieces.size(),
                1e3 * d.deviation.max, 1e3 * d.deviation.p95, 1e3 * d.deviation.mean, 1e3 * d.deviation.single_hull_max,
                1e3 * since(t0));
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "held";
  try {
    Variation var;
    if (mode == "held") {
      const auto hands = handsFrom(argc, argv, 3, &var);
      return held(argc > 2 ? std::atoi(argv[2]) : 5, hands, var);
    }
    if (mode == "throughput") {
      const auto hands = handsFrom(argc, argv, 3, &var);
      return throughput(argc > 2 ? std::atof(argv[2]) : 2.0, hands, var);
    }
    if (mode == "recipes") {
      const auto hands = handsFrom(argc, argv, 3, &var);
      return recipes(argc > 2 ? std::atoi(argv[2]) : 2, hands, var);
    }
    if (mode == "decomposition") return decomposition();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_bench: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr,
               "usage: sim_bench held [SEEDS] [HANDS...] | throughput [SECONDS] [HANDS...] | recipes [SEEDS] "
               "[HANDS...] | decomposition; the first three take --closure-friction MU --min-epsilon E --plan-on "
               "mesh|hulls --budget S --energy E --squeeze R --squeeze-recipe R --plan-friction MU --squeeze-safety K "
               "--squeeze-depth M --kp K --friction MU\n");
  return 2;
}
