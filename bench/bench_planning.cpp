// Speed of the planner's pieces (docs/PERFORMANCE.md): annealing steps, energies, ε.
// Run: build/bench/bench_planning --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/grasp_planner.hpp"
#include "eigengrasp/planning/simulated_annealing.hpp"

using namespace eigengrasp;

namespace {
const std::string kData = EIGENGRASP_DATASETS_DIR;

struct Fixture {
  HandModel hand = HandModel::load(kData + "/hands/human20/hand.yaml");
  std::shared_ptr<const Mesh> mug = std::make_shared<const Mesh>(loadMesh(kData + "/objects/mug/mesh.obj").mesh);
  HandScene hs = HandScene::build(hand, mug, Transform::Identity(), false);
  GraspSearchSpace space{hand, mug->bounds()};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// States from a real annealing run, so the energies are measured where the search spends its time.
std::vector<HandState> annealedStates(int n) {
  Fixture& f = fixture();
  const GraspEnergy energy(f.hand, f.hs.scene, f.hs.object, f.mug->centerOfMass(), f.mug->maxRadius(), EnergyType::GuidedPotentialQuality);
  HandState state(f.hand);
  std::vector<SearchVariable> vars = f.space.variables();
  SimulatedAnnealing sa(AnnealingParams::online(), 1);
  double e = std::numeric_limits<double>::infinity();
  std::vector<HandState> out;
  auto energy_of = [&](const std::vector<double>& v) {
    state.setAmplitudesAndPalmPose(f.space.amplitudes(v), f.space.T_object_palm(v, f.hand.T_palm_approach()));
    return energy.energy(state);
  };
  auto legal = [&](const std::vector<double>&) { return energy.legal(state); };
  while (static_cast<int>(out.size()) < n) {
    sa.iterate(vars, e, energy_of, legal);
    out.push_back(state);  // every visited neighbour, legal or not: where the energies are evaluated
    if (sa.step() > 1600) sa.restart();
  }
  return out;
}
}  // namespace

// One annealing step: neighbour of all 8 variables, FK, legality and the energy. Arg: 0 guided, 1 contact.
static void BM_AnnealingStep_Human20_Mug(benchmark::State& st) {
  Fixture& f = fixture();
  const EnergyType type = st.range(0) == 0 ? EnergyType::GuidedPotentialQuality : EnergyType::Contact;
  const GraspEnergy energy(f.hand, f.hs.scene, f.hs.object, f.mug->centerOfMass(), f.mug->maxRadius(), type);
  HandState state(f.hand);
  std::vector<SearchVariable> vars = f.space.variables();
  SimulatedAnnealing sa(AnnealingParams::online(), 2);
  double e = std::numeric_limits<double>::infinity();
  long legal = 0;
  GraspEnergyData data;
  auto energy_of = [&](const std::vector<double>& v) {
    state.setAmplitudesAndPalmPose(f.space.amplitudes(v), f.space.T_object_palm(v, f.hand.T_palm_approach()));
    return energy.energy(state, &data);
  };
  auto legal_now = [&](const std::vector<double>&) { return energy.legal(state); };
  for (auto _ : st) {
    legal += sa.iterate(vars, e, energy_of, legal_now) == SimulatedAnnealing::Outcome::Jump;
    if (sa.step() - sa.params().K0 > 1500) sa.restart();
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["jump_fraction"] = static_cast<double>(legal) / static_cast<double>(st.iterations());
  st.SetLabel(type == EnergyType::Contact ? "contact energy" : "guided potential quality");
}
BENCHMARK(BM_AnnealingStep_Human20_Mug)->Arg(0)->Arg(1);

// Energies on states the search visits (19 virtual contacts, 16k-triangle mug).
static void BM_Energy_Human20_Mug(benchmark::State& st) {
  Fixture& f = fixture();
  static const std::vector<HandState> states = annealedStates(512);
  const GraspEnergy energy(f.hand, f.hs.scene, f.hs.object, f.mug->centerOfMass(), f.mug->maxRadius(), EnergyType::Contact);
  std::size_t i = 0;
  for (auto _ : st) {
    const HandState& s = states[i++ & 511];
    switch (st.range(0)) {
      case 0: benchmark::DoNotOptimize(energy.contactEnergy(s)); break;
      case 1: benchmark::DoNotOptimize(energy.potentialQualityEnergy(s)); break;
      default: benchmark::DoNotOptimize(energy.legal(s)); break;
    }
  }
  st.SetLabel(st.range(0) == 0 ? "contact" : st.range(0) == 1 ? "potential quality" : "legality");
}
BENCHMARK(BM_Energy_Human20_Mug)->Arg(0)->Arg(1)->Arg(2);

// ε and volume of planned grasps' contacts, fast test included. Arg: friction cone edges.
static void BM_Epsilon_PlannedGrasps(benchmark::State& st) {
  Fixture& f = fixture();
  static const PlanResult planned = [] {
    Fixture& g = fixture();
    PlannerOptions o;  // one chain and a step limit: the same grasps every run
    o.max_grasps = 10;
    o.threads = 1;
    return GraspPlanner(g.hand, g.mug, o).plan({}, TerminationCondition::stepLimit(20000) || TerminationCondition::solutions(10));
  }();
  std::vector<std::vector<WrenchContact>> sets;
  for (const auto& g : planned.grasps) {
    std::vector<WrenchContact> wc;
    for (const auto& c : g.contacts) wc.push_back({c.point, c.normal, c.mu, c.torsion});
    sets.push_back(wc);
  }
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(evaluateGrasp(sets[i++ % sets.size()], static_cast<int>(st.range(0)), f.mug->centerOfMass(), f.mug->maxRadius()));
  st.counters["grasps"] = static_cast<double>(sets.size());
}
BENCHMARK(BM_Epsilon_PlannedGrasps)->Arg(8)->Arg(6)->Arg(4)->Unit(benchmark::kMicrosecond);

// ε and volume of a parallel jaw's grasp: two soft pads (20 edges each) pinching a 5 cm box, slightly
// askew, as the Robotiq 2F-85 and Panda gripper close. Arg: γ in mm.
static void BM_Epsilon_SoftPinch(benchmark::State& st) {
  const double gamma = 1e-3 * static_cast<double>(st.range(0));
  const std::vector<WrenchContact> pinch = {{Vec3(-0.025, 0.004, 0.01), Vec3(-1, 0.05, 0.02).normalized(), 1.0, gamma},
                                            {Vec3(0.025, -0.003, -0.005), Vec3(1, -0.03, 0.04).normalized(), 1.0, gamma}};
  for (auto _ : st) benchmark::DoNotOptimize(evaluateGrasp(pinch, 8, Vec3::Zero(), 0.09));
}
BENCHMARK(BM_Epsilon_SoftPinch)->Arg(5)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
