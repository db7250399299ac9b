// End-to-end `eigengrasp run` timings (a pipeline benchmark): the bundled scenes run N times in this
// process, the median of each stage's time from result.json, of the first round's first kept grasp
// (`planned[0].first_seconds`, "first grasp"), and of the whole run; then N fresh
// processes of the CLI (what a user waits for: the dynamic loader, first mesh loads and all), timed
// by their wall clock from fork to exit.
//
// Run: build/bench/run_stats [--seeds] [runs] [scene.yaml ...]   (default 5 runs of datasets/scenes/tabletop and kinect_milk)
//   --seeds: run r plans with seed r + 1 (`run --seed`), in process and fresh, instead of the scene's plan.seed:
//            the time to a grasp depends on the seed, and one scene's seed is one draw of it
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const bool seeds = argc > 1 && std::string(argv[1]) == "--seeds";
  if (seeds) --argc, ++argv;
  int runs = argc > 1 ? std::atoi(argv[1]) : 5;
  if (runs < 1) return 2;
  std::vector<std::string> scenes(argv + std::min(argc, 2), argv + argc);
  if (scenes.empty())
    for (const char* s : {"tabletop", "kinect_milk"}) scenes.push_back(std::string(EIGENGRASP_DATASETS_DIR) + "/scenes/" + s + "/run.yaml");
  const fs::path out = fs::temp_directory_path() / "eigengrasp_run_stats";
  for (const auto& scene : scenes) {
    std::map<std::string, std::vector<double>> t;
    int ok = 0;
    for (int r = 0; r < runs; ++r) {
      eigengrasp::cli::RunArgs a;
      a.scene = scene;
      a.out = out.string();
      a.no_render = true;
      if (seeds) a.seed = r + 1;
      ok += eigengrasp::cli::runCommand(a) == 0;
      std::ifstream f(out / "result.json");
      const auto j = nlohmann::json::parse(f);
      for (const auto& s : j["stages"]) t[s["name"]].push_back(1e3 * s["seconds"].get<double>());
      // The first kept grasp of the run's first planning round, ms into its search (the planner's share).
      if (j.contains("planned") && !j["planned"].empty() && j["planned"][0]["first_seconds"].is_number())
        t["first grasp"].push_back(1e3 * j["planned"][0]["first_seconds"].get<double>());
      t["all"].push_back(1e3 * j["seconds"].get<double>());
    }
    std::printf("%s: %d/%d reached; median ms:", scene.c_str(), ok, runs);
    for (const char* k : {"load", "localize", "select", "plan", "first grasp", "reach", "all"}) {
      auto v = t[k];
      std::sort(v.begin(), v.end());
      std::printf(" %s %.0f", k, v.empty() ? 0.0 : v[v.size() / 2]);
    }
    std::printf("\n");
    // Fresh processes: `eigengrasp run --scene S --out DIR --no-render`, stdout and stderr to /dev/null.
    std::vector<double> wall;
    int fresh_ok = 0;
    for (int r = 0; r < runs; ++r) {
      std::fflush(stdout);  // or the child repeats what is buffered
      const auto t0 = std::chrono::steady_clock::now();
      const pid_t pid = fork();
      if (pid == 0) {
        std::freopen("/dev/null", "w", stdout);
        std::freopen("/dev/null", "w", stderr);
        const std::string seed = std::to_string(r + 1);
        if (seeds) execl(EIGENGRASP_CLI, EIGENGRASP_CLI, "run", "--scene", scene.c_str(), "--out", out.c_str(), "--no-render", "--seed", seed.c_str(), static_cast<char*>(nullptr));
        else execl(EIGENGRASP_CLI, EIGENGRASP_CLI, "run", "--scene", scene.c_str(), "--out", out.c_str(), "--no-render", static_cast<char*>(nullptr));
        _exit(127);
      }
      int status = 0;
      waitpid(pid, &status, 0);
      wall.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      fresh_ok += WIFEXITED(status) && WEXITSTATUS(status) == 0;
    }
    std::sort(wall.begin(), wall.end());
    std::printf("%s: fresh processes %d/%d reached; wall ms median %.0f, min %.0f, max %.0f\n", scene.c_str(), fresh_ok, runs, wall[wall.size() / 2],
                wall.front(), wall.back());
  }
  return 0;
}
