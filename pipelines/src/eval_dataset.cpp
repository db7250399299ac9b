#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <numbers>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "eigengrasp/pipelines/eval.hpp"
#include "yaml_io.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

// A list at `key`: absent → empty; a scalar is an error (`sigmas: 0.5` must not run as "none").
namespace {
YAML::Node listAt(const YAML::Node& root, const char* key, const std::string& file, bool may_be_empty) {
  const YAML::Node n = root[key];
  if (!n) return n;
  if (!n.IsSequence())
    throw Error(ErrorCode::ParseError, file, std::string(key) + ": expected a list, e.g. " + key + ": [...]");
  if (n.size() == 0 && !may_be_empty)
    throw Error(ErrorCode::ParseError, file, std::string(key) + ": an empty list (leave the key out for the default)");
  return n;
}

}  // namespace

EvalDataset loadEvalDataset(const fs::path& path) {
  using namespace internal;
  const std::string file = path.string();
  std::error_code ec;
  YAML::Node root = loadYamlFile(path, "dataset");
  if (!root.IsMap())
    throw Error(ErrorCode::ParseError, file,
                "expected a map (objects, ycb, hands, sigmas, budget, seeds, report_budgets, reach, simulate, "
                "validate_in_simulation, plan_for, closure_friction, min_epsilon, min_margin, plan_on)");
  requireKnownKeys(
      root, file, "",
      {"objects", "ycb", "hands", "sigmas", "budget", "max_steps", "seeds", "report_budgets", "reach", "simulate",
       "validate_in_simulation", "plan_for", "closure_friction", "min_epsilon", "min_margin", "plan_on"});
  requireKnownKeys(root["reach"], file, "reach",
                   {"arm", "place", "yaw", "table", "planner", "plan_time", "approach_cone"});
  EvalDataset d;
  try {
    if (const YAML::Node ycb = root["ycb"]) {  // every <dir>/<name>/google_16k/textured.obj
      const fs::path dir = path.parent_path() / text(ycb, file, "ycb");
      if (!fs::is_directory(dir, ec)) throw Error(ErrorCode::FileNotFound, file, "ycb: no folder " + dir.string());
      std::vector<std::pair<std::string, fs::path>> found;
      for (const auto& e : fs::directory_iterator(dir))
        if (fs::is_regular_file(e.path() / "google_16k/textured.obj", ec))
          found.emplace_back(e.path().filename().string(), e.path() / "google_16k/textured.obj");
      std::sort(found.begin(), found.end());
      d.objects.insert(d.objects.end(), found.begin(), found.end());
    }
    const YAML::Node objects = listAt(root, "objects", file, false);
    for (std::size_t i = 0; objects && i < objects.size(); ++i) {
      const std::string ref = text(objects[i], file, "objects[" + std::to_string(i) + "]");
      const fs::path rel = path.parent_path() / ref;
      d.objects.emplace_back(fs::path(ref).stem() == "mesh" ? fs::path(ref).parent_path().filename().string()
                                                            : fs::path(ref).stem().string(),
                             fs::is_regular_file(rel, ec) ? rel : resolveObjectFile(ref));
    }
    const YAML::Node hands = listAt(root, "hands", file, false);
    for (std::size_t i = 0; hands && i < hands.size(); ++i)
      d.hands.push_back(text(hands[i], file, "hands[" + std::to_string(i) + "]"));
    const YAML::Node sigmas = listAt(root, "sigmas", file, false);
    for (std::size_t i = 0; sigmas && i < sigmas.size(); ++i) {
      const std::string key = "sigmas[" + std::to_string(i) + "]";
      d.sigmas.push_back(
          sigmas[i].IsScalar() && sigmas[i].Scalar() == "none" ? -1.0 : numberIn(sigmas[i], file, key, 0.0, 1.0));
    }
    if (root["budget"]) d.budget = numberIn(root["budget"], file, "budget", 1e-3, 3600.0, "s");
    if (root["max_steps"]) d.max_steps = integerIn(root["max_steps"], file, "max_steps", 1, 1000000000);
    if (root["seeds"]) d.seeds = static_cast<int>(integerIn(root["seeds"], file, "seeds", 1, 100000));
    if (const YAML::Node rb = listAt(root, "report_budgets", file, false)) {
      d.report_budgets.clear();
      for (std::size_t i = 0; i < rb.size(); ++i)
        d.report_budgets.push_back(
            numberIn(rb[i], file, "report_budgets[" + std::to_string(i) + "]", 1e-6, 3600.0, "s"));
      if (!std::is_sorted(d.report_budgets.begin(), d.report_budgets.end()))
        throw Error(ErrorCode::ParseError, file, "report_budgets: must be increasing");
    }
    if (root["simulate"]) {
      const std::string t = text(root["simulate"], file, "simulate");
      d.simulate = parseSimProtocol(t);
      if (!d.simulate) throw Error(ErrorCode::ParseError, file, "simulate: '" + t + "' is not force or tabletop");
    }
    if (root["validate_in_simulation"]) {
      const YAML::Node v = root["validate_in_simulation"];
      if (!v.IsScalar() || (v.Scalar() != "true" && v.Scalar() != "false"))
        throw Error(ErrorCode::ParseError, file, "validate_in_simulation: expected true or false");
      d.validate_in_simulation = v.Scalar() == "true";
      if (d.validate_in_simulation && !d.simulate) d.simulate = SimProtocol::Force;
    }
    if (root["plan_for"]) {
      const std::string t = text(root["plan_for"], file, "plan_for");
      const std::optional<PlanFor> f = parsePlanFor(t);
      if (!f) throw Error(ErrorCode::ParseError, file, "plan_for: '" + t + "' is not physics or geometry");
      d.plan_for = *f;
    }
    if (root["closure_friction"])
      d.plan.closure_friction = numberIn(root["closure_friction"], file, "closure_friction", 0.0, 10.0);
    if (root["plan_on"]) {
      const std::string t = text(root["plan_on"], file, "plan_on");
      const std::optional<PlanOn> on = parsePlanOn(t);
      if (!on) throw Error(ErrorCode::ParseError, file, "plan_on: '" + t + "' is not mesh or hulls");
      d.plan.plan_on = *on;
    }
    if (root["min_epsilon"]) d.plan.min_epsilon = numberIn(root["min_epsilon"], file, "min_epsilon", 0.0, 0.99);
    if (root["min_margin"]) d.plan.min_margin = numberIn(root["min_margin"], file, "min_margin", 0.0, 1000.0, "N");
    if (const YAML::Node r = root["reach"]) {
      d.reach = true;
      if (r["arm"]) d.arm = text(r["arm"], file, "reach.arm");
      if (r["place"]) {
        const auto v = numbers(r["place"], 3, file, "reach.place");
        d.place = Vec3(v[0], v[1], v[2]);
      }
      if (r["yaw"]) d.yaw = number(r["yaw"], file, "reach.yaw");
      if (r["approach_cone"])
        d.approach_cone = numberIn(r["approach_cone"], file, "reach.approach_cone", 1e-3, std::numbers::pi, "rad");
      if (r["table"]) {
        const auto v = numbers(r["table"], 3, file, "reach.table");
        d.table = Vec3(v[0], v[1], v[2]);
        if (!(d.table.array() > 0).all() || !(d.table.array() < 100).all())
          throw Error(ErrorCode::ParseError, file, "reach.table: extents must be in (0, 100) m");
      }
      if (r["planner"]) d.reach_options.planner = text(r["planner"], file, "reach.planner");
      if (r["plan_time"])
        d.reach_options.plan_time = numberIn(r["plan_time"], file, "reach.plan_time", 1e-3, 60.0, "s");
      validateReachOptions(d.reach_options, file + ": reach");
    }
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::ParseError, file, e.what());
  }
  if (d.objects.empty())
    throw Error(ErrorCode::ParseError, file, "objects: none (a list of names or meshes, or ycb: a folder)");
  if (d.hands.empty()) d.hands.push_back("human20");
  if (d.sigmas.empty()) d.sigmas.push_back(-1.0);
  return d;
}

}  // namespace eigengrasp
