// eigengrasp experiment monkey|human: the paper's two experiments (section IV) with operators the
// planner did not make. The recorded data are not public; the inputs come from a generative model of a
// person approaching the object (docs/ONLINE.md, "Operators"): an approach direction over the object's
// graspable sides, the palm facing the surface at a standoff, a random roll, a preshape from the hand's
// amplitude ranges, and the noise of a data glove and a magnetic tracker, or of a decoded cortical
// signal. A trial succeeds as the paper counts it: a form-closure grasp that answers the input within
// the budget, "answers" being GraspIt!'s on-line acceptance (distanceOutsideApproach ≤ 1: within 45° and
// 50 mm across the approach); any form closure is reported beside it. Every trial goes to trials.csv;
// gnuplot draws the plots; a few grasps are rendered (input and planned); index.html ties them together.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "eigengrasp/pipelines/experiment.hpp"
#include "eigengrasp/pipelines/pictures.hpp"
#include "support.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/core/primitives.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"

namespace eigengrasp {
using namespace io;
namespace fs = std::filesystem;

namespace {

using NamedObject = ExperimentObject;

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

using Trial = ExperimentTrial;

double angleBetween(const Transform& a, const Transform& b) { return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(); }

std::string fmt(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

ExperimentResult runExperiment(const ExperimentOptions& args, const TerminationCondition& stop_all) {
  const bool monkey = args.kind == "monkey";
  if (!monkey && args.kind != "human") throw Error(ErrorCode::InvalidArgument, "experiment", "unknown experiment '" + args.kind + "' (monkey, human)");
  if (args.trials < 1 || args.trials > 1000) throw Error(ErrorCode::InvalidArgument, "--trials", "must be in [1, 1000]");
  if (args.max_steps < 0) throw Error(ErrorCode::InvalidArgument, "--max-steps", "must be ≥ 0 (0: no step limit)");
  const NoiseModel& noise = noiseModel(args.op);
  if (!(args.budget >= 0.0 && args.budget <= 86400.0)) throw Error(ErrorCode::InvalidArgument, "budget", "must be in (0, 86400] s (0: the default)");
  if (!(args.confidence >= 0.0 && args.confidence <= 1.0)) throw Error(ErrorCode::InvalidArgument, "confidence", "σ must be in [0, 1]");
  if (args.threads < 1 || args.threads > 256) throw Error(ErrorCode::InvalidArgument, "threads", "must be in [1, 256]");
  const double budget = args.budget > 0.0 ? args.budget : monkey ? 2.0 : 10.0;
  ExperimentResult res;
  res.options = args;
  res.options.budget = budget;
  res.noise = &noise;

  res.hand = std::make_shared<const HandModel>(HandModel::load(resolveHandFile(monkey ? "monkey20" : "human20")));
  const HandModel& hand = *res.hand;
  std::vector<NamedObject>& objects = res.objects;
  if (monkey) {
    objects = iros08Objects(1.0);
  } else {  // human scale: the bundled YCB mug and can, and six primitives at twice the monkey's size
    objects.push_back({"mug", std::make_shared<const Mesh>(loadMesh(resolveObjectFile("mug")).mesh), "YCB 025_mug"});
    objects.push_back({"soup_can", std::make_shared<const Mesh>(loadMesh(resolveObjectFile("soup_can")).mesh), "YCB 005_tomato_soup_can"});
    for (auto& o : iros08Objects(2.0))
      if (o.name != "SmallPrecision07" && o.name != "smallCone09" && o.name != "ThinBox04") objects.push_back(o);
  }
  res.sigmas = monkey ? std::vector<double>{-1, 0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}
                                            : std::vector<double>{args.confidence};
  const std::vector<double>& sigmas = res.sigmas;
  // monkey: --trials inputs per object, each planned at every σ (9 × 5 × 12 = 540 by default);
  // human: the paper's 64 targets, 8 per object, each a new approach (after a failure the operator picks
  // a new one, and every target here is one).
  const int inputs_per_object = monkey ? args.trials : 8;
  const int total = static_cast<int>(objects.size()) * inputs_per_object * static_cast<int>(sigmas.size());
  std::mt19937_64 operator_rng(args.seed * 7919ULL + 17);

  std::vector<Trial>& trials = res.trials;
  std::vector<ExperimentExample>& examples = res.examples;
  for (const auto& obj : objects) {
    PlannerOptions o;
    o.max_grasps = 1;
    o.threads = args.threads;
    const GraspSearchSpace space(hand, obj.mesh->bounds());
    const auto& vars = space.variables();
    Scene scene;
    const int body = scene.addBody(obj.mesh);
    scene.commit();
    for (int k = 0; k < inputs_per_object; ++k) {
      const OperatorInput in = measure(hand, space, approachPalm(hand, *obj.mesh, scene, body, 0.01, 0.03, operator_rng), preshape(hand, operator_rng), noise, operator_rng);
      for (double sigma : sigmas) {
        if (res.stopped == StopReason::None) res.stopped = stop_all.why({static_cast<long>(trials.size()), 0});
        if (res.stopped != StopReason::None) break;
        std::vector<PlannerTarget> targets;
        if (sigma >= 0.0)
          for (std::size_t v = 0; v < in.values.size(); ++v) targets.push_back({vars[v].name, in.values[v], sigma});
        PlannerOptions po = o;
        po.seed = args.seed * 1000003ULL + static_cast<std::uint64_t>(trials.size()) + 1;
        po.max_grasps = 1000;  // go on until one answers the input (or the budget ends)
        const GraspPlanner planner(hand, obj.mesh, po);
        // Stop at the first grasp that answers the input (GraspIt!'s on-line acceptance), or the budget.
        const Transform A_input = in.T_object_palm * hand.T_palm_approach();
        auto answers = [&](const PlannedGrasp& g) { return distanceOutsideApproach(A_input, g.T_object_palm * hand.T_palm_approach()) <= 1.0; };
        auto answered = std::make_shared<std::atomic<bool>>(false);
        TerminationCondition stop = TerminationCondition::timeBudget(budget) || TerminationCondition::cancelled(answered) || stop_all;
        if (args.max_steps > 0) stop = stop || TerminationCondition::stepLimit(args.max_steps);
        const PlanResult r = planner.plan(targets, stop,
                                          [&](const PlannedGrasp& g) {
                                            if (answers(g)) answered->store(true);
                                          });
        Trial tr;
        tr.object = obj.name;
        tr.input = k;
        tr.sigma = sigma;
        tr.seed = po.seed;
        tr.closure = !r.grasps.empty();
        tr.a1_input = in.amplitudes[0];
        tr.time = budget;
        // Time: to the first grasp that answers. Distances: of the first form-closure grasp the planner
        // returned (Fig. 3 averages over planned form-closure grasps, not over those it accepted).
        const PlannedGrasp* answering = nullptr;
        auto earlier = [](const PlannedGrasp& x, const PlannedGrasp& y) { return x.step != y.step ? x.step < y.step : x.chain < y.chain; };
        for (const auto& g : r.grasps)
          if (answers(g) && (!answering || earlier(g, *answering))) answering = &g;
        tr.answers = answering != nullptr;
        if (answering) tr.time = answering->time_found;
        if (tr.closure) {
          const PlannedGrasp* p = &*std::min_element(r.grasps.begin(), r.grasps.end(), earlier);
          // The planned grasp as executed: its closed posture projected onto the subspace, as the input was
          // (the searched pre-grasp amplitude is kept too).
          tr.a1_searched = p->amplitudes[0];
          tr.a1_planned = hand.eigengrasps().project(p->posture)[0];
          tr.a1_distance = std::abs(tr.a1_planned - in.amplitudes[0]) / vars[0].range();
          tr.orientation = angleBetween(p->T_object_palm, in.T_object_palm);
          tr.position = (p->T_object_palm.translation() - in.T_object_palm.translation()).norm();
          tr.outside = distanceOutsideApproach(A_input, p->T_object_palm * hand.T_palm_approach());
          tr.epsilon = p->quality.epsilon;
          const bool wanted = (monkey && k == 0 && (sigma == -1.0 || sigma == 0.5 || sigma == 0.9) && examples.size() < 9 &&
                               (obj.name == "LargeCylinder03" || obj.name == "ThickBox05" || obj.name == "largeCone10")) ||
                              (!monkey && k == 0 && examples.size() < 4);
          if (wanted) examples.push_back({obj.name, obj.mesh, in, *p, sigma});
        }
        trials.push_back(tr);
        if (args.progress) args.progress(static_cast<int>(trials.size()), total, obj.name + (sigma < 0 ? " no target" : " σ " + fmt(sigma, 2)));
      }
    }
  }

  // Statistics per σ: success both ways; distances (mean ± sd) over the trials with a form-closure grasp,
  // as the paper averages over form-closure grasps.
  using Stat = ExperimentStat;
  auto meanSd = [](const std::vector<double>& v, double& m, double& sd) {
    m = sd = 0.0;
    if (v.empty()) return;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) sd += (x - m) * (x - m);
    sd = v.size() > 1 ? std::sqrt(sd / static_cast<double>(v.size() - 1)) : 0.0;
  };
  std::vector<Stat>& stats = res.stats;
  for (double sigma : sigmas) {
    Stat s;
    s.sigma = sigma;
    std::vector<double> a, searched, o, times;
    const double a_range = hand.eigengrasps().amplitudeMax()[0] - hand.eigengrasps().amplitudeMin()[0];
    for (const auto& t : trials) {
      if (t.sigma != sigma) continue;
      ++s.n;
      if (!t.closure) continue;
      ++s.closure;
      a.push_back(t.a1_distance);
      searched.push_back(std::abs(t.a1_searched - t.a1_input) / a_range);
      o.push_back(t.orientation / std::numbers::pi);
      if (!t.answers) continue;
      ++s.answers;
      if (t.time <= 1.0) ++s.answers_within1;
      times.push_back(t.time);
    }
    meanSd(a, s.a_mean, s.a_sd);
    meanSd(searched, s.s_mean, s.s_sd);
    meanSd(o, s.o_mean, s.o_sd);
    meanSd(times, s.t_mean, s.t_sd);
    stats.push_back(s);
  }
  int& total_closure = res.total_closure;
  int& total_answers = res.total_answers;
  double total_time = 0.0;
  for (const auto& s : stats) total_closure += s.closure, total_answers += s.answers;
  for (const auto& t : trials)
    if (t.answers) total_time += t.time;
  res.mean_time = total_answers ? total_time / total_answers : std::nan("");
  return res;
}


void writeExperimentReport(const ExperimentResult& res, const fs::path& out) {
  const ExperimentOptions& args = res.options;
  const bool monkey = args.kind == "monkey";
  const HandModel& hand = *res.hand;
  const NoiseModel& noise = *res.noise;
  const auto& trials = res.trials;
  const auto& stats = res.stats;
  const auto& examples = res.examples;
  const auto& objects = res.objects;
  const double budget = args.budget;
  const int b = hand.eigengrasps().dimension();
  const int total_closure = res.total_closure, total_answers = res.total_answers;
  const double mean_time = res.mean_time;
  std::error_code ec;
  fs::create_directories(out / "img", ec);
  if (ec) throw Error(ErrorCode::InvalidArgument, out.string(), "cannot create the output folder: " + ec.message());
  // trials.csv
  std::ostringstream csv;
  csv << "experiment,operator,object,input,sigma,seed,form_closure,answers,time_s,a1_input,a1_searched,a1_planned,a1_distance,orientation_rad,"
         "orientation_distance,position_m,outside_approach,epsilon\n";
  for (const auto& t : trials) {
    auto f = [&](double v) { return t.closure ? fmt(v, 6) : std::string(); };
    csv << args.kind << ',' << args.op << ',' << t.object << ',' << t.input << ',' << (t.sigma < 0 ? std::string("none") : fmt(t.sigma, 2)) << ','
        << t.seed << ',' << t.closure << ',' << t.answers << ',' << fmt(t.time, 6) << ',' << fmt(t.a1_input, 6) << ',' << f(t.a1_searched) << ','
        << f(t.a1_planned) << ',' << f(t.a1_distance) << ',' << f(t.orientation) << ',' << f(t.orientation / std::numbers::pi) << ','
        << f(t.position) << ',' << f(t.outside) << ',' << f(t.epsilon) << '\n';
  }
  writeFile(out / "trials.csv", csv.str());

  // Plots (gnuplot): the paper's Fig. 3 for the monkey (−0.2 stands for no input), times for both.
  std::vector<std::string> plots;
  if (monkey) {
    std::ostringstream dat;
    dat << "# sigma a1_mean a1_sd orientation_mean orientation_sd answering_fraction closure_fraction a1_searched_mean a1_searched_sd  (sigma -0.2: no input)\n";
    for (const auto& s : stats)
      dat << (s.sigma < 0 ? -0.2 : s.sigma) << ' ' << s.a_mean << ' ' << s.a_sd << ' ' << s.o_mean << ' ' << s.o_sd << ' '
          << static_cast<double>(s.answers) / std::max(s.n, 1) << ' ' << static_cast<double>(s.closure) / std::max(s.n, 1) << ' ' << s.s_mean
          << ' ' << s.s_sd << '\n';
    writeFile(out / "fig3.dat", dat.str());
    writeFile(out / "fig3.gp",
              "set terminal pngcairo size 1100,450 font 'Sans,11'\nset output '" + (out / "fig3.png").string() +
                  "'\nset multiplot layout 1,2 title 'Planned vs input grasp against the input confidence (" + std::to_string(trials.size()) +
                  " trials, " + noise.name + ")'\nset xrange [-0.3:1.05]\nset grid\nset xlabel 'input confidence σ (-0.2: no input)'\n"
                  "set yrange [0:1]\nset ylabel 'normalised distance'\nset title 'Difference from the input (form-closure grasps, mean ± sd)'\n"
                  "plot '" + (out / "fig3.dat").string() + "' using 1:2:3 with yerrorlines lw 2 pt 7 lc rgb '#1f4fbf' title 'first eigengrasp |Δa1| / range (closed grasp)', "
                  "'' using 1:8 with linespoints lw 1 pt 6 lc rgb '#7f9fdf' title '… of the searched pre-grasp', "
                  "'' using 1:4:5 with yerrorlines lw 2 pt 5 dt 2 lc rgb '#d62728' title 'wrist orientation, angle / π'\n"
                  "set title 'Trials with a form-closure grasp'\nset ylabel 'fraction of trials'\n"
                  "plot '" + (out / "fig3.dat").string() + "' using 1:7 with linespoints lw 2 pt 7 lc rgb '#777777' title 'any form closure', "
                  "'' using 1:6 with linespoints lw 2 pt 7 lc rgb '#2ca02c' title 'answering the input (≤ 45°, ≤ 50 mm)'\n"
                  "unset multiplot\n");
    runGnuplot(out / "fig3.gp");
    plots.push_back("fig3.png");
  }
  {
    std::ostringstream dat;
    for (const auto& t : trials)
      if (t.answers) dat << (t.sigma < 0 ? -0.2 : t.sigma) << ' ' << 1e3 * t.time << '\n';
    writeFile(out / "times.dat", dat.str());
    writeFile(out / "times.gp",
              "set terminal pngcairo size 700,450 font 'Sans,11'\nset output '" + (out / "times.png").string() +
                  "'\nset title 'Time to the first answering form-closure grasp'\nset logscale y\nset grid\n"
                  "set xlabel 'input confidence σ (-0.2: no input)'\nset ylabel 'ms'\nset xrange [-0.3:1.05]\n"
                  "plot '" + (out / "times.dat").string() + "' using ($1+0.02*(rand(0)-0.5)):2 with points pt 7 ps 0.5 title 'trial'\n");
    runGnuplot(out / "times.gp");
    plots.push_back("times.png");
  }
  // Renders: input (the hand at the input amplitudes and palm pose, open) and planned (closed) grasps.
  std::vector<std::pair<std::string, std::string>> renders;
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const ExperimentExample& e = examples[i];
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
  html << "<h1>The paper's " << (monkey ? "monkey" : "human") << " experiment, with generated operators</h1>\n";
  html << "<p>Hand <b>" << hand.name() << "</b> with " << b << " eigengrasps; " << objects.size() << " objects; " << trials.size()
       << " planned trials, budget " << budget << " s each, " << args.threads << " threads.</p>\n";
  html << "<h2>How the inputs were made</h2><p>The recorded grasps of the paper are not public, and inputs the planner made itself "
          "would test nothing. Each input comes from a generative model of a person approaching the object: an approach direction "
          "drawn uniformly over the object's graspable sides (any direction but within 60° of straight up, from beneath its support); "
          "the palm facing the surface where the approach ray through the centre of mass meets it, its approach axis along the inward "
          "normal, at a standoff of 1–3 cm and a random roll; a preshape drawn from the central half of each eigengrasp amplitude's "
          "range. Then the operator's sensors add their noise (<b>"
       << noise.name << "</b>): " << fmt(noise.joint * 180.0 / std::numbers::pi, 3) << "° per joint (the posture then projected onto the subspace), "
       << fmt(1e3 * noise.position, 3) << " mm per axis and " << fmt(noise.angle * 180.0 / std::numbers::pi, 3) << "° on the palm. Sources: " << noise.source
       << ". Every variable (amplitudes and the wrist's x, y, z, θ, φ, roll) gets the measured input as its target, with the "
          "confidence σ of the trial.</p>\n";
  html << "<p>A trial <b>answers</b> the input as GraspIt!'s on-line planner accepts a solution: the closed grasp's palm within 45° of the "
          "input's and within 50 mm of it across the approach direction (distanceOutsideApproach ≤ 1). The planner goes on until one "
          "answers or the budget ends; <b>any form closure</b> counts every trial that found a form-closure grasp at all. The distances "
          "compare the first planned form-closure grasp as closed (its posture projected onto the subspace, as the paper does) with the "
          "input; the searched pre-grasp's amplitude is plotted too.</p>\n";
  html << "<h2>Results</h2><table><tr><th>σ</th><th>trials</th><th>any form closure</th><th>answering</th><th>answering within 1 s</th>"
          "<th>mean time to answer (ms)</th><th>|Δa1| / range</th><th>orientation / π</th></tr>\n";
  for (const auto& s : stats)
    html << "<tr><td>" << (s.sigma < 0 ? std::string("none") : fmt(s.sigma, 2)) << "</td><td>" << s.n << "</td><td>" << s.closure << "</td><td>"
         << s.answers << "</td><td>" << s.answers_within1 << "</td><td>" << (s.answers ? fmt(1e3 * s.t_mean, 4) : "–") << "</td><td>"
         << fmt(s.a_mean, 3) << " ± " << fmt(s.a_sd, 2) << "</td><td>" << fmt(s.o_mean, 3) << " ± " << fmt(s.o_sd, 2) << "</td></tr>\n";
  html << "</table><p>All trials: " << total_answers << " / " << trials.size() << " answered the input within " << budget << " s ("
       << total_closure << " found some form-closure grasp); mean time to the answering grasp " << fmt(1e3 * mean_time, 4) << " ms. "
       << (monkey ? "The paper reports the orientation distance falling towards 0 as σ → 1, and the amplitude distance falling but staying above 0."
                  : "The paper got 86 % (55/64) within 10 s and 3.9 s on average.")
       << " Every trial is in <a href='trials.csv'>trials.csv</a>.</p>\n";
  for (const auto& p : plots) html << "<p><img src='" << p << "'></p>\n";
  html << "<h2>Input and planned grasps</h2>\n";
  for (const auto& [in_png, pl_png] : renders)
    html << "<p>" << in_png.substr(4, in_png.size() - 14) << "<br>input (open, as measured):<br><img src='" << in_png
         << "'><br>planned (closed, contacts in red):<br><img src='" << pl_png << "'></p>\n";
  html << "<h2>Objects</h2><ul>\n";
  for (const auto& o : objects) html << "<li>" << o.name << ": " << o.description << "</li>\n";
  html << "</ul></body></html>\n";
  writeFile(out / "index.html", html.str());

}


}  // namespace eigengrasp
