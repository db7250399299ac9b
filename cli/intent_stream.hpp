#pragma once
// The on-line planner's input and output: operator intents as JSON lines (docs/ONLINE.md), the sources
// they come from (an adapter interface: a stream, UDP datagrams, a recorded trace; LSL can be one more),
// and the JSON lines the planner answers with.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <chrono>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eigengrasp/planning/online_planner.hpp"

namespace eigengrasp::cli {

/// Parses one message. Throws Error(ParseError or InvalidArgument) with the reason: malformed JSON, a
/// field of the wrong type or size, a non-finite number, an unknown joint. Whether the intent fits the
/// planner (order, ranges) is OnlinePlanner::submit's to say.
OperatorIntent parseIntent(const std::string& line, const HandModel& hand);

/// The JSON line for an event (`space` names the variables).
nlohmann::ordered_json eventJson(const OnlineEvent& event, const HandModel& hand, const GraspSearchSpace& space);

/// Where intents come from. next() blocks until a message arrives (returned as text, one intent), the
/// source ends (nullopt), or `stop` is set (nullopt).
class IntentSource {
public:
  virtual ~IntentSource() = default;
  virtual std::optional<std::string> next(const std::atomic<bool>& stop) = 0;
  virtual std::string describe() const = 0;
};

/// One message per line of a stream (stdin).
std::unique_ptr<IntentSource> streamSource(std::istream& in, std::string name);
/// One message per datagram (or per line of one) on 127.0.0.1:port, the BCI2000 WATCH style. Throws if
/// the port cannot be bound.
std::unique_ptr<IntentSource> udpSource(int port);
/// A recorded trace (JSON lines), played at its own timestamps ("t", s): each line is released when
/// t − t_first has passed since the first. Lines without a readable "t" go out at once (and are then
/// judged by the parser like any other). The whole trace is checked first: a t that is not finite, goes
/// back, or jumps more than kMaxReplayGap ahead is a ParseError naming the line; a file over
/// kMaxTraceBytes is refused.
constexpr std::size_t kMaxIntentBytes = 1 << 20;        ///< one intent line (stdin, a trace, a datagram)
constexpr double kMaxReplayGap = 60.0;                  ///< s between consecutive intents of a trace
constexpr std::uintmax_t kMaxTraceBytes = 64ull << 20;  ///< a recorded trace's size
std::unique_ptr<IntentSource> replaySource(const std::string& path);

}  // namespace eigengrasp::cli
