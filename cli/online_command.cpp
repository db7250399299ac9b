// eigengrasp online: the shared-control loop. Intents in (stdin, UDP or a recorded trace), grasps out
// (JSON lines on stdout); a bad message is reported on stderr with its reason and skipped.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "cli_support.hpp"
#include "commands.hpp"
#include "eigengrasp/core/data_paths.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/core/mesh_io.hpp"
#include "intent_stream.hpp"

namespace eigengrasp::cli {
using json = nlohmann::ordered_json;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

void printLine(const json& j) {
  const std::string s = j.dump();
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}
}  // namespace

int onlineCommand(const OnlineArgs& args) {
  if (args.udp != 0 && !args.replay.empty()) throw Error(ErrorCode::InvalidArgument, "online", "give --udp or --replay, not both");
  const HandModel hand = HandModel::load(resolveHandFile(args.hand));
  const auto object = std::make_shared<const Mesh>(loadMesh(resolveObjectFile(args.object)).mesh);
  OnlineOptions options;
  options.intent_budget = parseBudget(args.budget);
  options.planner.max_grasps = args.max_grasps;
  options.planner.threads = args.threads;
  options.planner.seed = args.seed;
  options.planner.energy = energyTypeFromString(args.energy);
  options.planner.annealing = AnnealingParams::named(args.params);
  if (!(args.duration >= 0.0)) throw Error(ErrorCode::InvalidArgument, "--duration", "must be ≥ 0 s");

  std::unique_ptr<IntentSource> source = args.udp != 0 ? udpSource(args.udp)
                                         : !args.replay.empty() ? replaySource(args.replay)
                                                                : streamSource(std::cin, "stdin");
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const GraspSearchSpace space(hand, object->bounds());
  OnlinePlanner planner(hand, object, options, [&](const OnlineEvent& e) { printLine(eventJson(e, hand, space)); });
  {
    json ready{{"event", "ready"}, {"hand", hand.name()}, {"object", args.object}, {"source", source->describe()},
               {"intent_budget_s", options.intent_budget}, {"max_grasps", options.planner.max_grasps}};
    ready["variables"] = json::array();
    for (const auto& v : space.variables()) ready["variables"].push_back({{"name", v.name}, {"min", v.min}, {"max", v.max}});
    printLine(ready);
  }
  // Ends at the source's end, on SIGINT/SIGTERM, or after --duration; a watchdog covers the last case.
  std::thread timer;
  std::atomic<bool> done{false};
  if (args.duration > 0.0)
    timer = std::thread([&] {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(args.duration);
      while (!done.load() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      g_stop.store(true);
    });
  long messages = 0, accepted = 0, skipped = 0;
  while (auto line = source->next(g_stop)) {
    ++messages;
    try {
      planner.submit(parseIntent(*line, hand));
      ++accepted;
    } catch (const std::exception& e) {  // whatever is wrong with one message, the server goes on
      ++skipped;
      std::fprintf(stderr, "eigengrasp online: skipped message %ld: %s\n", messages, e.what());
    }
  }
  // The source ended: let the last intent finish (its grasps or its budget), unless told to stop.
  while (!g_stop.load() && !planner.waitIdle(0.1)) {
  }
  done.store(true);
  planner.stop();
  if (timer.joinable()) timer.join();
  printLine({{"event", "summary"}, {"messages", messages}, {"accepted", accepted}, {"skipped", skipped}, {"steps", planner.steps()}});
  return 0;
}

}  // namespace eigengrasp::cli
