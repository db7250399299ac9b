#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "hand_fixtures.hpp"
#include "intent_stream.hpp"

using namespace eigengrasp;
using namespace eigengrasp::cli;

namespace {
using test::human;
using test::mug;

std::string errorOf(const std::string& line) {
  try {
    parseIntent(line, human());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(IntentJson, a_full_message_parses_into_every_field) {
  const OperatorIntent in = parseIntent(
      R"({"seq": 7, "t": 1.5, "wrist": {"translation": [0.01, -0.1, 0.02], "quaternion_wxyz": [0, 0, 0, 1]},
          "amplitudes": [0.5, -1.0], "confidence": {"a1": 0.9, "roll": 0.25}, "clear": true})",
      human());
  EXPECT_EQ(in.sequence, 7u);
  EXPECT_DOUBLE_EQ(in.timestamp, 1.5);
  ASSERT_TRUE(in.T_object_palm);
  EXPECT_TRUE(in.T_object_palm->translation().isApprox(Vec3(0.01, -0.1, 0.02)));
  EXPECT_TRUE(in.T_object_palm->linear().isApprox(Eigen::AngleAxisd(M_PI, Vec3::UnitZ()).toRotationMatrix(), 1e-12));
  ASSERT_TRUE(in.amplitudes);
  EXPECT_EQ(*in.amplitudes, Eigen::Vector2d(0.5, -1.0));
  EXPECT_DOUBLE_EQ(in.confidence.at("a1"), 0.9);
  EXPECT_DOUBLE_EQ(in.confidence.at("roll"), 0.25);
  EXPECT_TRUE(in.clear);
  const OperatorIntent p = parseIntent(R"({"seq": 8, "posture": {"index_mcp": 0.4}, "confidence": 0.7})", human());
  ASSERT_TRUE(p.posture);
  EXPECT_DOUBLE_EQ(p.confidence_all, 0.7);
}

TEST(IntentJson, malformed_messages_name_their_problem) {
  EXPECT_NE(errorOf("{").find("malformed JSON"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(errorOf(R"({"t": 1})").find("seq: missing"), std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": -3})").find("non-negative integer"), std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "amplitudes": [1e999, 0]})").find("malformed JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "amplitudes": ["a", 0]})").find("amplitudes[0]: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "wrist": {"translation": [0, 0]}})").find("wrist"), std::string::npos);
  EXPECT_NE(
      errorOf(R"({"seq": 1, "wrist": {"translation": [0, 0, 0], "quaternion_wxyz": [0, 0, 0, 0]}})").find("not 1"),
      std::string::npos);
  // Not a unit quaternion: refused, never normalised into some other rotation (or, at 1e300, the identity).
  EXPECT_NE(errorOf(R"({"seq": 1, "wrist": {"translation": [0, 0, 0], "quaternion_wxyz": [0, 0, 0, 2]}})")
                .find("outside [-1, 1]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "wrist": {"translation": [0, 0, 0], "quaternion_wxyz": [1e300, 1e300, 0, 0]}})")
                .find("outside [-1, 1]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "posture": {"elbow": 1}})").find("unknown joint"), std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "confidence": "high"})").find("confidence"), std::string::npos);
  EXPECT_NE(errorOf(R"({"seq": 1, "speed": 3})").find("unknown field"), std::string::npos);
}

TEST(IntentJson, a_grasp_event_carries_the_grasps_squeeze) {
  PlannerOptions po;
  po.seed = 1, po.threads = 1, po.chains = 1, po.max_grasps = 1;
  const GraspPlanner planner(human(), mug(), po);
  const PlanResult r =
      planner.plan({}, TerminationCondition::solutions(1) || TerminationCondition::stepLimit(test::kTestSteps));
  ASSERT_FALSE(r.grasps.empty()) << r.reason;
  OnlineEvent e;
  e.type = OnlineEvent::Type::Grasp;
  e.grasp = r.grasps[0];
  const auto j = eventJson(e, human(), planner.searchSpace());
  ASSERT_TRUE(j.contains("squeeze"));
  EXPECT_EQ(j["squeeze"]["recipe"], toString(e.grasp.squeeze.recipe));
  EXPECT_EQ(j["squeeze"]["posture"].size(), static_cast<std::size_t>(human().postureSize()));
  EXPECT_EQ(j["squeeze"]["forces_n"].size(), e.grasp.squeeze.forces.size());
  // A grasp without a squeeze has no block (not an empty one).
  e.grasp.squeeze = {};
  EXPECT_FALSE(eventJson(e, human(), planner.searchSpace()).contains("squeeze"));
}

TEST(IntentStream, ten_thousand_random_and_garbage_messages_never_stop_the_planner) {
  // A stream mixing good intents with every kind of bad one: broken JSON, random bytes, wrong types, NaN
  // and infinities, out-of-order sequence numbers, out-of-range values and confidences. Each bad one is
  // refused with a reason; the planner keeps running and answers the last good intent.
  std::mutex m;
  std::vector<OnlineEvent> events;
  OnlineOptions o;
  o.intent_budget = 5.0;
  o.planner.max_grasps = 1;
  OnlinePlanner planner(human(), mug(), o, [&](const OnlineEvent& e) {
    std::lock_guard<std::mutex> lk(m);
    events.push_back(e);
  });
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> kind(0, 11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uint64_t seq = 0;
  int accepted = 0, refused = 0;
  std::uint64_t last_good = 0;
  for (int i = 0; i < 10000; ++i) {
    std::ostringstream s;
    switch (kind(rng)) {
      case 0: {  // random bytes
        std::string junk(static_cast<std::size_t>(1 + rng() % 40), ' ');
        for (auto& c : junk) c = static_cast<char>(rng() % 256);
        s << junk;
        break;
      }
      case 1:
        s << R"({"seq": )" << seq + 1 << R"(, "amplitudes": [)";
        break;  // truncated
      case 2:
        s << R"({"seq": )" << seq + 1 << R"(, "amplitudes": [NaN, 0]})";
        break;
      case 3:
        s << R"({"seq": )" << seq + 1 << R"(, "amplitudes": [1e400, 0]})";
        break;
      case 4:
        s << R"({"seq": )" << seq << R"(, "amplitudes": [0, 0]})";
        break;  // repeated / out of order
      case 5:
        s << R"({"seq": )" << seq + 1 << R"(, "amplitudes": [99, 0]})";
        break;  // out of range
      case 6:
        s << R"({"seq": )" << seq + 1 << R"(, "amplitudes": [0, 0], "confidence": 1.7})";
        break;
      case 7:
        s << R"({"seq": "x"})";
        break;
      case 8:
        s << R"({"seq": )" << seq + 1 << R"(, "wrist": {"translation": [0, 0, 0], "quaternion_wxyz": [1, 0, 0]}})";
        break;
      case 9:
        s << R"({"seq": )" << seq + 1 << R"(, "confidence": {"a9": 0.5}})";
        break;
      default:
        s << R"({"seq": )" << seq + 1 << R"(, "t": )" << i * 1e-3 << R"(, "amplitudes": [)" << 3 * u(rng) << ", "
          << 3 * u(rng) << R"(], "confidence": )" << 0.5 * (u(rng) + 1.0) << "}";
    }
    try {
      const OperatorIntent in = parseIntent(s.str(), human());
      planner.submit(in);
      seq = in.sequence;
      last_good = seq;
      ++accepted;
    } catch (const Error& e) {
      EXPECT_GT(std::string(e.what()).size(), 8u);  // a reason, not just a name
      ++refused;
    }
  }
  EXPECT_EQ(accepted + refused, 10000);
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(refused, 6000);
  ASSERT_TRUE(planner.waitIdle(20.0));
  std::lock_guard<std::mutex> lk(m);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().intent, last_good);
}

TEST(IntentStream, replay_releases_lines_at_their_timestamps) {
  const std::string path = ::testing::TempDir() + "/trace.jsonl";
  {
    std::ofstream f(path);
    f << R"({"seq": 1, "t": 10.0})"
      << "\n\n"
      << "garbage\n"
      << R"({"seq": 2, "t": 10.3})"
      << "\n";
  }
  auto src = replaySource(path);
  std::atomic<bool> stop{false};
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, double>> got;
  while (auto line = src->next(stop))
    got.emplace_back(*line, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ASSERT_EQ(got.size(), 3u);  // the blank line is not a message
  EXPECT_EQ(got[1].first, "garbage");
  // In order, and never early: the last line is held until 0.3 s after the first (a lower bound, which a
  // loaded machine cannot break; how late it may come is the machine's, and not asserted).
  EXPECT_LE(got[0].second, got[1].second);
  EXPECT_LE(got[1].second, got[2].second);
  EXPECT_GE(got[2].second, 0.3 - 1e-3);
  EXPECT_THROW(replaySource("/no/such/trace.jsonl"), Error);
  // Timestamps that go back, jump past the longest wait, or are not numbers are refused before playing.
  for (const char* trace : {R"({"seq": 1, "t": 5.0})"
                            "\n"
                            R"({"seq": 2, "t": 4.0})"
                            "\n",
                            R"({"seq": 1, "t": 0.0})"
                            "\n"
                            R"({"seq": 2, "t": 1e9})"
                            "\n",
                            R"({"seq": 1, "t": "soon"})"
                            "\n"}) {
    std::ofstream(path) << trace;
    EXPECT_THROW(replaySource(path), Error) << trace;
  }
}

TEST(IntentStream, udp_datagrams_arrive_as_messages) {
  int port = 0;
  std::unique_ptr<IntentSource> src;
  for (int p = 47000; p < 47100 && !src; ++p) {  // the first free port
    try {
      src = udpSource(p);
      port = p;
    } catch (const Error&) {
    }
  }
  ASSERT_TRUE(src);
  EXPECT_THROW(udpSource(port), Error);  // taken now
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const std::string a = R"({"seq": 1})", b = "{\"seq\": 2}\n{\"seq\": 3}\n";
  ::sendto(fd, a.data(), a.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  ::close(fd);
  std::atomic<bool> stop{false};
  std::vector<std::string> got;
  for (int i = 0; i < 3; ++i)
    if (auto m = src->next(stop)) got.push_back(*m);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], a);
  EXPECT_EQ(got[2], R"({"seq": 3})");
  stop = true;
  EXPECT_FALSE(src->next(stop));  // returns at once when told to stop
}
