#include <yaml-cpp/yaml.h>

#include <limits>
#include <numbers>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "eigengrasp/pipelines/run.hpp"
#include "yaml_io.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

namespace {

RunScene parse(const fs::path& path) {
  using namespace internal;
  const std::string file = path.string();
  const YAML::Node root = loadYaml(path, "scene");
  if (!root.IsMap()) throw Error(ErrorCode::ParseError, file, "expected a map (docs/FORMATS.md, run scene)");
  requireKnownKeys(root, file, "",
                   {"camera", "T_world_camera", "image", "registry", "cloud", "models", "unknown_as_hull", "detector",
                    "arm", "hand", "table", "target", "intent", "plan", "reach"});
  RunScene s;
  s.file = path;
  const fs::path base = path.parent_path();
  auto pathAt = [&](const char* key) { return base / text(root[key], file, key); };
  if (root["cloud"] && root["image"])
    throw Error(ErrorCode::ParseError, file, "give image (with camera and registry) or cloud, not both");
  if (root["cloud"]) {
    s.cloud = pathAt("cloud");
    if (root["models"]) s.models = pathAt("models");
    if (root["unknown_as_hull"]) s.unknown_as_hull = boolean(root["unknown_as_hull"], file, "unknown_as_hull");
  } else {
    if (!root["image"])
      throw Error(ErrorCode::ParseError, file, "image: missing (the picture with the tags), or cloud: a point cloud");
    for (const char* key : {"camera", "registry"})
      if (!root[key]) throw Error(ErrorCode::ParseError, file, std::string(key) + ": missing (a path)");
    s.camera = pathAt("camera");
    s.image = pathAt("image");
    s.registry = pathAt("registry");
  }
  s.T_world_camera = pose(root["T_world_camera"], file, "T_world_camera");
  s.detector.max_hamming = 1;  // one frame: hamming-2 tables cost 130 ms to build for tag36h11, more than the detection
  if (const YAML::Node d = root["detector"]) {
    requireKnownKeys(d, file, "detector", {"max_hamming", "decimate"});
    if (d["max_hamming"])
      s.detector.max_hamming = static_cast<int>(integerIn(d["max_hamming"], file, "detector.max_hamming", 0, 3));
    if (d["decimate"]) s.detector.quad_decimate = numberIn(d["decimate"], file, "detector.decimate", 1.0, 16.0);
  }
  if (root["arm"]) s.arm = text(root["arm"], file, "arm");
  if (root["hand"]) s.hand = text(root["hand"], file, "hand");
  if (const YAML::Node t = root["table"]) {
    s.table = sceneObjectFromYaml(t, path, "table");
    if (!t["name"]) s.table->name = "table";
  }

  const YAML::Node t = root["target"];
  if (!t || !t.IsMap())
    throw Error(ErrorCode::ParseError, file, "target: expected {name: N}, {tag: ID} or {nearest: [x, y, z]}");
  requireKnownKeys(t, file, "target", {"name", "tag", "nearest"});
  if (t.size() != 1) throw Error(ErrorCode::ParseError, file, "target: give exactly one of name, tag and nearest");
  if (t["name"]) s.target_name = text(t["name"], file, "target.name");
  if (t["tag"]) s.target_tag = static_cast<int>(integerIn(t["tag"], file, "target.tag", 0, 1 << 20));
  if (t["nearest"]) {
    const auto v = numbers(t["nearest"], 3, file, "target.nearest");
    s.target_nearest = Vec3(v[0], v[1], v[2]);
  }

  if (const YAML::Node in = root["intent"]) {
    requireKnownKeys(in, file, "intent", {"targets"});
    const YAML::Node ts = in["targets"];
    if (ts && !ts.IsSequence())
      throw Error(ErrorCode::ParseError, file, "intent.targets: expected a list of {variable, value, confidence}");
    for (std::size_t i = 0; ts && i < ts.size(); ++i) {
      const std::string key = "intent.targets[" + std::to_string(i) + "]";
      requireKnownKeys(ts[i], file, key, {"variable", "value", "confidence"});
      s.intent.push_back({text(ts[i]["variable"], file, key + ".variable"),
                          number(ts[i]["value"], file, key + ".value"),
                          numberIn(ts[i]["confidence"], file, key + ".confidence", 0.0, 1.0)});
    }
  }
  if (const YAML::Node p = root["plan"]) {
    requireKnownKeys(p, file, "plan",
                     {"budget", "max_grasps", "max_steps", "seed", "threads", "simulate", "plan_for",
                      "closure_friction", "min_epsilon", "min_margin", "plan_on", "settle", "approach_cone"});
    if (p["plan_for"]) {
      const std::string t = text(p["plan_for"], file, "plan.plan_for");
      const std::optional<PlanFor> f = parsePlanFor(t);
      if (!f) throw Error(ErrorCode::ParseError, file, "plan.plan_for: '" + t + "' is not physics or geometry");
      s.plan_for = *f;
    }
    if (p["plan_on"]) {
      const std::string t = text(p["plan_on"], file, "plan.plan_on");
      s.plan.plan_on = parsePlanOn(t);
      if (!s.plan.plan_on) throw Error(ErrorCode::ParseError, file, "plan.plan_on: '" + t + "' is not mesh or hulls");
    }
    if (p["min_margin"]) s.plan.min_margin = numberIn(p["min_margin"], file, "plan.min_margin", 0.0, 1000.0, "N");
    if (p["simulate"]) {
      const std::string t = text(p["simulate"], file, "plan.simulate");
      s.simulate = parseSimProtocol(t);
      if (!s.simulate) throw Error(ErrorCode::ParseError, file, "plan.simulate: '" + t + "' is not force or tabletop");
    }
    if (p["budget"]) s.budget = numberIn(p["budget"], file, "plan.budget", 1e-3, 3600.0, "s");
    if (p["settle"]) s.settle = numberIn(p["settle"], file, "plan.settle", 0.0, 3600.0, "s");
    if (p["approach_cone"])
      s.approach_cone = numberIn(p["approach_cone"], file, "plan.approach_cone", 1e-3, std::numbers::pi, "rad");
    if (p["max_steps"]) s.max_steps = integerIn(p["max_steps"], file, "plan.max_steps", 1, 1000000000);
    if (p["max_grasps"])
      s.planner.max_grasps = static_cast<int>(integerIn(p["max_grasps"], file, "plan.max_grasps", 1, 10000));
    if (p["seed"])
      s.planner.seed =
          static_cast<std::uint64_t>(integerIn(p["seed"], file, "plan.seed", 0, std::numeric_limits<long>::max()));
    if (p["threads"]) s.planner.threads = static_cast<int>(integerIn(p["threads"], file, "plan.threads", 1, 64));
    if (p["closure_friction"])
      s.plan.closure_friction = numberIn(p["closure_friction"], file, "plan.closure_friction", 0.0, 10.0);
    if (p["min_epsilon"]) s.plan.min_epsilon = numberIn(p["min_epsilon"], file, "plan.min_epsilon", 0.0, 0.99);
  }
  if (const YAML::Node r = root["reach"]) {
    requireKnownKeys(r, file, "reach", {"count", "planner", "plan_time", "standoff", "rounds", "prefilter"});
    if (r["prefilter"]) s.prefilter = boolean(r["prefilter"], file, "reach.prefilter");
    if (r["planner"]) s.reach.planner = text(r["planner"], file, "reach.planner");
    if (r["plan_time"]) s.reach.plan_time = numberIn(r["plan_time"], file, "reach.plan_time", 1e-3, 3600.0, "s");
    if (r["standoff"]) s.reach.standoff = numberIn(r["standoff"], file, "reach.standoff", 0.0, 1.0, "m");
    if (r["count"]) s.count = static_cast<int>(integerIn(r["count"], file, "reach.count", 1, 1000));
    if (r["rounds"]) s.rounds = static_cast<int>(integerIn(r["rounds"], file, "reach.rounds", 1, 100));
  }
  validateReachOptions(s.reach, file + ": reach");
  return s;
}

}  // namespace

RunScene loadRunScene(const fs::path& path) {
  return internal::guarded(path, [&] { return parse(path); });
}

}  // namespace eigengrasp
