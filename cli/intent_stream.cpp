#include "intent_stream.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <thread>

#include "cli_support.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/internal/yaml_strict.hpp"
#include "support.hpp"

namespace eigengrasp::cli {
using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::InvalidArgument, "intent", field + ": " + why);
}

double number(const json& j, const std::string& field) {
  if (!j.is_number()) bad(field, "expected a number, got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(field, "not finite");
  return v;
}

Eigen::VectorXd numbers(const json& j, const std::string& field, int size) {
  if (!j.is_array()) bad(field, "expected an array of numbers");
  if (size >= 0 && static_cast<int>(j.size()) != size)
    bad(field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(j.size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = number(j[i], field + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace

OperatorIntent parseIntent(const std::string& line, const HandModel& hand) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception& e) {  // syntax, or a number out of double's range (1e999)
    throw Error(ErrorCode::ParseError, "intent", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) bad("message", "expected a JSON object");
  static const std::vector<std::string> known{"seq", "t", "wrist", "amplitudes", "posture", "confidence", "clear"};
  for (const auto& [key, value] : j.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      bad(key, "unknown field (known: seq, t, wrist, amplitudes, posture, confidence, clear)");
  OperatorIntent in;
  if (!j.contains("seq")) bad("seq", "missing");
  if (!j["seq"].is_number_unsigned() && !(j["seq"].is_number_integer() && j["seq"].get<long long>() >= 0))
    bad("seq", "expected a non-negative integer");
  in.sequence = j["seq"].get<std::uint64_t>();
  if (j.contains("t")) in.timestamp = number(j["t"], "t");
  if (j.contains("wrist")) {
    const json& w = j["wrist"];
    if (!w.is_object() || !w.contains("translation") || !w.contains("quaternion_wxyz"))
      bad("wrist", "expected {\"translation\": [x, y, z], \"quaternion_wxyz\": [w, x, y, z]}");
    const Eigen::VectorXd t = numbers(w["translation"], "wrist.translation", 3);
    const Eigen::VectorXd q = numbers(w["quaternion_wxyz"], "wrist.quaternion_wxyz", 4);
    internal::requireUnitQuaternion({q[0], q[1], q[2], q[3]}, "intent", "wrist.quaternion_wxyz");
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    in.T_object_palm = makeTransform(Vec3(t[0], t[1], t[2]), quat.normalized().toRotationMatrix());
  }
  if (j.contains("amplitudes")) in.amplitudes = numbers(j["amplitudes"], "amplitudes", -1);
  if (j.contains("posture")) {
    const json& p = j["posture"];
    if (!p.is_object()) bad("posture", "expected {joint: rad}");
    Eigen::VectorXd posture = hand.eigengrasps().origin();  // joints not given sit at the eigengrasp origin
    const auto& names = hand.postureJoints();
    for (const auto& [name, value] : p.items()) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) bad("posture." + name, "unknown joint for hand " + hand.name());
      posture[it - names.begin()] = number(value, "posture." + name);
    }
    in.posture = posture;
  }
  if (j.contains("confidence")) {
    const json& c = j["confidence"];
    if (c.is_number()) {
      in.confidence_all = number(c, "confidence");
    } else if (c.is_object()) {
      for (const auto& [name, value] : c.items()) in.confidence[name] = number(value, "confidence." + name);
    } else {
      bad("confidence", "expected a number or {variable: σ}");
    }
  }
  if (j.contains("clear")) {
    if (!j["clear"].is_boolean()) bad("clear", "expected true or false");
    in.clear = j["clear"].get<bool>();
  }
  return in;
}

nlohmann::ordered_json eventJson(const OnlineEvent& e, const HandModel& hand, const GraspSearchSpace& space) {
  nlohmann::ordered_json j;
  j["event"] = toString(e.type);
  j["intent"] = e.intent;
  j["latency_s"] = e.latency;
  j["grasps"] = e.grasps;
  if (e.type != OnlineEvent::Type::Grasp) {
    j["reason"] = e.reason;
    return j;
  }
  const PlannedGrasp& g = e.grasp;
  j["T_object_palm"] = poseJson(g.T_object_palm);
  j["amplitudes"] = std::vector<double>(g.amplitudes.data(), g.amplitudes.data() + g.amplitudes.size());
  j["posture"] = nlohmann::ordered_json::object();
  for (int i = 0; i < hand.postureSize(); ++i)
    j["posture"][hand.postureJoints()[static_cast<std::size_t>(i)]] = g.posture[i];
  j["epsilon"] = g.quality.epsilon;
  j["volume"] = g.quality.volume;
  j["contacts"] = g.contacts.size();
  // Its physics, as a grasps file's: where the closing starts, the squeeze's targets and forces.
  if (const nlohmann::json sq = io::squeezeJson(hand, g.squeeze); !sq.is_null())
    j["squeeze"] = nlohmann::ordered_json(sq);
  writeIntent(j, space, g);
  return j;
}

namespace {

class StreamSource : public IntentSource {
 public:
  StreamSource(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}
  std::optional<std::string> next(const std::atomic<bool>& stop) override {
    std::string line;
    while (!stop.load() && readLine(line))
      if (line.find_first_not_of(" \t\r") != std::string::npos) return line;  // blank lines are not messages
    return std::nullopt;
  }
  // One line, of at most kMaxIntentBytes: the rest of a longer one is skipped, and what is kept is then
  // refused by the parser as malformed JSON (memory stays bounded whatever the sender does).
  bool readLine(std::string& line) {
    line.clear();
    for (int c; (c = in_.get()) != EOF;) {
      if (c == '\n') return true;
      if (line.size() < kMaxIntentBytes) line.push_back(static_cast<char>(c));
    }
    return !line.empty();
  }
  std::string describe() const override { return name_; }

 private:
  std::istream& in_;
  std::string name_;
};

class UdpSource : public IntentSource {
 public:
  explicit UdpSource(int port) : port_(port) {
    if (port < 1 || port > 65535) throw Error(ErrorCode::InvalidArgument, "--udp", "port must be in [1, 65535]");
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw Error(ErrorCode::Internal, "--udp", std::string("socket: ") + std::strerror(errno));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw Error(ErrorCode::InvalidArgument, "--udp",
                  "cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
    }
  }
  ~UdpSource() override { ::close(fd_); }
  std::optional<std::string> next(const std::atomic<bool>& stop) override {
    while (!stop.load()) {
      if (!pending_.empty()) {
        std::string m = std::move(pending_.front());
        pending_.pop_front();
        return m;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;  // wake every 100 ms to see `stop`
      char buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::string datagram(buf, static_cast<std::size_t>(n));
      std::size_t start = 0;  // a datagram may carry several lines
      while (start <= datagram.size()) {
        const std::size_t end = std::min(datagram.find('\n', start), datagram.size());
        std::string line = datagram.substr(start, end - start);
        if (line.find_first_not_of(" \t\r") != std::string::npos) pending_.push_back(std::move(line));
        start = end + 1;
      }
    }
    return std::nullopt;
  }
  std::string describe() const override { return "udp://127.0.0.1:" + std::to_string(port_); }

 private:
  int port_;
  int fd_ = -1;
  std::deque<std::string> pending_;
};

class ReplaySource : public IntentSource {
 public:
  // The trace is checked whole before it plays: every timestamp finite, none going back, and no gap over
  // kMaxReplayGap, so that a replay never waits unbounded (a timestamp far ahead is refused, not slept on).
  explicit ReplaySource(const std::string& path) : path_(path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(ErrorCode::FileNotFound, path, "no such trace file");
    if (std::filesystem::file_size(path, ec) > kMaxTraceBytes)
      throw Error(ErrorCode::ParseError, path, "the trace is over 64 MiB, the most replayed");
    std::ifstream in(path);
    if (!in) throw Error(ErrorCode::FileNotFound, path, "no such trace file");
    std::string line;
    double last = std::nan("");
    for (long n = 1; std::getline(in, line); ++n) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      double t = std::nan("");
      try {
        const json j = json::parse(line);
        if (j.is_object() && j.contains("t")) {
          if (!j["t"].is_number() || !std::isfinite(j["t"].get<double>()))
            throw Error(ErrorCode::ParseError, path, "line " + std::to_string(n) + ": t is not a finite number");
          t = j["t"].get<double>();
        }
      } catch (
          const json::exception&) {  // a malformed line plays as it is and is refused by the planner's reader, in order
      }
      if (std::isfinite(t)) {
        if (std::isfinite(last) && t < last)
          throw Error(ErrorCode::ParseError, path,
                      "line " + std::to_string(n) + ": t goes back (" + std::to_string(t) + " s after " +
                          std::to_string(last) + " s)");
        if (std::isfinite(last) && t - last > kMaxReplayGap)
          throw Error(ErrorCode::ParseError, path,
                      "line " + std::to_string(n) + ": t jumps " + std::to_string(t - last) +
                          " s ahead; a replay waits at most " + std::to_string(static_cast<int>(kMaxReplayGap)) +
                          " s between intents");
        last = t;
      }
      times_.push_back(t);
      lines_.push_back(line);
    }
  }
  std::optional<std::string> next(const std::atomic<bool>& stop) override {
    if (i_ >= lines_.size()) return std::nullopt;
    const double t = times_[i_];
    const std::string& line = lines_[i_++];
    if (std::isfinite(t)) {
      if (!started_) {
        started_ = true;
        t0_ = t;
        wall0_ = std::chrono::steady_clock::now();
      }
      const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(std::max(0.0, t - t0_)));
      while (!stop.load() && std::chrono::steady_clock::now() < due)
        std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + std::chrono::milliseconds(100)));
    }
    if (stop.load()) return std::nullopt;
    return line;
  }
  std::string describe() const override { return path_; }

 private:
  std::string path_;
  std::vector<std::string> lines_;
  std::vector<double> times_;  // each line's t, NaN where it has none
  std::size_t i_ = 0;
  bool started_ = false;
  double t0_ = 0.0;
  std::chrono::steady_clock::time_point wall0_;
};

}  // namespace

std::unique_ptr<IntentSource> streamSource(std::istream& in, std::string name) {
  return std::make_unique<StreamSource>(in, std::move(name));
}
std::unique_ptr<IntentSource> udpSource(int port) {
  return std::make_unique<UdpSource>(port);
}
std::unique_ptr<IntentSource> replaySource(const std::string& path) {
  return std::make_unique<ReplaySource>(path);
}

}  // namespace eigengrasp::cli
