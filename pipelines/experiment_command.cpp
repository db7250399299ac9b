// eigengrasp experiment monkey|human: the paper's two experiments (section IV) with honest stand-ins for
// the recorded data, which is not public. A "recorded" grasp is a form-closure grasp planned without
// input; it becomes an input by projecting its closed posture onto the eigengrasp subspace and adding
// measurement noise of a stated size. Every trial goes to trials.csv; gnuplot draws the plots; a few
// grasps are rendered (input and planned); index.html ties them together.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp::cli {
namespace fs = std::filesystem;

namespace {

struct NamedObject {
  std::string name;
  std::shared_ptr<const Mesh> mesh;
  std::string description;
};

// The IROS08 primitives by their sizes (mm, from the GraspIt! object descriptions), built here.
std::vector<NamedObject> iros08Objects(double scale) {
  const double mm = 1e-3 * scale;
  auto cylinder = [&](double r, double h) { return makeCylinder(r * mm, h * mm, 32, std::max(1, static_cast<int>(std::ceil(h * mm / 0.005)))); };
  auto cone = [&](double r, double h) { return makeCone(r * mm, h * mm, 32, std::max(2, static_cast<int>(std::ceil(h * mm / 0.005)))); };
  auto box = [&](double x, double y, double z) { return makeBox(Vec3(x, y, z) * mm); };
  auto mk = [](std::string n, Mesh m, std::string d) { return NamedObject{std::move(n), std::make_shared<const Mesh>(std::move(m)), std::move(d)}; };
  const std::string s = scale == 1.0 ? "" : " (×" + std::to_string(scale).substr(0, 3) + ")";
  return {mk("SmallCylinder02", cylinder(7.5, 64), "cylinder r 7.5 mm, h 64 mm" + s),
          mk("LargeCylinder03", cylinder(17, 58), "cylinder r 17 mm, h 58 mm" + s),
          mk("ThinBox04", box(37, 37, 6.5), "box 37 × 37 × 6.5 mm" + s),
          mk("ThickBox05", box(39, 39, 22), "box 39 × 39 × 22 mm" + s),
          mk("disc06", cylinder(23, 23), "cylinder r 23 mm, h 23 mm" + s),
          mk("SmallPrecision07", box(7.75, 7.75, 22), "box 7.75 × 7.75 × 22 mm" + s),
          mk("LargePrecision08", box(13, 19, 22), "box 13 × 19 × 22 mm" + s),
          mk("smallCone09", cone(13, 24), "cone r 13 mm, h 24 mm" + s),
          mk("largeCone10", cone(20, 52), "cone r 20 mm, h 52 mm" + s)};
}

// The input a recorded grasp becomes: its closed posture projected onto the subspace, its palm pose, and
// Gaussian noise on both.
struct Input {
  Eigen::VectorXd amplitudes;
  Transform T_object_palm{Transform::Identity()};
  std::vector<double> values;  // the search variables
};

struct Trial {
  std::string object;
  int recorded = 0;
  double sigma = -1.0;  // −1: no target
  std::uint64_t seed = 0;
  bool success = false;
  double time = 0.0;
  double a1_input = 0, a1_searched = 0, a1_planned = 0, a1_distance = 0, orientation = 0, position = 0, epsilon = 0;
};

double angleBetween(const Transform& a, const Transform& b) { return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(); }

std::string fmt(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

int experimentCommand(const ExperimentArgs& args) {
  const bool monkey = args.kind == "monkey";
  if (!monkey && args.kind != "human") throw Error(ErrorCode::InvalidArgument, "experiment", "unknown experiment '" + args.kind + "' (monkey, human)");
  if (args.trials < 1 || args.trials > 1000) throw Error(ErrorCode::InvalidArgument, "--trials", "must be in [1, 1000]");
  if (!(args.noise_amplitude >= 0.0) || !(args.noise_position >= 0.0) || !(args.noise_angle >= 0.0))
    throw Error(ErrorCode::InvalidArgument, "experiment", "noise sizes must be ≥ 0");
  const double budget = parseBudget(args.budget.empty() ? (monkey ? "2s" : "10s") : args.budget);
  const fs::path out = args.out;
  std::error_code ec;
  fs::create_directories(out / "img", ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out.string(), "cannot create the output folder: " + ec.message());

  const HandModel hand = HandModel::load(resolveHandFile(monkey ? "monkey20" : "human20"));
  std::vector<NamedObject> objects;
  if (monkey) {
    objects = iros08Objects(1.0);
  } else {  // human scale: the bundled YCB mug and can, and six primitives at twice the monkey's size
    objects.push_back({"mug", std::make_shared<const Mesh>(loadMesh(resolveObjectFile("mug")).mesh), "YCB 025_mug"});
    objects.push_back({"soup_can", std::make_shared<const Mesh>(loadMesh(resolveObjectFile("soup_can")).mesh), "YCB 005_tomato_soup_can"});
    for (auto& o : iros08Objects(2.0))
      if (o.name != "SmallPrecision07" && o.name != "smallCone09" && o.name != "ThinBox04") objects.push_back(o);
  }
  const int b = hand.eigengrasps().dimension();
  const std::vector<double> sigmas = monkey ? std::vector<double>{-1, 0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}
                                            : std::vector<double>{args.confidence};
  const int recorded_per_object = monkey ? 1 : 8;  // human: 8 objects × 8 = 64 target poses
  const int trials_per = monkey ? args.trials : 1;
  Progress progress{static_cast<int>(objects.size()) * recorded_per_object * (1 + static_cast<int>(sigmas.size()) * trials_per)};
  std::mt19937_64 noise_rng(args.seed * 7919ULL + 17);
  std::normal_distribution<double> gauss(0.0, 1.0);

  std::vector<Trial> trials;
  struct Example {
    std::string object;
    std::shared_ptr<const Mesh> mesh;
    Input input;
    PlannedGrasp planned;
    double sigma;
  };
  std::vector<Example> examples;
  for (const auto& obj : objects) {
    PlannerOptions o;
    o.max_grasps = 1;
    o.threads = args.threads;
    const GraspPlanner planner(hand, obj.mesh, o);
    const GraspSearchSpace& space = planner.searchSpace();
    for (int rec = 0; rec < recorded_per_object; ++rec) {
      // The "recorded" grasp: planned without input, with a seed of its own.
      PlannerOptions ro = o;
      ro.seed = 100000 + args.seed * 1000 + static_cast<std::uint64_t>(rec);
      const PlanResult recorded = GraspPlanner(hand, obj.mesh, ro).plan({}, TerminationCondition::timeBudget(10.0) || TerminationCondition::solutions(1));
      progress.tick(obj.name + " recorded grasp " + std::to_string(rec + 1));
      if (recorded.grasps.empty()) {
        std::fprintf(stderr, "\nexperiment: no recorded grasp for %s (%s); skipped\n", obj.name.c_str(), recorded.reason.c_str());
        progress.done += static_cast<int>(sigmas.size()) * trials_per;
        continue;
      }
      const PlannedGrasp& g = recorded.grasps[0];
      // Project the closed posture onto the subspace (the low-dimensional approximation), add noise.
      Input in;
      in.amplitudes = hand.eigengrasps().project(g.posture);
      const auto& vars = space.variables();
      for (int k = 0; k < b; ++k) {
        const double range = vars[static_cast<std::size_t>(k)].range();
        in.amplitudes[k] = std::clamp(in.amplitudes[k] + args.noise_amplitude * range * gauss(noise_rng), vars[static_cast<std::size_t>(k)].min,
                                      vars[static_cast<std::size_t>(k)].max);
      }
      const Vec3 axis = Vec3(gauss(noise_rng), gauss(noise_rng), gauss(noise_rng)).normalized();
      in.T_object_palm = g.T_object_palm;
      in.T_object_palm.translation() += args.noise_position * Vec3(gauss(noise_rng), gauss(noise_rng), gauss(noise_rng));
      in.T_object_palm.linear() = Eigen::AngleAxisd(args.noise_angle * gauss(noise_rng), axis).toRotationMatrix() * g.T_object_palm.linear();
      const std::vector<double> w = space.wristValues(in.T_object_palm, hand.T_palm_approach());
      in.values.assign(in.amplitudes.data(), in.amplitudes.data() + b);
      in.values.insert(in.values.end(), w.begin(), w.end());
      for (std::size_t k = 0; k < in.values.size(); ++k) in.values[k] = std::clamp(in.values[k], vars[k].min, vars[k].max);
      for (double sigma : sigmas) {
        for (int t = 0; t < trials_per; ++t) {
          std::vector<PlannerTarget> targets;
          if (sigma >= 0.0)
            for (std::size_t k = 0; k < in.values.size(); ++k) targets.push_back({vars[k].name, in.values[k], sigma});
          PlannerOptions po = o;
          po.seed = args.seed * 1000003ULL + static_cast<std::uint64_t>(trials.size()) + 1;
          const PlanResult r = GraspPlanner(hand, obj.mesh, po).plan(targets, TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(1));
          Trial tr;
          tr.object = obj.name;
          tr.recorded = rec;
          tr.sigma = sigma;
          tr.seed = po.seed;
          tr.success = !r.grasps.empty();
          tr.a1_input = in.amplitudes[0];
          if (tr.success) {
            const PlannedGrasp& p = r.grasps[0];
            tr.time = p.time_found;
            // The planned grasp as executed: its closed posture projected onto the subspace, as the input was
            // (the searched pre-grasp amplitude is kept too).
            tr.a1_searched = p.amplitudes[0];
            tr.a1_planned = hand.eigengrasps().project(p.posture)[0];
            tr.a1_distance = std::abs(tr.a1_planned - in.amplitudes[0]) / vars[0].range();
            tr.orientation = angleBetween(p.T_object_palm, in.T_object_palm);
            tr.position = (p.T_object_palm.translation() - in.T_object_palm.translation()).norm();
            tr.epsilon = p.quality.epsilon;
            const bool wanted = (monkey && rec == 0 && t == 0 && (sigma == -1.0 || sigma == 0.5 || sigma == 1.0) && examples.size() < 9 &&
                                 (obj.name == "LargeCylinder03" || obj.name == "ThickBox05" || obj.name == "largeCone10")) ||
                                (!monkey && t == 0 && rec == 0 && examples.size() < 4);
            if (wanted) examples.push_back({obj.name, obj.mesh, in, p, sigma});
          } else {
            tr.time = budget;
          }
          trials.push_back(tr);
          progress.tick(obj.name + (sigma < 0 ? " no target" : " σ " + fmt(sigma, 2)));
        }
      }
    }
  }

  // trials.csv
  std::ostringstream csv;
  csv << "experiment,object,recorded,sigma,seed,success,time_s,a1_input,a1_searched,a1_planned,a1_distance,orientation_rad,"
         "orientation_distance,position_m,epsilon\n";
  for (const auto& t : trials)
    csv << args.kind << ',' << t.object << ',' << t.recorded << ',' << (t.sigma < 0 ? std::string("none") : fmt(t.sigma, 2)) << ','
        << t.seed << ',' << t.success << ',' << fmt(t.time, 6) << ',' << fmt(t.a1_input, 6) << ',' << (t.success ? fmt(t.a1_searched, 6) : "") << ',' << (t.success ? fmt(t.a1_planned, 6) : "")
        << ',' << (t.success ? fmt(t.a1_distance, 6) : "") << ',' << (t.success ? fmt(t.orientation, 6) : "") << ','
        << (t.success ? fmt(t.orientation / std::numbers::pi, 6) : "") << ',' << (t.success ? fmt(t.position, 6) : "") << ','
        << (t.success ? fmt(t.epsilon, 6) : "") << '\n';
  writeFile(out / "trials.csv", csv.str());

  // Statistics per σ: mean and standard deviation over the successful trials.
  struct Stat {
    double sigma;
    int n = 0, ok = 0, within1 = 0;
    double a_mean = 0, a_sd = 0, o_mean = 0, o_sd = 0, t_mean = 0, t_sd = 0;
    std::vector<double> times;
  };
  std::vector<Stat> stats;
  for (double sigma : sigmas) {
    Stat s;
    s.sigma = sigma;
    std::vector<double> a, o;
    for (const auto& t : trials) {
      if (t.sigma != sigma) continue;
      ++s.n;
      if (!t.success) continue;
      ++s.ok;
      if (t.time <= 1.0) ++s.within1;
      a.push_back(t.a1_distance);
      o.push_back(t.orientation / std::numbers::pi);
      s.times.push_back(t.time);
    }
    auto meanSd = [](const std::vector<double>& v, double& m, double& sd) {
      m = sd = 0.0;
      if (v.empty()) return;
      for (double x : v) m += x;
      m /= static_cast<double>(v.size());
      for (double x : v) sd += (x - m) * (x - m);
      sd = v.size() > 1 ? std::sqrt(sd / static_cast<double>(v.size() - 1)) : 0.0;
    };
    meanSd(a, s.a_mean, s.a_sd);
    meanSd(o, s.o_mean, s.o_sd);
    meanSd(s.times, s.t_mean, s.t_sd);
    stats.push_back(s);
  }
  int total_ok = 0, total_within1 = 0;
  double total_time = 0.0;
  for (const auto& s : stats) total_ok += s.ok, total_within1 += s.within1;
  for (const auto& t : trials)
    if (t.success) total_time += t.time;
  const double mean_time = total_ok ? total_time / total_ok : std::nan("");

  // Plots (gnuplot): the paper's Fig. 3 for the monkey, times for both.
  std::vector<std::string> plots;
  if (monkey) {
    std::ostringstream dat;
    dat << "# sigma a1_mean a1_sd orientation_mean orientation_sd  (sigma -0.1 stands for no target)\n";
    for (const auto& s : stats)
      dat << (s.sigma < 0 ? -0.1 : s.sigma) << ' ' << s.a_mean << ' ' << s.a_sd << ' ' << s.o_mean << ' ' << s.o_sd << '\n';
    writeFile(out / "fig3.dat", dat.str());
    writeFile(out / "fig3.gp",
              "set terminal pngcairo size 1100,450 font 'Sans,11'\nset output '" + (out / "fig3.png").string() +
                  "'\nset multiplot layout 1,2 title 'Planned vs input grasp, against confidence (" + std::to_string(trials.size()) +
                  " trials)'\nset xrange [-0.2:1.05]\nset yrange [0:*]\nset xlabel 'confidence σ (-0.1: no target)'\nset grid\n"
                  "set ylabel 'normalised distance'\nset title 'first eigengrasp amplitude (closed grasp) |Δa1| / range'\n"
                  "plot '" + (out / "fig3.dat").string() + "' using 1:2:3 with yerrorlines lw 2 pt 7 title 'mean ± sd'\n"
                  "set title 'wrist orientation: angle / π'\n"
                  "plot '" + (out / "fig3.dat").string() + "' using 1:4:5 with yerrorlines lw 2 pt 7 lc 2 title 'mean ± sd'\n"
                  "unset multiplot\n");
    runGnuplot(out / "fig3.gp");
    plots.push_back("fig3.png");
  }
  {
    std::ostringstream dat;
    for (const auto& t : trials)
      if (t.success) dat << (t.sigma < 0 ? -0.1 : t.sigma) << ' ' << 1e3 * t.time << '\n';
    writeFile(out / "times.dat", dat.str());
    writeFile(out / "times.gp",
              "set terminal pngcairo size 700,450 font 'Sans,11'\nset output '" + (out / "times.png").string() +
                  "'\nset title 'Time to the first form-closure grasp (successful trials)'\nset logscale y\nset grid\n"
                  "set xlabel 'confidence σ (-0.1: no target)'\nset ylabel 'ms'\nset xrange [-0.2:1.05]\n"
                  "plot '" + (out / "times.dat").string() + "' using ($1+0.02*(rand(0)-0.5)):2 with points pt 7 ps 0.5 title 'trial'\n");
    runGnuplot(out / "times.gp");
    plots.push_back("times.png");
  }
  // Renders: input (the hand at the input amplitudes and palm pose, open) and planned (closed) grasps.
  std::vector<std::pair<std::string, std::string>> renders;
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const Example& e = examples[i];
    HandState input(hand);
    input.setAmplitudesAndPalmPose(e.input.amplitudes, e.input.T_object_palm);
    HandState planned(hand);
    planned.setPosture(e.planned.posture);
    planned.setPalmPose(e.planned.T_object_palm);
    const std::string tag = e.object + (e.sigma < 0 ? "_none" : "_s" + fmt(e.sigma, 2));
    renderGrasp(hand, input, e.mesh, {}, (out / "img" / (tag + "_input.png")).string(), 240);
    renderGrasp(hand, planned, e.mesh, e.planned.contacts, (out / "img" / (tag + "_planned.png")).string(), 240);
    renders.push_back({"img/" + tag + "_input.png", "img/" + tag + "_planned.png"});
  }

  // index.html
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset='utf-8'><title>eigengrasp experiment " << args.kind
       << "</title><style>body{font-family:sans-serif;max-width:1150px;margin:2em auto}table{border-collapse:collapse}"
          "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}img{max-width:100%}</style></head><body>\n";
  html << "<h1>The paper's " << (monkey ? "monkey" : "human") << " experiment, with stand-ins</h1>\n";
  html << "<p>Hand <b>" << hand.name() << "</b> with " << b << " eigengrasps; " << objects.size() << " objects; "
       << trials.size() << " planned trials, budget " << budget << " s each, 2 annealing chains.</p>\n";
  html << "<h2>How the inputs were made</h2><p>The recorded grasps of the paper are not public. Here a <i>recorded</i> grasp is a "
          "force-closure grasp the planner found <b>without input</b> (its own seed) on each object. It becomes an input by "
          "projecting its closed posture onto the "
       << b << "-D eigengrasp subspace (least squares, held to the amplitude ranges) and adding Gaussian noise: amplitudes σ = "
       << args.noise_amplitude << " × range, palm position σ = " << 1e3 * args.noise_position << " mm per axis, palm orientation a "
       << "rotation about a random axis by N(0, " << fmt(args.noise_angle * 180.0 / std::numbers::pi, 3)
       << "°). Every variable (amplitudes and the wrist's x, y, z, θ, φ, roll) then gets that input as its target, with the "
          "confidence σ of the trial. The distances compare the planned grasp as closed (its posture projected onto the subspace, "
          "its palm orientation) with the input.</p>\n";
  html << "<h2>Results</h2><table><tr><th>σ</th><th>trials</th><th>force closure</th><th>within 1 s</th><th>mean time (ms)</th>"
          "<th>|Δa1| / range</th><th>orientation / π</th></tr>\n";
  for (const auto& s : stats)
    html << "<tr><td>" << (s.sigma < 0 ? std::string("none") : fmt(s.sigma, 2)) << "</td><td>" << s.n << "</td><td>" << s.ok << "</td><td>"
         << s.within1 << "</td><td>" << (s.ok ? fmt(1e3 * s.t_mean, 4) : "–") << "</td><td>" << fmt(s.a_mean, 3) << " ± " << fmt(s.a_sd, 2)
         << "</td><td>" << fmt(s.o_mean, 3) << " ± " << fmt(s.o_sd, 2) << "</td></tr>\n";
  html << "</table><p>All trials: " << total_ok << " / " << trials.size() << " found a form-closure grasp within " << budget << " s, "
       << total_within1 << " within 1 s; mean time to a form-closure grasp " << fmt(1e3 * mean_time, 4) << " ms (successful trials). "
       << (monkey ? "The paper reports the orientation distance falling towards 0 as σ → 1, and the amplitude distance falling but staying above 0."
                  : "The paper got 86 % (55/64) within 10 s and 3.9 s on average.")
       << " Every trial is in <a href='trials.csv'>trials.csv</a>.</p>\n";
  for (const auto& p : plots) html << "<p><img src='" << p << "'></p>\n";
  html << "<h2>Input and planned grasps</h2>\n";
  for (const auto& [in_png, pl_png] : renders)
    html << "<p>" << in_png.substr(4, in_png.size() - 14) << "<br>input (open, as given):<br><img src='" << in_png
         << "'><br>planned (closed, contacts in red):<br><img src='" << pl_png << "'></p>\n";
  html << "<h2>Objects</h2><ul>\n";
  for (const auto& o : objects) html << "<li>" << o.name << ": " << o.description << "</li>\n";
  html << "</ul></body></html>\n";
  writeFile(out / "index.html", html.str());

  std::printf("experiment %s: %zu trials, %d with a form-closure grasp within %.3g s, %d within 1 s; mean time %.1f ms\n", args.kind.c_str(),
              trials.size(), total_ok, budget, total_within1, 1e3 * mean_time);
  for (const auto& s : stats)
    std::printf("  sigma %-5s  %3d/%3d  |da1|/range %.3f ± %.3f  orientation/pi %.3f ± %.3f  mean %.1f ms\n",
                s.sigma < 0 ? "none" : fmt(s.sigma, 2).c_str(), s.ok, s.n, s.a_mean, s.a_sd, s.o_mean, s.o_sd, 1e3 * s.t_mean);
  std::printf("wrote %s (trials.csv, plots, renders)\n", (out / "index.html").c_str());
  return 0;
}

}  // namespace eigengrasp::cli
