// Issue 8: a Monte-Carlo batch killed with SIGKILL resumes without losing or redoing a
// finished run. The batch is killed as soon as two runs are persisted; the resumed batch must
// keep those run files untouched (same inode, same bytes), run only the missing ones, and end
// with exactly the bytes of an uninterrupted batch.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"
#include "scenario_fixture.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;

// Finished runs: runs/run-NNNNNN.json (temporary files of an interrupted write excluded).
std::map<std::string, ino_t> FinishedRuns(const std::string& dir) {
  std::map<std::string, ino_t> out;
  if (!fs::exists(dir + "/runs")) return out;
  for (const auto& e : fs::directory_iterator(dir + "/runs")) {
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, std::regex("run-[0-9]+\\.json"))) continue;
    struct stat st {};
    if (::stat(e.path().c_str(), &st) == 0) out[name] = st.st_ino;
  }
  return out;
}

TEST(MonteCarloResume, SigkilledBatchResumesWithoutLosingOrRedoingRuns) {
  const std::string root = FreshDir("mc-resume");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(3.0));
  fs::create_directories(root + "/killed");
  fs::create_directories(root + "/reference");
  const std::string killed = root + "/killed/out", reference = root + "/reference/out";
  const int kRuns = 10;
  const std::vector<std::string> common = {"--runs", std::to_string(kRuns), "--jobs", "1", "--seed", "21",
                                           "--trackers", "kf,box", "--quiet"};
  auto args = [&](const std::string& out) {
    std::vector<std::string> a = {"mc", scenario, "--out", out};
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };

  const pid_t pid = SpawnShapetrack(args(killed), root + "/killed.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  ProcessResult early;
  while (FinishedRuns(killed).size() < 2 && std::chrono::steady_clock::now() < deadline) {
    if (Ended(pid, &early)) FAIL() << "the batch ended before it could be killed: " << early.Describe()
                                   << ReadFile(root + "/killed.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const ProcessResult dead = Wait(pid);
  ASSERT_EQ(dead.signal, SIGKILL) << "the batch finished before it could be killed\n" << ReadFile(root + "/killed.log");

  const std::map<std::string, ino_t> before = FinishedRuns(killed);
  ASSERT_GE(before.size(), 2u);
  ASSERT_LT(before.size(), static_cast<std::size_t>(kRuns)) << "nothing left to resume";
  std::map<std::string, std::string> bytes_before;
  for (const auto& [name, ino] : before) bytes_before[name] = ReadFile(killed + "/runs/" + name);
  EXPECT_FALSE(fs::exists(killed + "/runs.csv")) << "a killed batch must not look finished";

  const ProcessResult resumed = RunShapetrack(args(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.Describe();
  // "mc: shard 0/1: 10 runs (K resumed, M run now, F failed) ..."
  std::smatch m;
  ASSERT_TRUE(std::regex_search(resumed.err, m, std::regex("\\(([0-9]+) resumed, ([0-9]+) run now"))) << resumed.Describe();
  EXPECT_EQ(std::stoul(m[1]), before.size()) << "finished runs were redone or lost";
  EXPECT_EQ(std::stoul(m[2]), kRuns - before.size());

  const std::map<std::string, ino_t> after = FinishedRuns(killed);
  EXPECT_EQ(after.size(), static_cast<std::size_t>(kRuns));
  for (const auto& [name, ino] : before) {
    ASSERT_TRUE(after.count(name)) << name << " lost";
    EXPECT_EQ(after.at(name), ino) << name << " was rewritten";
    EXPECT_EQ(ReadFile(killed + "/runs/" + name), bytes_before[name]) << name << " changed";
  }

  // Same bytes as a batch that was never interrupted (temporary files left by the kill aside).
  const ProcessResult ref = RunShapetrack(args(reference));
  ASSERT_EQ(ref.exit_code, 0) << ref.Describe();
  auto hk = HashTree(killed), hr = HashTree(reference);
  for (auto it = hk.begin(); it != hk.end();)
    it = it->first.find(".tmp.") != std::string::npos ? hk.erase(it) : std::next(it);
  EXPECT_TRUE(hr.count("runs.csv"));
  EXPECT_EQ(DiffTrees(hk, hr), "");
}

}  // namespace
}  // namespace shapetrack::reliability
