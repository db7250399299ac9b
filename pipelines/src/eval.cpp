// The planner over a dataset (eval.hpp): trials, rows, the shared models, the run and the report.
#include "eigengrasp/pipelines/eval.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/pipelines/pictures.hpp"
#include "eigengrasp/simulation/validate.hpp"
#include "support.hpp"

namespace eigengrasp {
namespace fs = std::filesystem;

std::string EvalTrial::id() const {
  return hand + "/" + object + "/" + (sigma < 0 ? "none" : std::to_string(sigma).substr(0, 4)) + "/" +
         std::to_string(seed);
}

std::vector<EvalTrial> evalTrials(const EvalDataset& d, int shard, int shards) {
  if (shards < 1 || shard < 0 || shard >= shards)
    throw Error(ErrorCode::InvalidArgument, "shard",
                std::to_string(shard) + "/" + std::to_string(shards) + ": need 0 ≤ i < n");
  std::vector<EvalTrial> all;
  for (const auto& h : d.hands)
    for (const auto& [name, mesh] : d.objects)
      for (double s : d.sigmas)
        for (int seed = 1; seed <= d.seeds; ++seed) all.push_back({h, name, mesh, s, seed});
  std::vector<EvalTrial> mine;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(shards)) == shard) mine.push_back(all[k]);
  return mine;
}

// ---- The row and its CSV ----

const std::vector<std::string>& TrialRow::columns() {
  static const std::vector<std::string> c = {"trial",        "hand",          "object",       "sigma",
                                             "seed",         "found",         "time_found_s", "time_evaluated_s",
                                             "epsilon",      "volume",        "steps",        "candidates",
                                             "palm",         "posture",       "reached",      "reach_s",
                                             "reach_status", "sim_held",      "sim_outcome",  "sim_failed",
                                             "sim_s",        "closing_start", "squeeze",      "squeeze_recipe",
                                             "force_plan",   "grip_n",        "margin_n",     "forces_n"};
  return c;
}

std::string TrialRow::csvHeader() {
  std::string h;
  for (const auto& c : columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string TrialRow::csvLine() const {
  std::ostringstream row;
  row.precision(9);
  row << trial << "," << hand << "," << object << "," << (sigma < 0 ? std::string("none") : std::to_string(sigma))
      << "," << seed << "," << (found ? 1 : 0) << "," << time_found << "," << time_evaluated << "," << epsilon << ","
      << volume << "," << steps << "," << candidates << ",";
  if (found) {
    const Eigen::Quaterniond q(T_object_palm.linear());
    const Vec3 t = T_object_palm.translation();
    row << t.x() << " " << t.y() << " " << t.z() << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << ",";
    for (int i = 0; i < posture.size(); ++i) row << (i ? " " : "") << posture[i];
  } else {
    row << ",";
  }
  row << ",";
  if (reached)
    row << (*reached ? 1 : 0) << "," << reach_seconds << "," << reach_status;
  else
    row << ",,";
  row << ",";
  if (sim_held)
    row << (*sim_held ? 1 : 0) << "," << sim_outcome << "," << sim_failed << "," << sim_seconds;
  else
    row << ",,,";
  auto numbers = [&](const Eigen::VectorXd& v) {
    for (int i = 0; i < v.size(); ++i) row << (i ? " " : "") << v[i];
  };
  row << ",";
  numbers(closing_start);
  row << ",";
  numbers(squeeze);
  row << "," << squeeze_recipe << "," << force_plan << ",";
  if (found && squeeze.size() > 0)
    row << grip << "," << margin;
  else
    row << ",";
  row << ",";
  for (std::size_t k = 0; k < forces.size(); ++k)
    row << (k ? " " : "") << forces[k].x() << " " << forces[k].y() << " " << forces[k].z();
  return row.str();
}

namespace {
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> c;
  std::string x;
  std::stringstream ss(line);
  while (std::getline(ss, x, ',')) c.push_back(x);
  if (!line.empty() && line.back() == ',') c.emplace_back();
  return c;
}
double numberCell(const std::string& s, const std::string& where, const std::string& column) {
  const std::optional<double> v = io::finiteNumber(s);
  if (!v) throw Error(ErrorCode::ParseError, where, column + ": '" + s + "' is not a finite number");
  return *v;
}
std::vector<double> numbersCell(const std::string& s, const std::string& where, const std::string& column) {
  std::vector<double> v;
  std::stringstream ss(s);
  for (std::string x; ss >> x;) v.push_back(numberCell(x, where, column));
  return v;
}
}  // namespace

TrialRow TrialRow::fromCsv(const std::vector<std::string>& header, const std::string& line, const std::string& where) {
  const std::vector<std::string> cells = splitCsv(line);
  auto at = [&](const std::string& name) -> const std::string& {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw Error(ErrorCode::ParseError, where, "no column '" + name + "'");
    const auto k = static_cast<std::size_t>(it - header.begin());
    static const std::string empty;
    return k < cells.size() ? cells[k] : empty;
  };
  TrialRow r;
  r.trial = at("trial"), r.hand = at("hand"), r.object = at("object");
  r.sigma = at("sigma") == "none" ? -1.0 : numberCell(at("sigma"), where, "sigma");
  r.seed = static_cast<int>(numberCell(at("seed"), where, "seed"));
  r.found = at("found") == "1";
  r.time_found = numberCell(at("time_found_s"), where, "time_found_s");
  r.time_evaluated = numberCell(at("time_evaluated_s"), where, "time_evaluated_s");
  r.epsilon = numberCell(at("epsilon"), where, "epsilon");
  r.volume = numberCell(at("volume"), where, "volume");
  r.steps = static_cast<long>(numberCell(at("steps"), where, "steps"));
  r.candidates = static_cast<long>(numberCell(at("candidates"), where, "candidates"));
  if (r.found) {
    const auto p = numbersCell(at("palm"), where, "palm");
    if (p.size() != 7) throw Error(ErrorCode::ParseError, where, "palm: expected x y z qw qx qy qz");
    r.T_object_palm = makeTransform(Vec3(p[0], p[1], p[2]),
                                    Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix());
    const auto q = numbersCell(at("posture"), where, "posture");
    r.posture = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  }
  if (!at("reached").empty()) {
    r.reached = at("reached") == "1";
    r.reach_seconds = numberCell(at("reach_s"), where, "reach_s");
    r.reach_status = at("reach_status");
  }
  // The simulation's columns came later: a file without them reads as not simulated.
  if (std::find(header.begin(), header.end(), "sim_held") != header.end() && !at("sim_held").empty()) {
    r.sim_held = at("sim_held") == "1";
    r.sim_outcome = at("sim_outcome");
    r.sim_failed = at("sim_failed");
    r.sim_seconds = numberCell(at("sim_s"), where, "sim_s");
  }
  // So did the squeeze's: a file without them reads as a grasp without its physics.
  if (std::find(header.begin(), header.end(), "squeeze") != header.end() && !at("squeeze").empty()) {
    auto vector = [&](const char* column) {
      const auto v = numbersCell(at(column), where, column);
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
    };
    r.closing_start = vector("closing_start");
    r.squeeze = vector("squeeze");
    if (r.squeeze.size() != r.posture.size() || r.closing_start.size() != r.posture.size())
      throw Error(ErrorCode::ParseError, where, "closing_start, squeeze: expected as many values as posture");
    r.squeeze_recipe = at("squeeze_recipe"), r.force_plan = at("force_plan");
    r.grip = numberCell(at("grip_n"), where, "grip_n");
    r.margin = numberCell(at("margin_n"), where, "margin_n");
    const auto f = numbersCell(at("forces_n"), where, "forces_n");
    if (f.size() % 3 != 0) throw Error(ErrorCode::ParseError, where, "forces_n: expected x y z per contact");
    for (std::size_t k = 0; k + 2 < f.size(); k += 3) r.forces.emplace_back(f[k], f[k + 1], f[k + 2]);
  }
  return r;
}

namespace {
// Every row of a trials.csv, each with its line as this version writes it: the line itself when the file
// has this version's columns (a row read and written again would not be the same to the last digit: the
// palm's quaternion goes through a rotation matrix), else the row written anew.
std::vector<std::pair<TrialRow, std::string>> readTrialLines(const fs::path& csv) {
  std::ifstream f(csv);
  if (!f) throw Error(ErrorCode::FileNotFound, csv.string(), "no trials file");
  std::string line;
  if (!std::getline(f, line)) return {};
  const std::vector<std::string> header = splitCsv(line);
  const bool current = line == TrialRow::csvHeader();
  std::vector<std::pair<TrialRow, std::string>> rows;
  for (int n = 2; std::getline(f, line); ++n)
    if (!line.empty()) {
      TrialRow r = TrialRow::fromCsv(header, line, csv.string() + ":" + std::to_string(n));
      std::string text = current ? line : r.csvLine();
      rows.emplace_back(std::move(r), std::move(text));
    }
  return rows;
}
}  // namespace

std::vector<TrialRow> readTrials(const fs::path& csv) {
  std::vector<TrialRow> rows;
  for (auto& [r, text] : readTrialLines(csv)) rows.push_back(std::move(r));
  return rows;
}

void writeTrials(const fs::path& csv, const std::vector<TrialRow>& rows) {
  std::string text = TrialRow::csvHeader() + "\n";
  for (const auto& r : rows) text += r.csvLine() + "\n";
  io::writeFile(csv, text);
}

// ---- The models the trials share ----

struct Evaluator::Cache {
  template <class T>
  struct Once {
    std::once_flag once;
    T value;
  };
  std::mutex m;  // guards the maps only; each item is made under its own once_flag
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const HandModel>>>> hands;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const Mesh>>>> meshes;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const ArmModel>>>> arms;
  std::map<std::string, std::unique_ptr<Once<std::vector<PlannerTarget>>>> references;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const ReachScene>>>> scenes;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const CollisionWorld>>>> robots,
      worlds;  // per hand; per hand and object
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<SimulationDataPool>>>> simulations;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const ConvexDecomposition>>>> decompositions;
  std::map<std::string, std::unique_ptr<Once<std::shared_ptr<const Mesh>>>> shapes;
  template <class T, class F>
  const T& get(std::map<std::string, std::unique_ptr<Once<T>>>& map, const std::string& key, F&& make) {
    Once<T>* slot;
    {
      const std::lock_guard<std::mutex> lock(m);
      auto& p = map[key];
      if (!p) p = std::make_unique<Once<T>>();
      slot = p.get();
    }
    std::call_once(slot->once, [&] { slot->value = make(); });
    return slot->value;
  }
};

Evaluator::Evaluator(EvalDataset dataset) : dataset_(std::move(dataset)), cache_(std::make_unique<Cache>()) {}
Evaluator::~Evaluator() = default;

std::shared_ptr<const HandModel> Evaluator::hand(const std::string& name) const {
  return cache_->get(cache_->hands, name,
                     [&] { return std::make_shared<const HandModel>(HandModel::load(resolveHandFile(name))); });
}
std::shared_ptr<const Mesh> Evaluator::mesh(const EvalTrial& t) const {
  return cache_->get(cache_->meshes, t.object, [&] { return std::make_shared<const Mesh>(loadMesh(t.mesh).mesh); });
}
std::shared_ptr<const ConvexDecomposition> Evaluator::decomposition(const EvalTrial& t) const {
  return cache_->get(cache_->decompositions, t.object,
                     [&] { return std::make_shared<const ConvexDecomposition>(decomposeConvexCached(*mesh(t))); });
}
std::shared_ptr<const Mesh> Evaluator::plannedShape(const EvalTrial& t) const {
  if (profile(t).plan_on == PlanOn::Mesh) return mesh(t);
  return cache_->get(cache_->shapes, t.object,
                     [&] { return std::make_shared<const Mesh>(simulatedShape(*decomposition(t))); });
}
PlanProfile Evaluator::profile(const EvalTrial& t) const {
  return planProfile(dataset_.plan_for, *hand(t.hand), dataset_.plan);
}
std::vector<PlannerTarget> Evaluator::referenceTargets(const EvalTrial& t) const {
  constexpr long kReferenceSteps = 200000;
  return cache_->get(cache_->references, t.hand + "/" + t.object, [&] {
    PlannerOptions o;
    o.threads = 1, o.max_grasps = 1, o.seed = 999;
    const GraspPlanner p(*hand(t.hand), plannedShape(t), o);
    const PlanResult r =
        p.plan({}, TerminationCondition::stepLimit(kReferenceSteps) || TerminationCondition::solutions(1));
    std::vector<PlannerTarget> targets;
    if (!r.grasps.empty())
      for (std::size_t i = 0; i < r.grasps[0].values.size(); ++i)
        targets.push_back({p.searchSpace().variables()[i].name, r.grasps[0].values[i], 0.0});
    return targets;
  });
}
std::shared_ptr<const ReachScene> Evaluator::reachScene(const EvalTrial& t) const {
  if (!dataset_.reach) return nullptr;
  return cache_->get(cache_->scenes, t.hand + "/" + t.object, [&] {
    const auto arm = cache_->get(cache_->arms, t.hand, [&] {
      return std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile(dataset_.arm), t.hand));
    });
    return std::make_shared<const ReachScene>(
        ReachScene::objectOnTable(arm, t.object, mesh(t), dataset_.place, dataset_.yaw, dataset_.table));
  });
}

std::shared_ptr<const CollisionWorld> Evaluator::collisionWorld(const EvalTrial& t) const {
  const std::shared_ptr<const ReachScene> scene = reachScene(t);
  if (!scene) return nullptr;
  // The arm's and hand's trees are fitted once per hand; each object's world is a copy with the object added.
  const auto robot =
      cache_->get(cache_->robots, t.hand, [&] { return std::make_shared<const CollisionWorld>(scene->arm); });
  return cache_->get(cache_->worlds, t.hand + "/" + t.object,
                     [&] { return std::make_shared<const CollisionWorld>(scene->world(*robot)); });
}

std::shared_ptr<SimulationDataPool> Evaluator::simulation(const EvalTrial& t) const {
  if (!dataset_.simulate) return nullptr;
  return cache_->get(cache_->simulations, t.hand + "/" + t.object, [&] {
    SimSettings s;
    s.protocol = *dataset_.simulate;
    return std::make_shared<SimulationDataPool>(
        std::make_shared<const SimulationModel>(*hand(t.hand), *decomposition(t), s, t.object));
  });
}

TrialRow runTrial(const Evaluator& ev, const EvalTrial& t, const TerminationCondition& stop) {
  const EvalDataset& d = ev.dataset();
  const auto hand = ev.hand(t.hand);
  const auto mesh = ev.plannedShape(t);
  std::vector<PlannerTarget> targets;
  if (t.sigma >= 0) targets = ev.referenceTargets(t);
  for (auto& x : targets) x.confidence = t.sigma;
  PlannerOptions o;
  o.threads = 1;
  o.seed = static_cast<std::uint64_t>(t.seed);
  o.max_grasps = 1;
  applyPlanProfile(ev.profile(t), o);
  const std::shared_ptr<const ReachScene> scene = ev.reachScene(t);
  const std::shared_ptr<const CollisionWorld> world = ev.collisionWorld(t);
  if (scene) {  // the table top in the object's frame, and the approach test on each force-closure grasp
    if (const auto plane = tableSupport(*scene)) o.support_planes.push_back(*plane);
    if (d.approach_cone < std::numbers::pi) o.approach_cone = approachConeFrom(*scene, d.approach_cone);
    o.accept = approachTest(world, *scene, d.reach_options);
  }
  const std::shared_ptr<SimulationDataPool> sim = ev.simulation(t);
  if (sim && d.validate_in_simulation) o.accept = heldInSimulation(sim, std::move(o.accept));
  const GraspPlanner p(*hand, mesh, o);
  TerminationCondition until = TerminationCondition::timeBudget(d.budget) || TerminationCondition::solutions(1) || stop;
  if (d.max_steps > 0) until = until || TerminationCondition::stepLimit(d.max_steps);
  const PlanResult r = p.plan(targets, until);
  TrialRow row;
  row.trial = t.id(), row.hand = t.hand, row.object = t.object, row.sigma = t.sigma, row.seed = t.seed;
  row.steps = r.steps, row.candidates = r.candidates;
  if (r.answering == 0) {  // a grasp outside the targets' trust regions does not answer the trial
    row.time_found = row.time_evaluated = d.budget;
  } else {
    const PlannedGrasp& g = r.grasps[0];
    row.found = true;
    row.time_found = g.time_found, row.time_evaluated = g.time_evaluated;
    row.epsilon = g.quality.epsilon, row.volume = g.quality.volume;
    row.T_object_palm = g.T_object_palm;
    row.posture = g.posture;
    if (g.squeeze.posture.size() == g.posture.size()) {
      row.closing_start = g.squeeze.pre_grasp, row.squeeze = g.squeeze.posture;
      row.squeeze_recipe = toString(g.squeeze.recipe), row.force_plan = toString(g.squeeze.status);
      row.grip = g.squeeze.grip, row.margin = g.squeeze.margin, row.forces = g.squeeze.forces;
    }
  }
  if (sim && r.answering > 0) {
    if (d.validate_in_simulation) {  // it held while the planner chose it: not simulated twice
      row.sim_held = true;
      row.sim_outcome = toString(SimOutcome::Held);
    } else {
      const auto a = std::chrono::steady_clock::now();
      const SimResult sr = sim->simulate(simGrasp(r.grasps[0]));
      row.sim_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      row.sim_held = sr.held();
      row.sim_outcome = toString(sr.outcome);
      row.sim_failed = pushDirectionName(sr.failed_direction);
    }
  }
  if (scene) {
    if (r.answering == 0) {
      row.reached = false;
      row.reach_status = r.rejected > 0 ? "no_approach" : "no_grasp";
    } else {
      ReachOptions ro = d.reach_options;
      ro.seed = static_cast<unsigned>(t.seed);  // the trial's seed: the same reach on every run
      const ReachResult rr =
          planReach(*world, scene->start, reachGoal(*scene, r.grasps[0]), world->objectIndex(t.object), ro, stop);
      row.reached = rr.ok();
      row.reach_seconds = rr.seconds;
      row.reach_status = toString(rr.status);
    }
  }
  return row;
}

// ---- The run, the merge and the report ----

EvalSummary runEval(const EvalDataset& d, const EvalOptions& a, const TerminationCondition& stop) {
  const fs::path out = a.out;
  std::error_code ec;
  const std::vector<EvalTrial> mine = evalTrials(d, a.shard, a.shards);
  if (a.workers < 1 || a.workers > 256) throw Error(ErrorCode::InvalidArgument, "workers", "must be in [1, 256]");
  fs::create_directories(out, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out.string(), "cannot create the output folder: " + ec.message());
  const fs::path csv = out / "trials.csv";
  std::set<std::string> done;
  if (fs::exists(csv))
    for (const auto& r : readTrials(csv)) done.insert(r.trial);
  std::vector<EvalTrial> todo;
  for (const auto& t : mine)
    if (!done.count(t.id())) todo.push_back(t);
  const bool fresh = !fs::exists(csv) || fs::file_size(csv, ec) == 0;
  std::ofstream f(csv, std::ios::app);
  if (!f) throw Error(ErrorCode::InvalidArgument, csv.string(), "cannot write");
  if (fresh) f << TrialRow::csvHeader() << "\n";
  EvalSummary summary;
  summary.trials = static_cast<int>(mine.size());
  summary.already_done = static_cast<int>(mine.size() - todo.size());

  const Evaluator ev(d);
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::atomic<StopReason> stopped{StopReason::None};
  std::exception_ptr failure;
  std::mutex write_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    try {
      for (std::size_t k; (k = next.fetch_add(1)) < todo.size();) {
        if (const StopReason why = stop.why({finished.load(), 0}); why != StopReason::None) {
          stopped.store(why);
          next = todo.size();
          break;
        }
        const TrialRow row = runTrial(ev, todo[k], stop);
        const std::lock_guard<std::mutex> lock(write_mutex);
        f << row.csvLine() << "\n";
        f.flush();  // a killed run keeps what it finished: rerunning resumes
        const int n = ++finished;
        if (a.progress) a.progress(n, static_cast<int>(todo.size()), todo[k].id());
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(write_mutex);
      if (!failure) failure = std::current_exception();
      next = todo.size();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < a.workers; ++w) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  f.close();
  summary.ran = finished.load();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.stopped = stopped.load();
  if (a.report) writeEvalReport(out, readTrials(csv), &d);
  return summary;
}

std::size_t mergeTrials(const std::vector<fs::path>& dirs, const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out.string(), "cannot create the output folder: " + ec.message());
  std::set<std::string> seen;
  std::string text = TrialRow::csvHeader() + "\n";
  for (const auto& dir : dirs) {
    if (!fs::is_regular_file(dir / "trials.csv", ec))
      throw Error(ErrorCode::FileNotFound, (dir / "trials.csv").string(), "no trials to merge");
    for (auto& [r, line] : readTrialLines(dir / "trials.csv"))
      if (seen.insert(r.trial).second) text += line + "\n";
  }
  io::writeFile(out / "trials.csv", text);
  return seen.size();
}

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
}  // namespace

void writeEvalReport(const fs::path& out, const std::vector<TrialRow>& rows, const EvalDataset* d) {
  const std::vector<double> budgets = d ? d->report_budgets : EvalDataset{}.report_budgets;
  std::map<std::string, std::vector<const TrialRow*>> by_hand, by_object;
  for (const auto& r : rows) by_hand[r.hand].push_back(&r), by_object[r.hand + " / " + r.object].push_back(&r);
  std::ostringstream success, times, eps;
  std::string hand_names;
  for (const auto& [hand, rs] : by_hand) {
    hand_names += (hand_names.empty() ? "" : " ") + hand;
    success << "# " << hand << "\n";
    for (double b : budgets) {
      const long ok =
          std::count_if(rs.begin(), rs.end(), [&](const TrialRow* r) { return r->found && r->time_found <= b; });
      success << b << " " << 100.0 * static_cast<double>(ok) / static_cast<double>(rs.size()) << "\n";
    }
    success << "\n\n";
  }
  int k = 0;
  std::ostringstream table;
  const bool with_reach =
      std::any_of(rows.begin(), rows.end(), [](const TrialRow& r) { return r.reached.has_value(); });
  const bool with_sim = std::any_of(rows.begin(), rows.end(), [](const TrialRow& r) { return r.sim_held.has_value(); });
  table << "<table><tr><th>hand / object</th><th>trials</th><th>success</th><th>median time to the first "
           "grasp</th><th>p95</th><th>median ε</th>"
        << (with_reach ? "<th>reached by the arm</th>" : "")
        << (with_sim ? "<th>held in simulation (of the trials)</th><th>held (of the grasps found)</th>" : "")
        << "</tr>\n";
  std::ostringstream held;
  for (const auto& [name, rs] : by_object) {
    std::vector<double> t, e;
    int ok = 0;
    for (const TrialRow* r : rs) {
      t.push_back(1e3 * r->time_found);  // a miss is written with the budget as its time
      if (r->found) e.push_back(r->epsilon), ++ok;
    }
    times << k << " \"" << name << "\" " << quantile(t, 0.5) << " " << quantile(t, 0.95) << "\n";
    eps << k << " \"" << name << "\" " << quantile(e, 0.5) << " " << quantile(e, 0.95) << "\n";
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "<tr><td>%s</td><td>%zu</td><td>%.1f %%</td><td>%.1f ms</td><td>%.1f ms</td><td>%.3f</td>",
                  name.c_str(), rs.size(), 100.0 * ok / static_cast<double>(rs.size()), quantile(t, 0.5),
                  quantile(t, 0.95), quantile(e, 0.5));
    table << buf;
    if (with_reach) {
      const long reached =
          std::count_if(rs.begin(), rs.end(), [](const TrialRow* r) { return r->reached.value_or(false); });
      std::snprintf(buf, sizeof buf, "<td>%.1f %%</td>",
                    100.0 * static_cast<double>(reached) / static_cast<double>(rs.size()));
      table << buf;
    }
    if (with_sim) {
      const long h = std::count_if(rs.begin(), rs.end(), [](const TrialRow* r) { return r->sim_held.value_or(false); });
      const long sims = std::count_if(rs.begin(), rs.end(), [](const TrialRow* r) { return r->sim_held.has_value(); });
      const double of_trials = 100.0 * static_cast<double>(h) / static_cast<double>(rs.size());
      const double of_found = sims ? 100.0 * static_cast<double>(h) / static_cast<double>(sims) : 0.0;
      std::snprintf(buf, sizeof buf, "<td>%.1f %%</td><td>%.1f %%</td>", of_trials, of_found);
      table << buf;
      held << k << " \"" << name << "\" " << of_trials << " " << of_found << "\n";
    }
    table << "</tr>\n";
    ++k;
  }
  table << "</table>\n";
  io::writeFile(out / "success.dat", success.str());
  io::writeFile(out / "times.dat", times.str());
  io::writeFile(out / "epsilon.dat", eps.str());
  if (with_sim) io::writeFile(out / "held.dat", held.str());
  // Every path in the script is absolute: gnuplot runs wherever the process is, and the process's
  // working directory is not touched.
  const std::string o = fs::absolute(out).string() + "/";
  io::writeFile(
      out / "plots.gp",
      "set terminal pngcairo size 900,500 noenhanced\nset datafile separator ' '\nset key outside right top\n"
      "set output '" +
          o +
          "success.png'\nset logscale x\nset xlabel 'budget (s)'\nset ylabel 'trials with a form-closure grasp "
          "(%)'\nset yrange [0:105]\n"
          "hands = '" +
          hand_names +
          "'\n"
          "plot for [i=1:words(hands)] '" +
          o +
          "success.dat' index (i-1) using 1:2 with linespoints title word(hands, i)\nunset logscale x\n"
          "set output '" +
          o + "times.png'\nunset xlabel\nset xrange [-0.5:" + std::to_string(by_object.size()) +
          "-0.5]\nset boxwidth 0.6\n"
          "set xtics rotate by -30 font ',8'\nset ylabel 'time to the first grasp (ms)'\nset yrange [0:*]\nset style "
          "fill solid 0.5\n"
          "plot '" +
          o +
          "times.dat' using 1:3:xtic(2) with boxes title 'median', '' using 1:4 with points pt 7 title 'p95'\n"
          "set output '" +
          o + "epsilon.png'\nset ylabel 'ε'\nplot '" + o +
          "epsilon.dat' using 1:3:xtic(2) with boxes title 'median ε', '' using 1:4 with points pt 7 title 'p95'\n" +
          (with_sim ? "set output '" + o +
                          "held.png'\nset ylabel 'held in simulation (%)'\nset yrange [0:105]\n"
                          "plot '" +
                          o +
                          "held.dat' using 1:3:xtic(2) with boxes title 'of the trials', '' using 1:4 with points pt 7 "
                          "title 'of the grasps found'\n"
                    : std::string()));
  io::runGnuplot(out / "plots.gp");
  // The best grasp of each object, drawn.
  std::ostringstream imgs;
  std::error_code ec;
  fs::create_directories(out / "img", ec);
  for (const auto& [name, rs] : by_object) {
    const TrialRow* best = nullptr;
    for (const TrialRow* r : rs)
      if (r->found && (!best || r->epsilon > best->epsilon)) best = r;
    if (!best || !d) continue;
    const auto it =
        std::find_if(d->objects.begin(), d->objects.end(), [&](const auto& ob) { return ob.first == best->object; });
    if (it == d->objects.end()) continue;
    const HandModel hand = HandModel::load(resolveHandFile(best->hand));
    if (best->posture.size() != hand.postureSize()) continue;
    HandState state(hand);
    state.setPalmPose(best->T_object_palm);
    state.setPosture(best->posture);
    const std::string img = "img/" + best->hand + "_" + best->object + ".png";
    renderGrasp(hand, state, std::make_shared<const Mesh>(loadMesh(it->second).mesh), {}, (out / img).string(), 200);
    imgs << "<figure><img src=\"" << img << "\" width=\"800\"><figcaption>" << name << ": the best grasp, ε "
         << best->epsilon << " (" << best->trial << ")</figcaption></figure>\n";
  }
  io::writeFile(
      out / "index.html",
      "<!doctype html><html><head><meta charset=\"utf-8\"><title>eigengrasp eval</title></head><body>\n<h1>eigengrasp "
      "eval</h1>\n<p>" +
          std::to_string(rows.size()) + " trials (trials.csv)</p>\n" + table.str() +
          "<h2>Success against budget</h2><img src=\"success.png\">\n<h2>Time to the first form-closure grasp</h2><img "
          "src=\"times.png\">\n"
          "<h2>ε of the best grasp of each trial</h2><img src=\"epsilon.png\">\n" +
          (with_sim ? std::string("<h2>Held in simulation (MuJoCo, docs/SIMULATION.md)</h2><img src=\"held.png\">\n")
                    : std::string()) +
          "<h2>Best grasps</h2>\n" + imgs.str() + "</body></html>\n");
}

}  // namespace eigengrasp
