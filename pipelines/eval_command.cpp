// eigengrasp eval: the planner over a dataset's full cross product (objects × hands × σ × seeds), every
// trial in trials.csv (resumable, shardable), and an HTML report with plots and the best grasp per object.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <limits>
#include <tuple>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/reach/reach_planner.hpp"
#include "eval_dataset.hpp"
#include "reach_scene.hpp"

namespace eigengrasp::cli {
namespace fs = std::filesystem;

namespace {
struct Trial {
  std::string hand, object;
  fs::path mesh;
  double sigma;
  int seed;
  std::string id() const { return hand + "/" + object + "/" + (sigma < 0 ? "none" : std::to_string(sigma).substr(0, 4)) + "/" + std::to_string(seed); }
};

const char* kHeader = "trial,hand,object,sigma,seed,found,time_found_s,time_evaluated_s,epsilon,volume,steps,candidates,palm,posture,reached,reach_s,reach_status";

std::set<std::string> doneTrials(const fs::path& csv) {
  std::set<std::string> done;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line))
    if (!line.empty()) done.insert(line.substr(0, line.find(',')));
  return done;
}

struct Row {
  std::string trial, hand, object, sigma;
  bool found = false;
  double time_found = 0, epsilon = 0;
  std::string palm, posture;
  std::string reached;  // "1", "0", or empty: reach not run
};
std::vector<Row> readRows(const fs::path& csv) {
  std::vector<Row> rows;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (c.size() < 14) continue;
    rows.push_back({c[0], c[1], c[2], c[3], c[5] == "1", std::stod(c[6]), std::stod(c[8]), c[12], c[13], c.size() > 14 ? c[14] : ""});
  }
  return rows;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The report: success against budget, time to the first grasp per object and per hand, ε, and the best
// grasp of each object drawn.
void writeReport(const fs::path& out, const std::vector<Row>& rows, const EvalDataset* d) {
  const std::vector<double> budgets = d ? d->report_budgets : EvalDataset{}.report_budgets;
  std::map<std::string, std::vector<const Row*>> by_hand, by_object;
  for (const auto& r : rows) by_hand[r.hand].push_back(&r), by_object[r.hand + " / " + r.object].push_back(&r);
  std::ostringstream success, times, eps;
  std::string hand_names;
  for (const auto& [hand, rs] : by_hand) {
    hand_names += (hand_names.empty() ? "" : " ") + hand;
    success << "# " << hand << "\n";
    for (double b : budgets) {
      const long ok = std::count_if(rs.begin(), rs.end(), [&](const Row* r) { return r->found && r->time_found <= b; });
      success << b << " " << 100.0 * static_cast<double>(ok) / static_cast<double>(rs.size()) << "\n";
    }
    success << "\n\n";
  }
  int k = 0;
  std::ostringstream table;
  const bool with_reach = std::any_of(rows.begin(), rows.end(), [](const Row& r) { return !r.reached.empty(); });
  table << "<table><tr><th>hand / object</th><th>trials</th><th>success</th><th>median time to the first grasp</th><th>p95</th><th>median ε</th>"
        << (with_reach ? "<th>reached by the arm</th>" : "") << "</tr>\n";
  for (const auto& [name, rs] : by_object) {
    std::vector<double> t, e;
    int ok = 0;
    for (const Row* r : rs) {
      t.push_back(1e3 * r->time_found);  // a miss is written with the budget as its time
      if (r->found) e.push_back(r->epsilon), ++ok;
    }
    times << k << " \"" << name << "\" " << quantile(t, 0.5) << " " << quantile(t, 0.95) << "\n";
    eps << k << " \"" << name << "\" " << quantile(e, 0.5) << " " << quantile(e, 0.95) << "\n";
    char buf[512];
    std::snprintf(buf, sizeof buf, "<tr><td>%s</td><td>%zu</td><td>%.1f %%</td><td>%.1f ms</td><td>%.1f ms</td><td>%.3f</td>", name.c_str(), rs.size(),
                  100.0 * ok / static_cast<double>(rs.size()), quantile(t, 0.5), quantile(t, 0.95), quantile(e, 0.5));
    table << buf;
    if (with_reach) {
      const long reached = std::count_if(rs.begin(), rs.end(), [](const Row* r) { return r->reached == "1"; });
      std::snprintf(buf, sizeof buf, "<td>%.1f %%</td>", 100.0 * static_cast<double>(reached) / static_cast<double>(rs.size()));
      table << buf;
    }
    table << "</tr>\n";
    ++k;
  }
  table << "</table>\n";
  writeFile(out / "success.dat", success.str());
  writeFile(out / "times.dat", times.str());
  writeFile(out / "epsilon.dat", eps.str());
  writeFile(out / "plots.gp",
            "set terminal pngcairo size 900,500 noenhanced\nset datafile separator ' '\nset key outside right top\n"
            "set output 'success.png'\nset logscale x\nset xlabel 'budget (s)'\nset ylabel 'trials with a form-closure grasp (%)'\nset yrange [0:105]\n"
            "hands = '" + hand_names + "'\n"
            "plot for [i=1:words(hands)] 'success.dat' index (i-1) using 1:2 with linespoints title word(hands, i)\nunset logscale x\n"
            "set output 'times.png'\nunset xlabel\nset xrange [-0.5:" + std::to_string(by_object.size()) + "-0.5]\nset boxwidth 0.6\n"
            "set xtics rotate by -30 font ',8'\nset ylabel 'time to the first grasp (ms)'\nset yrange [0:*]\nset style fill solid 0.5\n"
            "plot 'times.dat' using 1:3:xtic(2) with boxes title 'median', '' using 1:4 with points pt 7 title 'p95'\n"
            "set output 'epsilon.png'\nset ylabel 'ε'\nplot 'epsilon.dat' using 1:3:xtic(2) with boxes title 'median ε', '' using 1:4 with points pt 7 title 'p95'\n");
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  fs::current_path(out, ec);
  try {
    runGnuplot("plots.gp");
  } catch (...) {
    fs::current_path(cwd, ec);
    throw;
  }
  fs::current_path(cwd, ec);
  // The best grasp of each object, drawn.
  std::ostringstream imgs;
  fs::create_directories(out / "img", ec);
  for (const auto& [name, rs] : by_object) {
    const Row* best = nullptr;
    for (const Row* r : rs)
      if (r->found && (!best || r->epsilon > best->epsilon)) best = r;
    if (!best || !d) continue;
    const auto it = std::find_if(d->objects.begin(), d->objects.end(), [&](const auto& o) { return o.first == best->object; });
    if (it == d->objects.end()) continue;
    const HandModel hand = HandModel::load(resolveHandFile(best->hand));
    std::stringstream ps(best->palm), qs(best->posture);
    double p[7];
    for (double& v : p) ps >> v;
    Eigen::VectorXd posture(hand.postureSize());
    for (int i = 0; i < hand.postureSize(); ++i) qs >> posture[i];
    HandState state(hand);
    state.setPalmPose(makeTransform(Vec3(p[0], p[1], p[2]), Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix()));
    state.setPosture(posture);
    const std::string img = "img/" + best->hand + "_" + best->object + ".png";
    renderGrasp(hand, state, std::make_shared<const Mesh>(loadMesh(it->second).mesh), {}, (out / img).string(), 200);
    imgs << "<figure><img src=\"" << img << "\" width=\"800\"><figcaption>" << name << ": the best grasp, ε " << best->epsilon << " (" << best->trial
         << ")</figcaption></figure>\n";
  }
  writeFile(out / "index.html", "<!doctype html><html><head><meta charset=\"utf-8\"><title>eigengrasp eval</title></head><body>\n<h1>eigengrasp eval</h1>\n<p>" +
                                    std::to_string(rows.size()) + " trials (trials.csv)</p>\n" + table.str() +
                                    "<h2>Success against budget</h2><img src=\"success.png\">\n<h2>Time to the first form-closure grasp</h2><img src=\"times.png\">\n"
                                    "<h2>ε of the best grasp of each trial</h2><img src=\"epsilon.png\">\n<h2>Best grasps</h2>\n" +
                                    imgs.str() + "</body></html>\n");
}
}  // namespace

int evalCommand(const EvalArgs& a) {
  const fs::path out = a.out;
  std::error_code ec;
  if (a.merge) {
    // Join the shards' trials (a trial twice: the first kept), then the report.
    fs::create_directories(out, ec);
    std::set<std::string> seen;
    std::ofstream f(out / "trials.csv");
    f << kHeader << "\n";
    for (const auto& dir : a.inputs) {
      std::ifstream in(fs::path(dir) / "trials.csv");
      if (!in) throw Error(ErrorCode::FileNotFound, (fs::path(dir) / "trials.csv").string(), "no trials to merge");
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line))
        if (!line.empty() && seen.insert(line.substr(0, line.find(','))).second) f << line << "\n";
    }
    f.close();
    const EvalDataset d = a.dataset.empty() ? EvalDataset{} : loadEvalDataset(a.dataset);
    writeReport(out, readRows(out / "trials.csv"), a.dataset.empty() ? nullptr : &d);
    std::printf("merged %zu trials into %s; report %s\n", seen.size(), (out / "trials.csv").c_str(), (out / "index.html").c_str());
    return 0;
  }
  const EvalDataset d = loadEvalDataset(a.dataset);
  int shard = 0, shards = 1;
  if (!a.shard.empty()) {
    const auto slash = a.shard.find('/');
    if (slash == std::string::npos) throw Error(ErrorCode::InvalidArgument, "--shard", "'" + a.shard + "' is not i/n");
    shard = static_cast<int>(parseNumber(a.shard.substr(0, slash), "--shard"));
    shards = static_cast<int>(parseNumber(a.shard.substr(slash + 1), "--shard"));
    if (shards < 1 || shard < 0 || shard >= shards) throw Error(ErrorCode::InvalidArgument, "--shard", "'" + a.shard + "': need 0 ≤ i < n");
  }
  // The cross product in a fixed order; this shard takes every n-th trial.
  std::vector<Trial> all;
  for (const auto& h : d.hands)
    for (const auto& [name, mesh] : d.objects)
      for (double s : d.sigmas)
        for (int seed = 1; seed <= d.seeds; ++seed) all.push_back({h, name, mesh, s, seed});
  std::vector<Trial> mine;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(shards)) == shard) mine.push_back(all[k]);
  fs::create_directories(out, ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out.string(), "cannot create the output folder: " + ec.message());
  const fs::path csv = out / "trials.csv";
  const std::set<std::string> done = fs::exists(csv) ? doneTrials(csv) : std::set<std::string>{};
  std::vector<Trial> todo;
  for (const auto& t : mine)
    if (!done.count(t.id())) todo.push_back(t);
  std::ofstream f(csv, std::ios::app);
  if (!f) throw Error(ErrorCode::InvalidArgument, csv.string(), "cannot write");
  if (done.empty()) f << kHeader << "\n";
  std::fprintf(stderr, "eval: %zu trials in this shard (%d/%d), %zu already done, %zu to run, %d workers\n", mine.size(), shard, shards, mine.size() - todo.size(),
               todo.size(), a.workers);

  // The loaded hands and objects, and each (hand, object)'s reference grasp (the σ targets; not timed).
  std::map<std::string, std::shared_ptr<const HandModel>> hands;
  std::map<std::string, std::shared_ptr<const Mesh>> meshes;
  // Each (hand, object)'s reference grasp, planned once, outside the load lock, and only for trials with a σ.
  struct Reference {
    std::once_flag once;
    std::vector<PlannerTarget> targets;
  };
  std::map<std::string, std::unique_ptr<Reference>> reference;
  std::map<std::string, std::shared_ptr<const ArmModel>> arms;
  std::map<std::string, std::pair<std::shared_ptr<const CollisionWorld>, Transform>> worlds;  // per hand/object, and the object's pose
  std::mutex load_mutex, write_mutex;
  auto prepare = [&](const Trial& t) {
    std::lock_guard<std::mutex> lock(load_mutex);
    if (!hands.count(t.hand)) hands[t.hand] = std::make_shared<const HandModel>(HandModel::load(resolveHandFile(t.hand)));
    if (!meshes.count(t.object)) meshes[t.object] = std::make_shared<const Mesh>(loadMesh(t.mesh).mesh);
    const std::string key = t.hand + "/" + t.object;
    if (!reference.count(key)) reference[key] = std::make_unique<Reference>();
    if (d.reach && !worlds.count(key)) {
      if (!arms.count(t.hand)) arms[t.hand] = std::make_shared<const ArmModel>(ArmModel::load(resolveArmFile(d.arm), t.hand));
      // The object stands with its lowest point at `place`, turned by yaw; the table top is at place.z.
      const Mesh& m = *meshes[t.object];
      const Transform R = makeTransform(Vec3::Zero(), Eigen::AngleAxisd(d.yaw, Vec3::UnitZ()).toRotationMatrix());
      double low = std::numeric_limits<double>::infinity();
      for (const Vec3& v : m.vertices()) low = std::min(low, (R * v).z());
      const Transform T_base_object = makeTransform(d.place - Vec3(0, 0, low), R.linear());
      auto w = std::make_shared<CollisionWorld>(arms[t.hand]);
      w->addBox("table", Vec3(1.6, 1.2, 0.04), makeTransform(Vec3(d.place.x() - 0.2, d.place.y(), d.place.z() - 0.021), Mat3::Identity()));
      w->addMesh(t.object, meshes[t.object], T_base_object);
      worlds[key] = {w, T_base_object};
    }
    return std::make_tuple(hands[t.hand], meshes[t.object], reference[key].get());
  };
  // The σ targets: the reference grasp's values (a fixed seed, at most kReferenceSteps annealing steps).
  constexpr long kReferenceSteps = 200000;
  auto referenceTargets = [&](const HandModel& hand, const std::shared_ptr<const Mesh>& mesh, Reference& ref) {
    std::call_once(ref.once, [&] {
      PlannerOptions o;
      o.threads = 1, o.max_grasps = 1, o.seed = 999;
      const GraspPlanner p(hand, mesh, o);
      const PlanResult r = p.plan({}, TerminationCondition::stepLimit(kReferenceSteps) || TerminationCondition::solutions(1));
      if (!r.grasps.empty())
        for (std::size_t i = 0; i < r.grasps[0].values.size(); ++i) ref.targets.push_back({p.searchSpace().variables()[i].name, r.grasps[0].values[i], 0.0});
    });
    return ref.targets;
  };
  Progress progress{static_cast<int>(todo.size())};
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    try {
      for (std::size_t k; (k = next.fetch_add(1)) < todo.size();) {
        const Trial& t = todo[k];
        auto [hand, mesh, ref] = prepare(t);
        std::vector<PlannerTarget> targets;
        if (t.sigma >= 0) targets = referenceTargets(*hand, mesh, *ref);
        for (auto& x : targets) x.confidence = t.sigma;
        PlannerOptions o;
        o.threads = 1;
        o.seed = static_cast<std::uint64_t>(t.seed);
        o.max_grasps = 1;
        std::shared_ptr<const CollisionWorld> world;
        Transform T_base_object = Transform::Identity();
        if (d.reach) {
          std::lock_guard<std::mutex> lock(load_mutex);
          std::tie(world, T_base_object) = worlds.at(t.hand + "/" + t.object);
        }
        const int target = world ? world->objectIndex(t.object) : -1;
        if (world) {  // the table top in the object's frame, and the approach test on each force-closure grasp
          o.support_planes.push_back(supportPlane(T_base_object, Vec3::UnitZ(), d.place));
          o.accept = approachTest(*world, world->arm().home(), T_base_object, target, d.reach_options);
        }
        const GraspPlanner p(*hand, mesh, o);
        TerminationCondition stop = TerminationCondition::timeBudget(d.budget) || TerminationCondition::solutions(1);
        if (d.max_steps > 0) stop = stop || TerminationCondition::stepLimit(d.max_steps);
        const PlanResult r = p.plan(targets, stop);
        std::string reach_cells = ",,";  // reached, reach_s, reach_status: empty without reach
        if (world) {
          if (r.answering == 0) {
            reach_cells = "0,0," + std::string(r.rejected > 0 ? "no_approach" : "no_grasp");
          } else {
            const PlannedGrasp& g = r.grasps[0];
            const ReachResult rr = planReach(*world, world->arm().home(), {T_base_object * g.T_object_palm, g.pre_grasp, g.posture}, target, d.reach_options);
            std::ostringstream c;
            c.precision(6);
            c << (rr.ok() ? 1 : 0) << "," << rr.seconds << "," << toString(rr.status);
            reach_cells = c.str();
          }
        }
        std::ostringstream row;
        row.precision(9);
        row << t.id() << "," << t.hand << "," << t.object << "," << (t.sigma < 0 ? std::string("none") : std::to_string(t.sigma)) << "," << t.seed << ",";
        if (r.answering == 0) {  // a grasp outside the targets' trust regions does not answer the trial
          row << "0," << d.budget << "," << d.budget << ",0,0," << r.steps << "," << r.candidates << ",,,";
        } else {
          const PlannedGrasp& g = r.grasps[0];
          const Eigen::Quaterniond q(g.T_object_palm.linear());
          row << "1," << g.time_found << "," << g.time_evaluated << "," << g.quality.epsilon << "," << g.quality.volume << "," << r.steps << "," << r.candidates << ","
              << g.T_object_palm.translation().x() << " " << g.T_object_palm.translation().y() << " " << g.T_object_palm.translation().z() << " " << q.w() << " "
              << q.x() << " " << q.y() << " " << q.z() << ",";
          for (int i = 0; i < g.posture.size(); ++i) row << (i ? " " : "") << g.posture[i];
          row << ",";
        }
        row << reach_cells;
        std::lock_guard<std::mutex> lock(write_mutex);
        f << row.str() << "\n";
        f.flush();  // a killed run keeps what it finished: rerunning resumes
        progress.tick(t.id());
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(write_mutex);
      if (!failure) failure = std::current_exception();
      next = todo.size();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < a.workers; ++w) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  f.close();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!todo.empty()) std::printf("eval: %zu trials in %.1f s (%.1f trials/s)\n", todo.size(), secs, static_cast<double>(todo.size()) / secs);
  if (!a.no_report) {
    writeReport(out, readRows(csv), &d);
    std::printf("wrote %s (trials.csv, plots, renders)\n", (out / "index.html").c_str());
  }
  return 0;
}

}  // namespace eigengrasp::cli
