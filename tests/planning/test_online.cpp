#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "eigengrasp/planning/online_planner.hpp"
#include "hand_fixtures.hpp"

using namespace eigengrasp;

namespace {
using test::human;
using test::mug;



// Collects the planner's events (they arrive on its threads).
struct Recorder {
  std::mutex m;
  std::vector<OnlineEvent> events;
  std::function<void(const OnlineEvent&)> callback() {
    return [this](const OnlineEvent& e) {
      std::lock_guard<std::mutex> lk(m);
      events.push_back(e);
    };
  }
  std::vector<OnlineEvent> snapshot() {
    std::lock_guard<std::mutex> lk(m);
    return events;
  }
};

// A force-closure grasp of the mug found offline: the "recorded" grasp an intent stands for.
const PlannedGrasp& reference() {
  static const PlannedGrasp g = [] {
    PlannerOptions o;
    o.max_grasps = 1;
    o.seed = 77;
    const PlanResult r = GraspPlanner(human(), mug(), o).plan({}, TerminationCondition::stepLimit(test::kTestSteps) || TerminationCondition::solutions(1));
    EXPECT_FALSE(r.grasps.empty());
    return r.grasps.at(0);
  }();
  return g;
}

OperatorIntent intentFor(const PlannedGrasp& g, std::uint64_t seq, double sigma) {
  OperatorIntent in;
  in.sequence = seq;
  in.timestamp = 0.1 * static_cast<double>(seq);
  // The searched pre-grasp's palm pose and amplitudes (the closed grasp's pose may sit a little off them).
  const GraspSearchSpace space(human(), mug()->bounds());
  in.T_object_palm = space.T_object_palm(g.values, human().T_palm_approach());
  in.amplitudes = g.amplitudes;
  in.confidence_all = sigma;
  return in;
}

OnlineOptions quick(double budget = 10.0, int max_grasps = 1) {
  OnlineOptions o;
  o.intent_budget = budget;
  o.planner.max_grasps = max_grasps;
  return o;
}

}  // namespace

TEST(OnlinePlanner, answers_an_intent_with_grasps_tagged_by_it) {
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(10.0, 2), rec.callback());
  planner.submit(intentFor(reference(), 1, 0.5));
  ASSERT_TRUE(planner.waitIdle(30.0));
  const auto events = rec.snapshot();
  int grasps = 0;
  for (const auto& e : events) {
    if (e.intent != 1) continue;  // intent 0 (no target) may have answered before the first submit
    if (e.type == OnlineEvent::Type::Grasp) {
      ++grasps;
      EXPECT_TRUE(e.grasp.quality.force_closure);
      EXPECT_GT(e.grasp.quality.epsilon, 0.0);
      EXPECT_GE(e.latency, 0.0);
      EXPECT_LT(e.latency, 10.0);
      ASSERT_EQ(e.grasp.intent.variable.size(), 8u);
      for (double d : e.grasp.intent.variable) EXPECT_TRUE(std::isfinite(d));  // every variable had a target
    }
  }
  EXPECT_EQ(grasps, 2);
  EXPECT_EQ(events.back().type, OnlineEvent::Type::Done);
  EXPECT_EQ(events.back().intent, 1u);
}

TEST(OnlinePlanner, full_confidence_puts_every_variable_on_its_target) {
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(10.0, 1), rec.callback());
  planner.submit(intentFor(reference(), 5, 1.0));
  ASSERT_TRUE(planner.waitIdle(30.0));
  bool seen = false;
  for (const auto& e : rec.snapshot()) {
    if (e.intent != 5 || e.type != OnlineEvent::Type::Grasp) continue;
    seen = true;
    for (double d : e.grasp.intent.variable) EXPECT_LT(d, 1e-9);  // σ = 1 jumps onto the target (eq. 7–8)
  }
  EXPECT_TRUE(seen);
}

TEST(OnlinePlanner, bad_intents_are_refused_with_a_reason_and_change_nothing) {
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(), rec.callback());
  auto reason = [&](const OperatorIntent& in) -> std::string {
    try {
      planner.submit(in);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  OperatorIntent ok = intentFor(reference(), 3, 0.5);
  EXPECT_EQ(reason(ok), "");
  EXPECT_NE(reason(intentFor(reference(), 3, 0.5)).find("out of order"), std::string::npos);
  EXPECT_NE(reason(intentFor(reference(), 2, 0.5)).find("out of order"), std::string::npos);
  OperatorIntent nan = intentFor(reference(), 4, 0.5);
  (*nan.amplitudes)[0] = std::nan("");
  EXPECT_NE(reason(nan).find("not finite"), std::string::npos);
  OperatorIntent sigma = intentFor(reference(), 4, 1.5);
  EXPECT_NE(reason(sigma).find("outside [0, 1]"), std::string::npos);
  OperatorIntent far = intentFor(reference(), 4, 0.5);
  far.T_object_palm->translation() += Vec3(5.0, 0, 0);
  EXPECT_NE(reason(far).find("is outside"), std::string::npos) << reason(far);
  OperatorIntent unknown;
  unknown.sequence = 4;
  unknown.confidence["wrist_yaw"] = 0.3;
  EXPECT_NE(reason(unknown).find("wrist_yaw"), std::string::npos);
  OperatorIntent sizes;
  sizes.sequence = 4;
  sizes.amplitudes = Eigen::VectorXd::Zero(5);
  EXPECT_NE(reason(sizes).find("5 amplitudes for 2"), std::string::npos);
  OperatorIntent lonely;
  lonely.sequence = 4;
  lonely.clear = true;
  lonely.confidence["a1"] = 0.9;
  EXPECT_NE(reason(lonely).find("no target value"), std::string::npos);
  EXPECT_EQ(planner.currentIntent(), 3u);  // none of them took effect
  // A confidence alone changes the σ of a variable that has a value.
  OperatorIntent sigma_only;
  sigma_only.sequence = 4;
  sigma_only.confidence["roll"] = 0.9;
  EXPECT_EQ(reason(sigma_only), "");
  EXPECT_EQ(planner.currentIntent(), 4u);
}

TEST(OnlinePlanner, gives_up_on_an_intent_after_its_budget) {
  // The palm pinned (σ = 1) at a corner of the search box, facing away from the mug: no grasp there.
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(0.3, 1), rec.callback());
  const GraspSearchSpace& space = planner.searchSpace();
  std::vector<double> v = space.values();
  const int b = space.amplitudeCount();
  for (int k = 0; k < 3; ++k) v[static_cast<std::size_t>(b + k)] = space.variables()[static_cast<std::size_t>(b + k)].max;
  v[static_cast<std::size_t>(b + 3)] = 0.0;  // approach along +z, out of the box's top corner
  OperatorIntent away;
  away.sequence = 1;
  away.T_object_palm = space.T_object_palm(v, human().T_palm_approach());
  away.confidence_all = 1.0;
  planner.submit(away);
  ASSERT_TRUE(planner.waitIdle(10.0));
  const auto events = rec.snapshot();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().type, OnlineEvent::Type::GaveUp);
  EXPECT_EQ(events.back().intent, 1u);
  EXPECT_GE(events.back().latency, 0.3);
  EXPECT_NE(events.back().reason.find("no form-closure grasp"), std::string::npos);
}

TEST(OnlinePlanner, a_concurrent_stream_of_intents_keeps_answers_in_order) {
  // One thread streams intents (good and bad) while the chains run; answers must name an intent that was
  // current, never go back to an older one, and the planner must end idle on the last intent.
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(2.0, 1), rec.callback());
  std::atomic<int> refused{0};
  std::thread sender([&] {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::uint64_t seq = 1; seq <= 300; ++seq) {
      OperatorIntent in = intentFor(reference(), seq, u(rng));
      if (seq % 7 == 0) in.confidence_all = 2.0;  // refused
      try {
        planner.submit(in);
      } catch (const Error&) {
        ++refused;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(seq % 3 == 0 ? 2000 : 100));
    }
  });
  sender.join();
  ASSERT_TRUE(planner.waitIdle(20.0));
  EXPECT_EQ(refused.load(), 42);  // 7, 14, …, 294
  const auto events = rec.snapshot();
  std::uint64_t last = 0;
  for (const auto& e : events) {
    EXPECT_GE(e.intent, last);
    if (e.intent != 0) {
      EXPECT_NE(e.intent % 7, 0u) << "a refused intent was answered";
    }
    last = e.intent;
  }
  EXPECT_EQ(last, 300u);
  EXPECT_NE(events.back().type, OnlineEvent::Type::Grasp);
}

TEST(OnlinePlanner, accept_and_support_planes_hold_for_every_grasp_it_emits) {
  // With the table under the mug, only grasps whose palm is in the +x +y quarter about its centre of mass are
  // emitted, and none reaches below the table top; the filter saw more than it kept (so it was
  // exercised); a bad plane is refused.
  const double cx = mug()->centerOfMass().x(), cy = mug()->centerOfMass().y(), table = mug()->bounds().min.z();
  std::atomic<int> asked{0}, dropped{0};
  OnlineOptions o = quick(10.0, 3);
  o.planner.support_planes.push_back({Vec3::UnitZ(), table});
  o.planner.accept = [&](const PlannedGrasp& g) {
    ++asked;
    if (g.T_object_palm.translation().x() > cx && g.T_object_palm.translation().y() > cy) return GraspVerdict::kept();
    ++dropped;
    return GraspVerdict::dropped("palm outside the +x +y quarter");
  };
  Recorder rec;
  {
    OnlinePlanner planner(human(), mug(), o, rec.callback());
    OperatorIntent free;  // no targets: the whole space, so the filter has grasps on both sides to sort
    free.sequence = 1;
    free.clear = true;
    planner.submit(free);
    ASSERT_TRUE(planner.waitIdle(30.0));
  }
  int grasps = 0;
  for (const auto& e : rec.snapshot())
    if (e.type == OnlineEvent::Type::Grasp) {
      ++grasps;
      EXPECT_GT(e.grasp.T_object_palm.translation().x(), cx);
      EXPECT_GT(e.grasp.T_object_palm.translation().y(), cy);
      EXPECT_GE(e.grasp.T_object_palm.translation().z(), table);  // the palm at least (the planner test checks every vertex)
    }
  EXPECT_GE(grasps, 3);
  EXPECT_GT(dropped.load(), 0) << "nothing was dropped: the filter was not exercised";
  EXPECT_GE(asked.load(), grasps + dropped.load());
  OnlineOptions bad = quick();
  bad.planner.support_planes.push_back({Vec3::Zero(), 0.0});
  EXPECT_THROW(OnlinePlanner(human(), mug(), bad, rec.callback()), Error);
}

TEST(OnlinePlanner, an_exception_in_a_chain_ends_the_intent_with_its_reason) {
  Recorder rec;
  OnlineOptions o = quick(30.0, 1);
  o.planner.accept = [](const PlannedGrasp&) -> GraspVerdict { throw Error(ErrorCode::InvalidArgument, "filter", "refused on purpose"); };
  OnlinePlanner planner(human(), mug(), o, rec.callback());
  planner.submit(intentFor(reference(), 1, 0.5));
  ASSERT_TRUE(planner.waitIdle(60.0));
  const auto events = rec.snapshot();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().type, OnlineEvent::Type::GaveUp);
  EXPECT_NE(events.back().reason.find("refused on purpose"), std::string::npos) << events.back().reason;
}

TEST(OnlinePlanner, every_intent_of_a_fast_stream_ends_with_exactly_one_last_event) {
  // 40 intents back to back (faster than any can be answered): each one but the last is superseded or
  // done, the last is done or gives up, and nothing is reported for an intent after its last event.
  Recorder rec;
  const int n = 40;
  {
    OnlinePlanner planner(human(), mug(), quick(5.0, 2), rec.callback());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> sigma(0.3, 0.9);
    for (int i = 1; i <= n; ++i) planner.submit(intentFor(reference(), static_cast<std::uint64_t>(i), sigma(rng)));
    ASSERT_TRUE(planner.waitIdle(30.0));
  }
  std::vector<int> last(n + 1, 0);
  std::vector<bool> ended(n + 1, false);
  for (const auto& e : rec.snapshot()) {
    if (e.intent == 0) continue;
    ASSERT_LE(e.intent, static_cast<std::uint64_t>(n));
    EXPECT_FALSE(ended[e.intent]) << "an event for intent " << e.intent << " after its last one";
    if (e.type != OnlineEvent::Type::Grasp) {
      ended[e.intent] = true;
      ++last[e.intent];
    }
    if (e.type == OnlineEvent::Type::Grasp) {
      EXPECT_TRUE(e.grasp.intent.answers);
    }
    if (e.type == OnlineEvent::Type::Superseded) {
      EXPECT_LT(e.intent, static_cast<std::uint64_t>(n));
    }
  }
  for (int i = 1; i <= n; ++i) EXPECT_EQ(last[i], 1) << "intent " << i;
}

TEST(OnlinePlanner, a_new_intent_is_answered_at_once_by_an_earlier_grasp_inside_its_trust_regions) {
  // Intent 1 gets a grasp; intent 2 asks for the same within the same regions. Before submit() returns,
  // intent 2 already has that grasp (no chain had to find it again), and it answers intent 2.
  Recorder rec;
  OnlinePlanner planner(human(), mug(), quick(10.0, 1), rec.callback());
  planner.submit(intentFor(reference(), 1, 0.6));
  ASSERT_TRUE(planner.waitIdle(30.0));
  planner.submit(intentFor(reference(), 2, 0.6));
  const auto events = rec.snapshot();  // no wait: what submit() delivered itself
  const PlannedGrasp* first = nullptr;
  for (const auto& e : events)
    if (e.intent == 1 && e.type == OnlineEvent::Type::Grasp) first = &e.grasp;
  ASSERT_NE(first, nullptr);
  bool answered = false;
  for (const auto& e : events)
    if (e.intent == 2 && e.type == OnlineEvent::Type::Grasp) {
      answered = true;
      EXPECT_TRUE(e.grasp.intent.answers);
      EXPECT_GT(e.grasp.quality.epsilon, 0.0);
      // A grasp of the pool: intent 1's, or one a chain finished just after intent 1 was done (a step
      // under way then still publishes into the pool, which answers newest first), so not always the
      // one intent 1 reported. Either way it came inside submit(): submit holds the lock from the new
      // regions to the pool's first answer, so no chain can report for intent 2 before it.
    }
  EXPECT_TRUE(answered);
  EXPECT_TRUE(planner.waitIdle(30.0));
}
