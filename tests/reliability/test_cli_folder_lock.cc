// Issue 15, "One writer per output folder": mc, run, simulate and track refuse a folder whose
// lock another process holds (exit 1, the holder named, the folder untouched), mc-merge refuses
// a shard folder that is still being written, and a lock left by a SIGKILLed mc is taken over.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"
#include "scenario_fixture.h"
#include "shapetrack/eval/folder_lock.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> Mc(const std::string& scenario, const std::string& out, int runs) {
  return {"mc", scenario, "--out", out, "--runs", std::to_string(runs), "--jobs", "1", "--seed", "8",
          "--trackers", "kf", "--quiet"};
}

TEST(FolderLockCli, EveryWriterRefusesAHeldFolderAndLeavesItUnchanged) {
  const std::string root = FreshDir("lock-held");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(1.0));
  const std::string sim = root + "/sim";
  ASSERT_EQ(RunShapetrack({"simulate", scenario, "--out", sim}).exit_code, 0);
  const std::string out = root + "/out";
  const ProcessResult first = RunShapetrack(Mc(scenario, out, 2));
  ASSERT_EQ(first.exit_code, 0) << first.Describe();
  ASSERT_FALSE(fs::exists(out + "/.shapetrack.lock")) << "a finished mc leaves its lock file behind";
  const auto before = HashTree(out);

  const std::string pid = std::to_string(::getpid());
  {
    eval::FolderLock held(out, "shapetrack held-by-test");
    const std::vector<std::vector<std::string>> writers = {
        Mc(scenario, out, 2),
        {"run", scenario, "--out", out, "--trackers", "kf"},
        {"simulate", scenario, "--out", out},
        {"track", "--scans", sim + "/scans.csv", "--ego", sim + "/ego.csv", "--out", out, "--trackers", "kf"},
        {"mc-merge", out, "--out", root + "/merged"},
    };
    for (const auto& args : writers) {
      const ProcessResult r = RunShapetrack(args);
      EXPECT_EQ(r.exit_code, 1) << args[0] << "\n" << r.Describe();
      EXPECT_NE(r.err.find(out + ": is in use by pid " + pid + " on host "), std::string::npos)
          << args[0] << "\n" << r.Describe();
      EXPECT_NE(r.err.find("(shapetrack held-by-test); wait for it or remove " + out + "/.shapetrack.lock"),
                std::string::npos)
          << r.Describe();
    }
  }
  EXPECT_EQ(DiffTrees(before, HashTree(out)), "") << "a refused writer changed the folder";
  EXPECT_FALSE(fs::exists(root + "/merged")) << "a refused mc-merge created its output";
}

TEST(FolderLockCli, SecondMcIsRefusedAndAKilledMcsLockIsTakenOver) {
  const std::string root = FreshDir("lock-mc");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(3.0));
  const std::string out = root + "/out";
  const int kRuns = 6;
  const pid_t holder = SpawnShapetrack(Mc(scenario, out, kRuns), root + "/first.log");
  const std::string lock_file = out + "/.shapetrack.lock";
  const std::string pid_field = "\"pid\":" + std::to_string(holder);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  ProcessResult early;
  while (ReadFile(lock_file).find(pid_field) == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    if (Ended(holder, &early)) FAIL() << "the first mc ended too early: " << early.Describe() << ReadFile(root + "/first.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_NE(ReadFile(lock_file).find(pid_field), std::string::npos) << ReadFile(lock_file);

  const ProcessResult second = RunShapetrack(Mc(scenario, out, kRuns));
  const bool first_still_running = !Ended(holder, &early);
  ASSERT_TRUE(first_still_running) << "the first mc finished before the second could meet it";
  EXPECT_EQ(second.exit_code, 1) << second.Describe();
  EXPECT_NE(second.err.find(out + ": is in use by pid " + std::to_string(holder) + " on host "), std::string::npos)
      << second.Describe();
  EXPECT_NE(second.err.find("(shapetrack mc)"), std::string::npos) << second.Describe();

  ASSERT_EQ(::kill(holder, SIGKILL), 0);
  ASSERT_EQ(Wait(holder).signal, SIGKILL);
  ASSERT_TRUE(fs::exists(lock_file)) << "SIGKILL leaves the lock file";

  const ProcessResult resumed = RunShapetrack(Mc(scenario, out, kRuns));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.Describe();
  EXPECT_NE(resumed.err.find("took over the lock left by pid " + std::to_string(holder)), std::string::npos)
      << resumed.Describe();
  EXPECT_FALSE(fs::exists(lock_file));
  // Every (run, tracker) row once: nothing doubled by the refused second mc.
  const std::string csv = ReadFile(out + "/runs.csv");
  std::size_t rows = 0;
  for (char c : csv) rows += c == '\n';
  const ProcessResult clean = RunShapetrack(Mc(scenario, root + "/clean", kRuns));
  ASSERT_EQ(clean.exit_code, 0) << clean.Describe();
  EXPECT_EQ(csv, ReadFile(root + "/clean/runs.csv"));
  EXPECT_GT(rows, static_cast<std::size_t>(kRuns));
}

}  // namespace
}  // namespace shapetrack::reliability
