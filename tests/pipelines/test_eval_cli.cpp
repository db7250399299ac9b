#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "eigengrasp/core/error.hpp"
#include "eigengrasp/pipelines/eval.hpp"
#include "test_support.hpp"

using namespace eigengrasp;
namespace fs = std::filesystem;

namespace {
std::vector<std::string> trialIds(const fs::path& csv) {
  std::vector<std::string> ids;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line.substr(0, 6), "trial,");
  while (std::getline(f, line))
    if (!line.empty()) ids.push_back(line.substr(0, line.find(',')));
  return ids;
}
}  // namespace

namespace {
// Every trial's row without its times (the columns a clock changes): trial → the rest.
std::map<std::string, std::string> rowsWithoutTimes(const fs::path& csv) {
  std::map<std::string, std::string> out;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    if (cells.size() < 14) continue;
    out[cells[0]] = cells[5] + "|" + cells[8] + "|" + cells[9] + "|" + cells[10] + "|" + cells[11] + "|" + cells[12] + "|" + cells[13];
  }
  return out;
}
}  // namespace

TEST(EvalCli, a_step_limited_dataset_gives_the_same_trials_on_any_number_of_workers) {
  const fs::path dir = test::tempDir("eval_determinism");
  std::ofstream(dir / "d.yaml") << "objects: [soup_can, mug]\nhands: [human20]\nsigmas: [none, 0.6]\nbudget: 300\nmax_steps: 200000\nseeds: 2\n";
  cli::EvalArgs one, two;
  one.dataset = two.dataset = (dir / "d.yaml").string();
  one.out = (dir / "one").string(), one.workers = 1, one.no_report = true;
  two.out = (dir / "two").string(), two.workers = 2, two.no_report = true;
  ASSERT_EQ(cli::evalCommand(one), 0);
  ASSERT_EQ(cli::evalCommand(two), 0);
  const auto a = rowsWithoutTimes(dir / "one/trials.csv"), b = rowsWithoutTimes(dir / "two/trials.csv");
  ASSERT_EQ(a.size(), 8u);
  EXPECT_EQ(a, b);
}

TEST(EvalCli, trials_are_resumed_split_into_shards_and_merged_into_one_report) {
  const fs::path dir = test::tempDir("eval");
  std::ofstream(dir / "d.yaml") << "objects: [soup_can]\nhands: [human20]\nsigmas: [none, 0.9]\nbudget: 300\nmax_steps: 200000\nseeds: 3\n";
  cli::EvalArgs a;
  a.dataset = (dir / "d.yaml").string();
  a.out = (dir / "all").string();
  ASSERT_EQ(cli::evalCommand(a), 0);
  const auto all = trialIds(dir / "all/trials.csv");
  ASSERT_EQ(all.size(), 6u);  // 1 object × 1 hand × 2 σ × 3 seeds
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), 6u);
  EXPECT_TRUE(fs::exists(dir / "all/index.html"));
  EXPECT_TRUE(fs::exists(dir / "all/success.png"));
  EXPECT_TRUE(fs::exists(dir / "all/img/human20_soup_can.png"));
  // A rerun resumes: nothing is run twice.
  ASSERT_EQ(cli::evalCommand(a), 0);
  EXPECT_EQ(trialIds(dir / "all/trials.csv").size(), 6u);
  // Two shards take disjoint slices that together are the whole; merge joins them.
  cli::EvalArgs s0 = a, s1 = a;
  s0.out = (dir / "s0").string(), s0.shard = "0/2", s0.no_report = true;
  s1.out = (dir / "s1").string(), s1.shard = "1/2", s1.no_report = true;
  ASSERT_EQ(cli::evalCommand(s0), 0);
  ASSERT_EQ(cli::evalCommand(s1), 0);
  const auto a0 = trialIds(dir / "s0/trials.csv"), a1 = trialIds(dir / "s1/trials.csv");
  EXPECT_EQ(a0.size(), 3u);
  EXPECT_EQ(a1.size(), 3u);
  std::set<std::string> both(a0.begin(), a0.end());
  both.insert(a1.begin(), a1.end());
  EXPECT_EQ(both, std::set<std::string>(all.begin(), all.end()));
  cli::EvalArgs m;
  m.merge = true;
  m.out = (dir / "merged").string();
  m.dataset = a.dataset;
  m.inputs = {s0.out, s1.out, s0.out};  // a shard given twice counts once
  ASSERT_EQ(cli::evalCommand(m), 0);
  EXPECT_EQ(trialIds(dir / "merged/trials.csv").size(), 6u);
  EXPECT_TRUE(fs::exists(dir / "merged/index.html"));
  // Bad input.
  cli::EvalArgs bad = a;
  bad.shard = "2/2";
  EXPECT_THROW(cli::evalCommand(bad), Error);
  std::ofstream(dir / "bad.yaml") << "objects: [soup_can]\nsigmas: [1.5]\n";
  bad = a;
  bad.dataset = (dir / "bad.yaml").string();
  EXPECT_THROW(cli::evalCommand(bad), Error);
  std::ofstream(dir / "none.yaml") << "hands: [human20]\n";
  bad.dataset = (dir / "none.yaml").string();
  EXPECT_THROW(cli::evalCommand(bad), Error);
  bad.dataset = (dir / "missing.yaml").string();
  EXPECT_THROW(cli::evalCommand(bad), Error);
}

TEST(EvalCli, with_reach_each_grasp_is_approached_then_reached_by_the_arm) {
  // The mug on a table in front of the Panda: every trial that finds a grasp reaches it; placed 2.5 m
  // away, no grasp passes the approach test and the trials say so.
  const fs::path dir = test::tempDir("eval_reach");
  std::ofstream(dir / "near.yaml") << "objects: [mug]\nhands: [human20]\nsigmas: [none]\nbudget: 300\nmax_steps: 200000\nseeds: 3\nreach: {arm: panda, place: [0.5, 0.0, 0.0]}\n";
  std::ofstream(dir / "far.yaml") << "objects: [mug]\nhands: [human20]\nsigmas: [none]\nbudget: 300\nmax_steps: 3000\nseeds: 1\nreach: {arm: panda, place: [2.5, 0.0, 0.0]}\n";
  auto rows = [](const fs::path& csv) {
    std::vector<std::vector<std::string>> out;
    std::ifstream f(csv);
    std::string line;
    std::getline(f, line);
    EXPECT_NE(line.find("reached,reach_s,reach_status"), std::string::npos) << line;
    while (std::getline(f, line)) {
      std::vector<std::string> c;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
      out.push_back(c);
    }
    return out;
  };
  cli::EvalArgs a;
  a.dataset = (dir / "near.yaml").string();
  a.out = (dir / "near").string();
  ASSERT_EQ(cli::evalCommand(a), 0);
  const auto near = rows(dir / "near/trials.csv");
  EXPECT_EQ(near.size(), 3u);
  for (const auto& c : near) {
    ASSERT_GE(c.size(), 17u);  // (the simulation's columns follow, empty here)
    EXPECT_EQ(c[5], "1") << c[0];
    EXPECT_EQ(c[14], "1") << c[0];
    EXPECT_EQ(c[16], "reached") << c[0];
  }
  std::ifstream html(dir / "near/index.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("reached by the arm"), std::string::npos);
  a.dataset = (dir / "far.yaml").string();
  a.out = (dir / "far").string();
  a.no_report = true;
  ASSERT_EQ(cli::evalCommand(a), 0);
  const auto far = rows(dir / "far/trials.csv");
  ASSERT_EQ(far.size(), 1u);
  EXPECT_EQ(far[0][5], "0");
  EXPECT_EQ(far[0][14], "0");
  EXPECT_EQ(far[0][16], "no_approach");
  std::ofstream(dir / "bad.yaml") << "objects: [mug]\nreach: {place: [0.5, 0.0]}\n";
  a.dataset = (dir / "bad.yaml").string();
  EXPECT_THROW(cli::evalCommand(a), Error);
  // reach.approach_cone: read in radians (every direction by default), named when out of range.
  std::ofstream(dir / "cone.yaml") << "objects: [mug]\nreach: {arm: panda, approach_cone: 1.2}\n";
  EXPECT_EQ(loadEvalDataset(dir / "cone.yaml").approach_cone, 1.2);
  EXPECT_EQ(loadEvalDataset(dir / "near.yaml").approach_cone, M_PI);
  std::ofstream(dir / "badcone.yaml") << "objects: [mug]\nreach: {arm: panda, approach_cone: 0}\n";
  try {
    loadEvalDataset(dir / "badcone.yaml");
    ADD_FAILURE() << "a cone of 0 rad was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reach.approach_cone"), std::string::npos) << e.what();
  }
}
