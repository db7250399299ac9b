// The Python module `eigengrasp` (its native part, eigengrasp._core): hands and meshes, planning with
// targets (numpy in and out, the GIL released while planning), the on-line planner with a Python
// callback, running a scene, eval (one trial at a time for a distributed run, or the whole run), and
// grasps in and out. docs/PYTHON.md has the tour; python/eigengrasp/__init__.py adds the Dask runner.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <map>
#include <mutex>

#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/perception/symmetry.hpp"
#include "eigengrasp/pipelines/dexgraspbench.hpp"
#include "eigengrasp/pipelines/eval.hpp"
#include "eigengrasp/pipelines/experiment.hpp"
#include "eigengrasp/pipelines/grasp_io.hpp"
#include "eigengrasp/pipelines/hand_new.hpp"
#include "eigengrasp/pipelines/localize_cloud.hpp"
#include "eigengrasp/pipelines/pictures.hpp"
#include "eigengrasp/pipelines/plan_for.hpp"
#include "eigengrasp/pipelines/reach_scene.hpp"
#include "eigengrasp/pipelines/run.hpp"
#include "eigengrasp/pipelines/simulate.hpp"
#include "eigengrasp/pipelines/targets.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/online_planner.hpp"
#include "eigengrasp/simulation/validate.hpp"

namespace py = pybind11;
using namespace eigengrasp;

namespace {

Eigen::Matrix4d matrix(const Transform& T) {
  return T.matrix();
}
Transform transform(const Eigen::Matrix4d& M) {
  if (!M.allFinite()) throw Error(ErrorCode::InvalidArgument, "pose", "the 4×4 matrix is not finite");
  Transform T = Transform::Identity();
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw Error(ErrorCode::InvalidArgument, "pose", "the 4×4 matrix's rotation is not a rotation");
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

// Targets from Python: {name: (value, confidence)} or [(name, value, confidence)].
std::vector<PlannerTarget> targetsFrom(const py::object& o) {
  std::vector<PlannerTarget> out;
  if (o.is_none()) return out;
  if (py::isinstance<py::dict>(o)) {
    for (auto kv : o.cast<py::dict>()) {
      const auto vc = kv.second.cast<std::pair<double, double>>();
      out.push_back({kv.first.cast<std::string>(), vc.first, vc.second});
    }
    return out;
  }
  for (auto item : o) {
    const auto t = item.cast<std::tuple<std::string, double, double>>();
    out.push_back({std::get<0>(t), std::get<1>(t), std::get<2>(t)});
  }
  return out;
}

TerminationCondition until(double budget, long max_steps, int max_grasps) {
  if (!(budget > 0 && budget <= 86400)) throw Error(ErrorCode::InvalidArgument, "budget", "must be in (0, 86400] s");
  if (max_steps < 0) throw Error(ErrorCode::InvalidArgument, "max_steps", "must be ≥ 0 (0: none)");
  TerminationCondition stop = TerminationCondition::timeBudget(budget) || TerminationCondition::solutions(max_grasps);
  if (max_steps > 0) stop = stop || TerminationCondition::stepLimit(max_steps);
  return stop;
}

// A planner with its hand and mesh kept alive.
struct Planner {
  std::shared_ptr<const HandModel> hand;
  std::shared_ptr<const Mesh> mesh;
  PlannerOptions options;
  std::unique_ptr<GraspPlanner> planner;
  Planner(std::shared_ptr<const HandModel> h, std::shared_ptr<const Mesh> m, int threads, int chains,
          std::uint64_t seed, int max_grasps, const std::string& energy, const std::optional<std::string>& validate,
          std::optional<double> closure_friction, std::optional<double> min_epsilon,
          const std::optional<std::pair<std::array<double, 3>, double>>& approach_cone, const std::string& plan_for,
          std::optional<double> min_margin, const std::optional<std::string>& plan_on)
      : hand(std::move(h)) {
    const std::optional<PlanFor> purpose = parsePlanFor(plan_for);
    if (!purpose) throw Error(ErrorCode::InvalidArgument, "plan_for", "'" + plan_for + "' is not physics or geometry");
    PlanProfileOverrides overrides{closure_friction, min_epsilon, min_margin, std::nullopt};
    if (plan_on) {
      overrides.plan_on = parsePlanOn(*plan_on);
      if (!overrides.plan_on)
        throw Error(ErrorCode::InvalidArgument, "plan_on", "'" + *plan_on + "' is not mesh or hulls");
    }
    const PlanProfile profile = planProfile(*purpose, *hand, overrides);
    PlanningObject object;
    {
      py::gil_scoped_release release;  // a first decomposition takes seconds
      object = planningObject(m, profile.plan_on, validate.has_value());
    }
    mesh = object.shape;
    options.threads = threads, options.chains = chains, options.seed = seed, options.max_grasps = max_grasps;
    applyPlanProfile(profile, options);
    if (approach_cone)
      options.approach_cone = ApproachCone{
          Vec3(approach_cone->first[0], approach_cone->first[1], approach_cone->first[2]), approach_cone->second};
    options.energy = energyTypeFromString(energy);
    if (validate) {  // keep only grasps that hold in MuJoCo
      SimSettings ss;
      const auto protocol = parseSimProtocol(*validate);
      if (!protocol)
        throw Error(ErrorCode::InvalidArgument, "validate_in_simulation",
                    "'" + *validate + "' is not force or tabletop");
      ss.protocol = *protocol;
      options.accept = heldInSimulation(std::make_shared<const SimulationModel>(*hand, *object.pieces, ss, "object"));
    }
    planner = std::make_unique<GraspPlanner>(*hand, mesh, options);
  }
  PlanResult plan(const py::object& targets, double budget, long max_steps) {
    const std::vector<PlannerTarget> t = targetsFrom(targets);
    const TerminationCondition stop = until(budget, max_steps, options.max_grasps);
    py::gil_scoped_release release;
    return planner->plan(t, stop);
  }
  std::vector<std::string> variables() const {
    std::vector<std::string> v;
    for (const auto& x : planner->searchSpace().variables()) v.push_back(x.name);
    return v;
  }
};

// MuJoCo for one hand and object: a model and one workspace (a Python object is used from one thread at a time).
struct Simulator {
  std::shared_ptr<const HandModel> hand;
  std::shared_ptr<const SimulationModel> model;
  std::unique_ptr<SimulationData> data;
  Simulator(std::shared_ptr<const HandModel> h, std::shared_ptr<const Mesh> mesh, const std::string& protocol,
            double friction, double squeeze, const std::string& squeeze_recipe)
      : hand(std::move(h)) {
    const auto p = parseSimProtocol(protocol);
    if (!p) throw Error(ErrorCode::InvalidArgument, "protocol", "'" + protocol + "' is not force or tabletop");
    SimSettings s;
    s.protocol = *p, s.friction = friction, s.squeeze = squeeze;
    s.squeeze_recipe = requireSqueezeRecipe(squeeze_recipe, "squeeze_recipe");
    model = std::make_shared<const SimulationModel>(*hand, decomposeConvexCached(*mesh), s, "object");
    data = std::make_unique<SimulationData>(*model);
  }
  py::dict simulate(const Eigen::Matrix4d& T, const Eigen::VectorXd& posture,
                    const std::optional<Eigen::VectorXd>& pre_grasp, const std::optional<Eigen::VectorXd>& squeeze) {
    return run(T, posture, {}, pre_grasp.value_or(Eigen::VectorXd()), squeeze.value_or(Eigen::VectorXd()));
  }
  py::dict run(const Eigen::Matrix4d& T, const Eigen::VectorXd& posture, std::vector<SimContact> contacts,
               Eigen::VectorXd pre_grasp = {}, Eigen::VectorXd squeeze = {}) {
    if (!T.allFinite() || orthonormalityError(T.topLeftCorner<3, 3>()) > 1e-6 ||
        !T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
      throw Error(ErrorCode::InvalidArgument, "T_object_palm",
                  "not a rigid transform (a finite 4×4 with an orthonormal rotation)");
    Transform palm = Transform::Identity();
    palm.matrix() = T;
    SimResult r;
    {
      py::gil_scoped_release release;
      SimGrasp g;
      g.T_object_palm = palm;
      g.pre_grasp = std::move(pre_grasp);
      g.grasp = posture;
      g.squeeze = std::move(squeeze);
      g.contacts = std::move(contacts);
      r = simulateGrasp(*model, *data, g);
    }
    py::dict d;
    d["held"] = r.held();
    d["outcome"] = toString(r.outcome);
    d["reason"] = r.reason;
    d["failed_direction"] =
        r.failed_direction >= 0 ? py::object(py::str(pushDirectionName(r.failed_direction))) : py::object(py::none());
    d["translation_m"] = r.translation;
    d["rotation_deg"] = r.rotation * 180.0 / M_PI;
    d["penetration_m"] = r.penetration;
    d["contacts"] = r.contacts;
    d["steps"] = r.steps;
    d["squeeze_recipe"] = toString(r.squeeze_recipe);
    d["force_margin_n"] = r.force_margin;
    return d;
  }
};

// The on-line planner: its callback runs on the planner's threads, with the GIL taken there; an
// exception in it is kept and raised by the next call from Python (it never leaves the thread).
struct Online {
  std::shared_ptr<const HandModel> hand;
  std::shared_ptr<const Mesh> mesh;
  py::function callback;
  std::mutex error_mutex;
  std::string error;
  std::unique_ptr<OnlinePlanner> planner;
  Online(std::shared_ptr<const HandModel> h, std::shared_ptr<const Mesh> m, py::function cb, double budget,
         int max_grasps, int threads, std::uint64_t seed)
      : hand(std::move(h)), mesh(std::move(m)), callback(std::move(cb)) {
    OnlineOptions o;
    o.intent_budget = budget;
    o.planner.max_grasps = max_grasps;
    o.planner.threads = threads;
    o.planner.seed = seed;
    planner = std::make_unique<OnlinePlanner>(*hand, mesh, o, [this](const OnlineEvent& e) {
      py::gil_scoped_acquire gil;
      try {
        callback(e);
      } catch (py::error_already_set& err) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = err.what();
      }
    });
  }
  ~Online() { close(); }
  void raiseKept() {
    std::string e;
    {
      const std::lock_guard<std::mutex> lock(error_mutex);
      e.swap(error);
    }
    if (!e.empty()) throw std::runtime_error("the on-line callback raised: " + e);
  }
  void submit(std::uint64_t sequence, const std::optional<Eigen::Matrix4d>& palm,
              const std::optional<Eigen::VectorXd>& amplitudes, const py::object& confidence, bool clear) {
    raiseKept();
    OperatorIntent in;
    in.sequence = sequence;
    if (palm) in.T_object_palm = transform(*palm);
    in.amplitudes = amplitudes;
    in.clear = clear;
    if (py::isinstance<py::dict>(confidence))
      in.confidence = confidence.cast<std::map<std::string, double>>();
    else
      in.confidence_all = confidence.cast<double>();
    py::gil_scoped_release release;  // the pool may answer inside submit, on this thread (the callback takes the GIL)
    planner->submit(in);
  }
  bool waitIdle(double timeout) {
    bool idle;
    {
      py::gil_scoped_release release;
      idle = planner->waitIdle(timeout);
    }
    raiseKept();
    return idle;
  }
  void close() {
    if (!planner) return;
    py::gil_scoped_release release;  // the threads may be waiting for the GIL in a callback
    planner->stop();
    planner.reset();
  }
};

// An evaluator and its dataset's trials per dataset file, kept for the process (a distributed worker
// runs many trials of one: neither the models nor the cross product are made again per trial).
struct LoadedDataset {
  explicit LoadedDataset(EvalDataset d) : trials(evalTrials(d)), evaluator(std::move(d)) {}
  std::vector<EvalTrial> trials;
  Evaluator evaluator;
};
std::shared_ptr<const LoadedDataset> evaluatorFor(const std::filesystem::path& dataset) {
  static std::mutex m;
  static std::map<std::string, std::shared_ptr<const LoadedDataset>> cache;
  const std::string key = std::filesystem::absolute(dataset).string();
  const std::lock_guard<std::mutex> lock(m);
  auto& e = cache[key];
  if (!e) e = std::make_shared<const LoadedDataset>(loadEvalDataset(dataset));
  return e;
}

py::dict trialDict(const EvalTrial& t, int index) {
  py::dict d;
  d["index"] = index, d["id"] = t.id(), d["hand"] = t.hand, d["object"] = t.object, d["sigma"] = t.sigma,
  d["seed"] = t.seed;
  return d;
}

py::dict rowDict(const TrialRow& r) {
  py::dict d;
  d["trial"] = r.trial, d["hand"] = r.hand, d["object"] = r.object, d["sigma"] = r.sigma, d["seed"] = r.seed,
  d["found"] = r.found;
  d["time_found"] = r.time_found, d["epsilon"] = r.epsilon, d["steps"] = r.steps;
  d["T_object_palm"] = matrix(r.T_object_palm);
  d["posture"] = r.posture;
  d["reached"] = r.reached ? py::cast(*r.reached) : py::none();
  d["sim_held"] = r.sim_held ? py::cast(*r.sim_held) : py::none();
  d["closing_start"] = r.closing_start, d["squeeze"] = r.squeeze, d["squeeze_recipe"] = r.squeeze_recipe;
  d["force_plan"] = r.force_plan, d["grip_n"] = r.grip, d["margin_n"] = r.margin;
  Eigen::MatrixXd forces(static_cast<Eigen::Index>(r.forces.size()), 3);
  for (std::size_t k = 0; k < r.forces.size(); ++k) forces.row(static_cast<Eigen::Index>(k)) = r.forces[k].transpose();
  d["contact_forces"] = forces;
  d["csv"] = r.csvLine();
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "eigengrasp: eigengrasp planning with operator targets and confidence (the native part)";
  // Errors: an eigengrasp::Error becomes ValueError (bad input) or FileNotFoundError, with its one line.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      if (e.code() == ErrorCode::FileNotFound)
        PyErr_SetString(PyExc_FileNotFoundError, e.what());
      else
        PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<HandModel, std::shared_ptr<HandModel>>(m, "Hand", "A hand model (datasets/hands or a hand.yaml)")
      .def_property_readonly("name", &HandModel::name)
      .def_property_readonly("posture_joints", &HandModel::postureJoints)
      .def_property_readonly("eigengrasps", [](const HandModel& h) { return h.eigengrasps().dimension(); })
      .def_property_readonly("amplitude_min",
                             [](const HandModel& h) { return Eigen::VectorXd(h.eigengrasps().amplitudeMin()); })
      .def_property_readonly("amplitude_max",
                             [](const HandModel& h) { return Eigen::VectorXd(h.eigengrasps().amplitudeMax()); })
      .def_property_readonly("open_posture", [](const HandModel& h) { return Eigen::VectorXd(h.openPosture()); })
      .def("__repr__", [](const HandModel& h) { return "<eigengrasp.Hand " + h.name() + ">"; });
  m.def(
      "load_hand",
      [](const std::string& name) { return std::make_shared<HandModel>(HandModel::load(resolveHandFile(name))); },
      py::arg("name_or_path"), "A hand by name (datasets/hands/<name>) or hand.yaml path");

  py::class_<Mesh, std::shared_ptr<Mesh>>(m, "Mesh", "A triangle mesh, metres")
      .def_property_readonly("vertices",
                             [](const Mesh& x) {
                               Eigen::MatrixX3d v(static_cast<Eigen::Index>(x.vertices().size()), 3);
                               for (std::size_t i = 0; i < x.vertices().size(); ++i)
                                 v.row(static_cast<Eigen::Index>(i)) = x.vertices()[i].transpose();
                               return v;
                             })
      .def_property_readonly("faces",
                             [](const Mesh& x) {
                               Eigen::Matrix<int, Eigen::Dynamic, 3> f(static_cast<Eigen::Index>(x.faces().size()), 3);
                               for (std::size_t i = 0; i < x.faces().size(); ++i)
                                 for (int k = 0; k < 3; ++k)
                                   f(static_cast<Eigen::Index>(i), k) = x.faces()[i][static_cast<std::size_t>(k)];
                               return f;
                             })
      .def("__repr__",
           [](const Mesh& x) { return "<eigengrasp.Mesh " + std::to_string(x.vertices().size()) + " vertices>"; });
  m.def(
      "load_mesh",
      [](const std::string& name) { return std::make_shared<Mesh>(loadMesh(resolveObjectFile(name)).mesh); },
      py::arg("name_or_path"), "An object mesh by name (datasets/objects/<name>) or a mesh file (OBJ, STL, PLY, ...)");
  m.def(
      "simulated_shape",
      [](const Mesh& mesh) {
        py::gil_scoped_release release;
        return std::make_shared<Mesh>(simulatedShape(decomposeConvexCached(mesh)));
      },
      py::arg("mesh"),
      "The object as the simulation sees it: its convex decomposition (cached) as one mesh, to plan grasps that are "
      "simulated");

  py::class_<PlannedGrasp>(m, "Grasp", "A form-closure grasp, in the object's frame")
      .def_property_readonly("T_object_palm", [](const PlannedGrasp& g) { return matrix(g.T_object_palm); })
      .def_readonly("amplitudes", &PlannedGrasp::amplitudes)
      .def_readonly("pre_grasp", &PlannedGrasp::pre_grasp)
      .def_readonly("posture", &PlannedGrasp::posture)
      .def_property_readonly(
          "closing_start", [](const PlannedGrasp& g) { return g.squeeze.pre_grasp; },
          "Where the fingers start the closing (DexGraspBench's pre-grasp): the grasp opened 0.1 rad")
      .def_property_readonly(
          "squeeze", [](const PlannedGrasp& g) { return g.squeeze.posture; }, "The servo targets that press the object")
      .def_property_readonly("squeeze_recipe",
                             [](const PlannedGrasp& g) { return std::string(toString(g.squeeze.recipe)); })
      .def_property_readonly(
          "contact_forces",
          [](const PlannedGrasp& g) {
            Eigen::MatrixXd f(static_cast<Eigen::Index>(g.squeeze.forces.size()), 3);
            for (std::size_t i = 0; i < g.squeeze.forces.size(); ++i)
              f.row(static_cast<Eigen::Index>(i)) = g.squeeze.forces[i].transpose();
            return f;
          },
          "Per contact, the force the squeeze was planned from (object frame), N: an n × 3 array")
      .def_property_readonly(
          "force_margin", [](const PlannedGrasp& g) { return g.squeeze.margin; },
          "N: the largest push along ±x, ±y, ±z the planned forces resist at μ 0.6")
      .def_property_readonly("values",
                             [](const PlannedGrasp& g) {
                               return Eigen::Map<const Eigen::VectorXd>(g.values.data(),
                                                                        static_cast<Eigen::Index>(g.values.size()));
                             })
      .def_property_readonly("epsilon", [](const PlannedGrasp& g) { return g.quality.epsilon; })
      .def_property_readonly("volume", [](const PlannedGrasp& g) { return g.quality.volume; })
      .def_property_readonly("contacts", [](const PlannedGrasp& g) { return g.contacts.size(); })
      .def_readonly("time_found", &PlannedGrasp::time_found)
      .def_property_readonly("answers", [](const PlannedGrasp& g) { return g.intent.answers; })
      .def_property_readonly("orientation_to_intent", [](const PlannedGrasp& g) { return g.intent.orientation; })
      .def_property_readonly("position_to_intent", [](const PlannedGrasp& g) { return g.intent.position; })
      .def("__repr__",
           [](const PlannedGrasp& g) { return "<eigengrasp.Grasp ε " + std::to_string(g.quality.epsilon) + ">"; });

  py::class_<PlanResult>(m, "PlanResult")
      .def_property_readonly("status", [](const PlanResult& r) { return std::string(toString(r.status)); })
      .def_readonly("reason", &PlanResult::reason)
      .def_readonly("grasps", &PlanResult::grasps)
      .def_readonly("answering", &PlanResult::answering)
      .def_readonly("steps", &PlanResult::steps)
      .def_readonly("seconds", &PlanResult::seconds)
      .def("__repr__", [](const PlanResult& r) {
        return "<eigengrasp.PlanResult " + std::string(toString(r.status)) + ", " + std::to_string(r.grasps.size()) +
               " grasps>";
      });

  py::class_<Planner>(m, "Planner", "The grasp planner for one hand and object (the GIL is released while it plans)")
      .def(py::init<std::shared_ptr<const HandModel>, std::shared_ptr<const Mesh>, int, int, std::uint64_t, int,
                    const std::string&, const std::optional<std::string>&, std::optional<double>, std::optional<double>,
                    const std::optional<std::pair<std::array<double, 3>, double>>&, const std::string&,
                    std::optional<double>, const std::optional<std::string>&>(),
           py::arg("hand"), py::arg("mesh"), py::arg("threads") = 2, py::arg("chains") = 4, py::arg("seed") = 1,
           py::arg("max_grasps") = 10, py::arg("energy") = "guided", py::arg("validate_in_simulation") = std::nullopt,
           py::arg("closure_friction") = std::nullopt, py::arg("min_epsilon") = std::nullopt,
           py::arg("approach_cone") = std::nullopt, py::arg("plan_for") = "geometry",
           py::arg("min_margin") = std::nullopt, py::arg("plan_on") = std::nullopt,
           "plan_for: 'geometry' (the default) or 'physics': grasps that hold in the simulation (μ 0.6, planned on the "
           "convex "
           "decomposition, ε ≥ 0.05, 0.02 for parallel jaws), as `plan --for-physics`; the next overrides each part. "
           "validate_in_simulation: 'force' or 'tabletop' keeps only grasps that hold in MuJoCo (docs/SIMULATION.md); "
           "closure_friction: "
           "the μ every contact must close with (0: the hand file's; 0.6: the simulation's); min_epsilon: the least ε "
           "kept; "
           "min_margin: the least push the squeeze resists, N; plan_on: 'mesh' or 'hulls'; "
           "approach_cone: ((x, y, z), half angle rad), the directions the hand may approach from (object frame)")
      .def("plan", &Planner::plan, py::arg("targets") = py::none(), py::arg("budget") = 1.0, py::arg("max_steps") = 0,
           "Plans: targets {variable: (value, σ)} or [(variable, value, σ)]; stops at the budget (s), max_steps (0: "
           "none) or max_grasps")
      .def_property_readonly("variables", &Planner::variables,
                             "The search variables' names (a1..ab, x, y, z, theta, phi, roll)")
      .def(
          "save",
          [](const Planner& p, const std::filesystem::path& path, const PlanResult& r, const std::string& object) {
            saveGrasps(path, *p.hand, p.planner->searchSpace(), r, {p.hand->name(), object, {}});
          },
          py::arg("path"), py::arg("result"), py::arg("object") = "", "Writes the grasps file (eigengrasp.grasps/1)");

  m.def(
      "posture_targets",
      [](const HandModel& hand, const std::filesystem::path& file, double confidence) {
        py::list out;
        for (const auto& t : postureTargets(hand, file, confidence))
          out.append(py::make_tuple(t.variable, t.value, t.confidence));
        return out;
      },
      py::arg("hand"), py::arg("file"), py::arg("confidence"),
      "Targets [(variable, value, σ)] from a recorded posture YAML {joint: rad} projected onto the eigengrasps");
  m.def(
      "load_grasps",
      [](const std::filesystem::path& path, const HandModel& hand) {
        const PlannedGrasps g = loadPlannedGrasps(path, hand);
        py::list out;
        for (std::size_t k = 0; k < g.size(); ++k) {
          py::dict d;
          d["T_object_palm"] = matrix(g.T_object_palm[k]);
          d["pre_grasp"] = g.pre_grasp[k];
          d["posture"] = g.grasp[k];
          d["epsilon"] = g.epsilon[k];
          const bool physics = k < g.squeeze.size() && g.squeeze[k].size() > 0;  // the file's squeeze block
          d["closing_start"] = physics ? py::cast(g.closing_start[k]) : py::none();
          d["squeeze"] = physics ? py::cast(g.squeeze[k]) : py::none();
          out.append(d);
        }
        return out;
      },
      py::arg("path"), py::arg("hand"),
      "Reads a grasps file: [{T_object_palm, pre_grasp, posture, epsilon, closing_start, squeeze}] (the last two None "
      "when the "
      "file carries no squeeze)");

  py::class_<OnlineEvent>(m, "OnlineEvent")
      .def_property_readonly("type", [](const OnlineEvent& e) { return std::string(toString(e.type)); })
      .def_readonly("intent", &OnlineEvent::intent)
      .def_readonly("latency", &OnlineEvent::latency)
      .def_readonly("grasp", &OnlineEvent::grasp)
      .def_readonly("grasps", &OnlineEvent::grasps)
      .def_readonly("reason", &OnlineEvent::reason);
  py::class_<Online>(m, "OnlinePlanner",
                     "The on-line planner: submit intents, get events in `callback` (called on the planner's threads)")
      .def(py::init<std::shared_ptr<const HandModel>, std::shared_ptr<const Mesh>, py::function, double, int, int,
                    std::uint64_t>(),
           py::arg("hand"), py::arg("mesh"), py::arg("callback"), py::arg("budget") = 10.0, py::arg("max_grasps") = 5,
           py::arg("threads") = 2, py::arg("seed") = 1)
      .def("submit", &Online::submit, py::arg("sequence"), py::arg("palm") = std::nullopt,
           py::arg("amplitudes") = std::nullopt, py::arg("confidence") = 0.5, py::arg("clear") = false,
           "An operator intent: a 4×4 palm pose (object frame), amplitudes, σ for all or {variable: σ}")
      .def("wait_idle", &Online::waitIdle, py::arg("timeout") = 10.0)
      .def("close", &Online::close)
      .def("__enter__", [](Online& o) -> Online& { return o; })
      .def("__exit__", [](Online& o, py::args) { o.close(); });

  m.def(
      "run_scene",
      [](const std::filesystem::path& scene, const std::optional<std::filesystem::path>& out, int picture_size,
         std::optional<std::uint64_t> seed) {
        RunScene sc;
        RunResult r;
        {
          py::gil_scoped_release release;
          RunOptions options;
          options.seed = seed;
          r = runScene(scene, sc, options);
          if (out) saveRunOutputs(r, sc, *out, picture_size);
        }
        return py::module_::import("json").attr("loads")(runResultJson(r, sc));
      },
      py::arg("scene"), py::arg("out") = std::nullopt, py::arg("picture_size") = 0, py::arg("seed") = std::nullopt,
      "Runs a scene (run.yaml); returns result.json as a dict, and writes the outputs to `out` when given; `seed` "
      "replaces the scene's plan.seed");

  m.def(
      "eval_trials",
      [](const std::filesystem::path& dataset, int shard, int shards) {
        const auto trials = evalTrials(evaluatorFor(dataset)->evaluator.dataset(), shard, shards);
        py::list out;
        for (std::size_t i = 0; i < trials.size(); ++i) out.append(trialDict(trials[i], static_cast<int>(i)));
        return out;
      },
      py::arg("dataset"), py::arg("shard") = 0, py::arg("shards") = 1, "The dataset's trials, in their fixed order");
  m.def(
      "run_trial",
      [](const std::filesystem::path& dataset, int index) {
        const auto loaded = evaluatorFor(dataset);
        const auto& trials = loaded->trials;
        if (index < 0 || index >= static_cast<int>(trials.size()))
          throw Error(ErrorCode::InvalidArgument, "run_trial", "no trial " + std::to_string(index));
        TrialRow row;
        {
          py::gil_scoped_release release;
          row = runTrial(loaded->evaluator, trials[static_cast<std::size_t>(index)]);
        }
        return rowDict(row);
      },
      py::arg("dataset"), py::arg("index"),
      "Runs trial `index` of the dataset; returns its row (with 'csv', its trials.csv line)");
  m.def(
      "run_eval",
      [](const std::filesystem::path& dataset, const std::filesystem::path& out, int workers, int shard, int shards,
         bool report) {
        EvalOptions o;
        o.out = out, o.workers = workers, o.shard = shard, o.shards = shards, o.report = report;
        EvalSummary s;
        {
          py::gil_scoped_release release;
          s = runEval(loadEvalDataset(dataset), o);
        }
        py::dict d;
        d["trials"] = s.trials, d["already_done"] = s.already_done, d["ran"] = s.ran, d["seconds"] = s.seconds;
        return d;
      },
      py::arg("dataset"), py::arg("out"), py::arg("workers") = 2, py::arg("shard") = 0, py::arg("shards") = 1,
      py::arg("report") = true, "eval in this process: trials.csv (resumable) and the report in `out`");
  m.def(
      "write_trials",
      [](const std::filesystem::path& csv, const std::vector<std::string>& lines) {
        std::vector<TrialRow> rows;
        for (std::size_t i = 0; i < lines.size(); ++i)
          rows.push_back(TrialRow::fromCsv(TrialRow::columns(), lines[i], "row " + std::to_string(i)));
        writeTrials(csv, rows);
      },
      py::arg("csv"), py::arg("lines"), "Writes trials.csv from rows' 'csv' lines (each checked)");
  m.def(
      "read_trials",
      [](const std::filesystem::path& csv) {
        py::list out;
        for (const auto& r : readTrials(csv)) out.append(rowDict(r));
        return out;
      },
      py::arg("csv"));
  m.def(
      "write_eval_report",
      [](const std::filesystem::path& out, const std::filesystem::path& dataset) {
        const EvalDataset d = loadEvalDataset(dataset);
        const auto rows = readTrials(out / "trials.csv");
        py::gil_scoped_release release;
        writeEvalReport(out, rows, &d);
      },
      py::arg("out"), py::arg("dataset"), "The report (index.html, plots) from out/trials.csv");
  m.def(
      "merge_trials",
      [](const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out) {
        return mergeTrials(dirs, out);
      },
      py::arg("shard_dirs"), py::arg("out"));
  m.def(
      "localize_cloud",
      [](const std::filesystem::path& cloud, const std::optional<std::filesystem::path>& models, bool unknown_as_hull,
         bool upright_only) {
        CloudObjects found;
        {
          py::gil_scoped_release release;
          const PointCloud pc = loadPointCloud(cloud);
          found = localizeCloud(pc, loadCloudModels(models ? models->string() : ""), unknown_as_hull, {},
                                TerminationCondition::never(), 0, !upright_only);
        }
        py::dict out;
        out["segmentation"] = std::string(toString(found.seg.status));
        out["reason"] = found.seg.reason;
        py::list objects;
        for (const auto& o : found.objects) {
          py::dict d;
          d["name"] = o.name, d["source"] = o.source, d["cluster"] = o.cluster,
          d["T_camera_object"] = matrix(o.T_camera_object);
          d["fitness"] = o.fitness, d["inlier_rmse"] = o.inlier_rmse, d["confidence"] = o.confidence;
          d["symmetry"] = o.symmetry ? py::object(py::str(toString(o.symmetry->kind()))) : py::object(py::none());
          d["symmetry_description"] = o.symmetry ? py::object(py::str(o.symmetry->describe())) : py::object(py::none());
          d["mesh"] = std::const_pointer_cast<Mesh>(o.mesh);
          objects.append(d);
        }
        out["objects"] = objects;
        // Every model tried on every cluster, the refuted and rejected ones with their reasons.
        py::list rejected;
        for (const auto& cl : found.clusters)
          for (const auto& t : cl.registration)
            if (!t.ok) {
              py::dict r;
              r["cluster"] = cl.index, r["model"] = t.model, r["reason"] = t.reason, r["fitness"] = t.fitness;
              if (t.checked)
                r["view_check"] = std::string(toString(t.check.status)), r["confidence"] = t.check.confidence;
              rejected.append(r);
            }
        out["rejected"] = rejected;
        return out;
      },
      py::arg("cloud"), py::arg("models") = std::nullopt, py::arg("unknown_as_hull") = false,
      py::arg("upright_only") = false,
      "Tabletop segmentation of a PCD/PLY cloud, the models (a folder) registered to its clusters (standing as scanned "
      "and, unless "
      "upright_only, lying on their other stable faces), hulls of the rest");
  m.def(
      "reach",
      [](const std::filesystem::path& scene_file, const std::filesystem::path& grasps_file, int count, double budget,
         unsigned seed) {
        const ReachScene scene = ReachScene::load(scene_file, plannedGraspsHand(grasps_file));
        const PlannedGrasps planned = loadPlannedGrasps(grasps_file, scene.arm->hand());
        const std::vector<ReachGoal> goals = reachGoals(scene, planned);
        ReachOptions o;
        o.seed = seed;
        Ranking ranking;
        {
          py::gil_scoped_release release;
          const CollisionWorld world = scene.world();
          ranking = rankByReachability(world, scene.start, goals, world.objectIndex(scene.target), count, o,
                                       TerminationCondition::timeBudget(budget));
        }
        py::list reached, failed;
        for (const auto& g : ranking.reachable)
          reached.append(py::dict(py::arg("grasp") = g.index, py::arg("trajectory") = py::module_::import("json").attr(
                                                                  "loads")(trajectoryJson(*scene.arm, g.result))));
        for (const auto& g : ranking.failed)
          failed.append(py::dict(py::arg("grasp") = g.index, py::arg("status") = std::string(toString(g.result.status)),
                                 py::arg("reason") = g.result.reason));
        return py::dict(py::arg("reachable") = reached, py::arg("failed") = failed,
                        py::arg("untried") = ranking.untried);
      },
      py::arg("scene"), py::arg("grasps"), py::arg("count") = 1, py::arg("budget") = 30.0, py::arg("seed") = 1,
      "The first `count` reachable grasps of a grasps file in a reach scene, each with its timed trajectory (as "
      "`eigengrasp reach`)");
  m.def(
      "run_experiment",
      [](const std::string& kind, const std::string& op, int trials, double budget, std::uint64_t seed, long max_steps,
         const std::optional<std::filesystem::path>& out) {
        ExperimentOptions o;
        o.kind = kind, o.op = op, o.trials = trials, o.budget = budget, o.seed = seed, o.max_steps = max_steps,
        o.threads = 2;
        ExperimentResult r;
        {
          py::gil_scoped_release release;
          r = runExperiment(o);
          if (out) writeExperimentReport(r, *out);
        }
        py::list stats;
        for (const auto& st : r.stats)
          stats.append(py::dict(py::arg("sigma") = st.sigma, py::arg("trials") = st.n, py::arg("closure") = st.closure,
                                py::arg("answers") = st.answers, py::arg("a1_distance") = st.a_mean,
                                py::arg("orientation") = st.o_mean, py::arg("mean_time") = st.t_mean));
        return py::dict(py::arg("trials") = r.trials.size(), py::arg("answers") = r.total_answers,
                        py::arg("closure") = r.total_closure, py::arg("stats") = stats);
      },
      py::arg("kind") = "monkey", py::arg("operator") = "glove", py::arg("trials") = 5, py::arg("budget") = 0.0,
      py::arg("seed") = 1, py::arg("max_steps") = 0, py::arg("out") = std::nullopt,
      "The paper's monkey or human experiment (as `eigengrasp experiment`); per-σ statistics");
  m.def(
      "render_grasp",
      [](const HandModel& hand, std::shared_ptr<const Mesh> mesh, const PlannedGrasp& g, const std::string& path,
         int size) {
        HandState state(hand);
        state.setPosture(g.posture);
        state.setPalmPose(g.T_object_palm);
        py::gil_scoped_release release;
        renderGrasp(hand, state, std::move(mesh), g.contacts, path, size);
      },
      py::arg("hand"), py::arg("mesh"), py::arg("grasp"), py::arg("path"), py::arg("size") = 320,
      "Four views of the grasp on the object, contacts in red (PNG)");
  py::class_<Simulator>(
      m, "Simulator", "MuJoCo on DexGraspBench's protocol for one hand and object (the GIL is released while it runs)")
      .def(py::init<std::shared_ptr<const HandModel>, std::shared_ptr<const Mesh>, const std::string&, double, double,
                    const std::string&>(),
           py::arg("hand"), py::arg("mesh"), py::arg("protocol") = "force",
           py::arg("friction") = SimSettings{}.friction, py::arg("squeeze") = SimSettings{}.squeeze,
           py::arg("squeeze_recipe") = std::string(toString(SimSettings{}.squeeze_recipe)))
      .def("simulate", &Simulator::simulate, py::arg("T_object_palm"), py::arg("posture"),
           py::arg("pre_grasp") = py::none(), py::arg("squeeze") = py::none(),
           "One grasp, with its own pre-grasp and squeeze when given: {held, outcome, reason, failed_direction, "
           "translation_m, rotation_deg, "
           "penetration_m, contacts, steps, squeeze_recipe, force_margin_n}")
      .def(
          "simulate_grasp",
          [](Simulator& s, const PlannedGrasp& g) {
            SimGrasp sg = simGrasp(g);
            return s.run(matrix(g.T_object_palm), g.posture, std::move(sg.contacts), std::move(sg.pre_grasp),
                         std::move(sg.squeeze));
          },
          py::arg("grasp"),
          "The same for a planner's Grasp, with its own closing start and squeeze (its physics: Grasp.squeeze)")
      .def_property_readonly(
          "mjcf", [](const Simulator& s) { return s.model->mjcf(); }, "The model's MJCF")
      .def_property_readonly(
          "pieces", [](const Simulator& s) { return s.model->objectPieces(); }, "The object's convex pieces");
  m.def(
      "simulate",
      [](const std::filesystem::path& grasps, const std::optional<std::string>& hand_name,
         const std::optional<std::string>& object_name, const std::string& protocol, int threads) {
        const auto p = parseSimProtocol(protocol);
        if (!p) throw Error(ErrorCode::InvalidArgument, "protocol", "'" + protocol + "' is not force or tabletop");
        const std::string hn = hand_name ? *hand_name : plannedGraspsHand(grasps);
        const HandModel hand = HandModel::load(resolveHandFile(hn));
        const PlannedGrasps g = loadPlannedGrasps(grasps, hand);
        const std::string on = object_name ? *object_name : g.object;
        const Mesh mesh = loadMesh(resolveObjectFile(on)).mesh;
        const std::vector<SimGrasp> sg = simGrasps(g);  // with the file's contacts, as the command
        SimulateOptions o;
        o.settings.protocol = *p;
        o.threads = threads;
        std::string json;
        {
          py::gil_scoped_release release;
          json = simulationJson(simulateGrasps(hand, mesh, on, sg, o));
        }
        return py::module_::import("json").attr("loads")(json);
      },
      py::arg("grasps"), py::arg("hand") = std::nullopt, py::arg("object") = std::nullopt,
      py::arg("protocol") = "force", py::arg("threads") = 2,
      "eigengrasp simulate: a grasps file tested in MuJoCo; returns the report (eigengrasp.simulation/2) as a dict");
  m.def(
      "simulate_dexgraspbench",
      [](const std::string& grasps_json, const std::string& hand_name, const std::string& object_name,
         const std::string& protocol, int threads) {
        const auto p = parseSimProtocol(protocol);
        if (!p) throw Error(ErrorCode::InvalidArgument, "protocol", "'" + protocol + "' is not force or tabletop");
        const HandModel hand = HandModel::load(resolveHandFile(hand_name));
        const Mesh mesh = loadMesh(resolveObjectFile(object_name)).mesh;
        const DexGraspBenchGrasps file = parseDexGraspBench(grasps_json, "grasps");
        SimulateOptions o;
        o.settings.protocol = *p;
        o.threads = threads;
        std::string json;
        {
          py::gil_scoped_release release;
          json = simulationJson(simulateDexGraspBench(hand, mesh, object_name, file, "grasps", o));
        }
        return py::module_::import("json").attr("loads")(json);
      },
      py::arg("grasps_json"), py::arg("hand"), py::arg("object"), py::arg("protocol") = "force", py::arg("threads") = 2,
      "simulate --dexgraspbench: grasps in DexGraspBench's layout (JSON text: docs/FORMATS.md), each with its own "
      "pre-grasp, grasp and squeeze; "
      "the report as a dict. eigengrasp.simulate_dexgraspbench_npy takes their .npy");
  m.def(
      "dexgraspbench_json",
      [](std::shared_ptr<const HandModel> hand, const std::vector<PlannedGrasp>& grasps, double obj_scale) {
        if (!hand) throw Error(ErrorCode::InvalidArgument, "hand", "None is not a hand");
        std::vector<SimGrasp> sg;
        for (const PlannedGrasp& g : grasps) sg.push_back(simGrasp(g));
        return dexGraspBenchJson(*hand, sg, obj_scale);
      },
      py::arg("hand"), py::arg("grasps"), py::arg("obj_scale") = 1.0,
      "plan --dexgraspbench: planned grasps in DexGraspBench's layout, as JSON text");

  m.def(
      "new_hand",
      [](const std::filesystem::path& description, const std::filesystem::path& out, const std::string& name,
         const std::string& palm, const std::vector<std::string>& check, long check_steps) {
        NewHandOptions o;
        o.draft.name = name;
        o.draft.palm = palm;
        o.check_objects = check;
        o.check_steps = check_steps;
        std::string json;
        {
          py::gil_scoped_release release;
          json = newHandJson(newHand(description, out, o));
        }
        return py::module_::import("json").attr("loads")(json);
      },
      py::arg("description"), py::arg("out"), py::arg("name") = "", py::arg("palm") = "",
      py::arg("check") = std::vector<std::string>{"mug", "soup_can"}, py::arg("check_steps") = 40000L,
      "eigengrasp hand new: draft DIR/hand.yaml (and hand.png) from a URDF or MJCF and check that it plans; returns "
      "the report (eigengrasp.hand_new/1) as a dict");

  m.def("datasets_dir", &datasetsDir, "The datasets folder in use");
}
