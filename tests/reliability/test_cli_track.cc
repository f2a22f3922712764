// Issue 8, recorded scans (`shapetrack track`): malformed CSV rows get FILE:LINE: message and a
// missing column is named; exit code 2, never a crash. The inputs are a `simulate` folder with
// one file corrupted at a time.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>
#include <regex>
#include <string>
#include <vector>

#include "cli.h"
#include "scenario_fixture.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A simulated recording, made once per test process: ctest runs the cases as parallel
// processes, so each makes its own folder instead of racing on a shared one.
const std::string& Recording() {
  static const std::string dir = [] {
    const std::string root = FreshDir("track-recording-" + std::to_string(::getpid()));
    WriteFile(root + "/short.yaml", ShortScenarioYaml(1.0));
    const ProcessResult r = RunShapetrack({"simulate", root + "/short.yaml", "--out", root + "/sim", "--seed", "4"});
    if (r.exit_code != 0) ADD_FAILURE() << r.Describe();
    return root + "/sim";
  }();
  return dir;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    out.push_back(text.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return out;
}
std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

struct BadRecording {
  std::string name;
  std::string file;  ///< "scans.csv" or "ego.csv"
  /// Edits the file's lines.
  void (*edit)(std::vector<std::string>&);
  std::string expected;  ///< regex the stderr must match; FILE is replaced by the file path
};

std::vector<BadRecording> RecordingCases() {
  return {
      {"missing_column", "scans.csv",
       [](std::vector<std::string>& l) { l[0] = std::regex_replace(l[0], std::regex(",range,"), ",rng,"); },
       "FILE:1: missing column 'range'"},
      {"not_a_number", "scans.csv",
       [](std::vector<std::string>& l) { l[5] = std::regex_replace(l[5], std::regex("^[^,]*,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*"), "0.01,0,1,0.1,12,abc"); },
       "FILE:6: column 'x': 'abc' is not a number"},
      {"short_row", "scans.csv", [](std::vector<std::string>& l) { l[3] = "0.01,0,1"; },
       "FILE:4: expected [0-9]+ fields, found 3"},
      {"unterminated_quote", "scans.csv", [](std::vector<std::string>& l) { l[2] += ",\"oops"; },
       "FILE:3: "},
      {"binary_garbage", "scans.csv",
       [](std::vector<std::string>& l) { l[4] = std::string("\x00\xff\xfe", 3); },
       "FILE:5: "},
      {"non_integer_sensor", "scans.csv",
       [](std::vector<std::string>& l) { l[7] = std::regex_replace(l[7], std::regex("^([^,]*),[^,]*,"), "$1,one,"); },
       "FILE:8: column 'sensor': 'one' is not an integer"},
      {"nan_time", "scans.csv",
       [](std::vector<std::string>& l) { l[2] = std::regex_replace(l[2], std::regex("^[^,]*,"), "nan,"); },
       "FILE:3: column 'time'"},
      {"empty_scans", "scans.csv", [](std::vector<std::string>& l) { l.clear(); }, "FILE"},
      {"ego_missing_column", "ego.csv", [](std::vector<std::string>& l) { l[0] = "time,speed"; },
       "FILE:1: missing column 'yaw_rate'"},
      {"ego_time_goes_back", "ego.csv", [](std::vector<std::string>& l) { std::swap(l[3], l[4]); },
       "FILE:5: time must increase"},
      {"ego_repeated_time", "ego.csv", [](std::vector<std::string>& l) { l[4] = l[3]; },
       "FILE:5: time must increase"},
      {"ego_not_a_number", "ego.csv",
       [](std::vector<std::string>& l) { l[2] = std::regex_replace(l[2], std::regex(",[^,]*,"), ",fast,"); },
       "FILE:3: column 'speed': 'fast' is not a number"},
      // Found by fuzz_recorded_log: one ego row made an empty sweep and dropped every point.
      {"ego_single_row", "ego.csv", [](std::vector<std::string>& l) { l.resize(2); },
       "FILE:2: only one ego row"},
      {"ego_no_rows", "ego.csv", [](std::vector<std::string>& l) { l.resize(1); }, "FILE: no ego motion rows"},
  };
}

void PrintTo(const BadRecording& c, std::ostream* os) { *os << c.name; }

class BadRecordingTest : public ::testing::TestWithParam<BadRecording> {};

TEST_P(BadRecordingTest, TrackGivesFileLineMessageAndExit2) {
  const BadRecording& c = GetParam();
  const std::string src = Recording();
  const std::string dir = FreshDir("track-bad/" + c.name);
  for (const char* f : {"scans.csv", "ego.csv", "scenario.yaml"}) fs::copy_file(src + "/" + f, dir + "/" + f);
  auto lines = Lines(ReadFile(dir + "/" + c.file));
  ASSERT_GT(lines.size(), 10u);
  c.edit(lines);
  WriteFile(dir + "/" + c.file, Join(lines));
  const std::string path = dir + "/" + c.file;
  const ProcessResult r = RunShapetrack({"track", "--scans", dir + "/scans.csv", "--ego", dir + "/ego.csv",
                                         "--out", dir + "/out", "--trackers", "kf"});
  EXPECT_EQ(r.signal, 0) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  const std::string expected = std::regex_replace(c.expected, std::regex("FILE"), path);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("(^|\n)" + expected))) << "expected: " << expected << "\n" << r.Describe();
  EXPECT_FALSE(fs::exists(dir + "/out/tracks.csv")) << "bad input produced output";
}

INSTANTIATE_TEST_SUITE_P(Classes, BadRecordingTest, ::testing::ValuesIn(RecordingCases()),
                         [](const ::testing::TestParamInfo<BadRecording>& i) { return i.param.name; });

TEST(TrackRecording, ValidRecordingTracksAndIsDeterministic) {
  const std::string src = Recording();
  const std::string root = FreshDir("track-ok");
  std::vector<std::string> outs = {root + "/a/out", root + "/b/out"};
  for (const std::string& out : outs) {
    fs::create_directories(fs::path(out).parent_path());
    const ProcessResult r = RunShapetrack({"track", "--scans", src + "/scans.csv", "--ego", src + "/ego.csv",
                                           "--out", out, "--trackers", "grid,kf", "--particles", "30"});
    ASSERT_EQ(r.exit_code, 0) << r.Describe();
  }
  const auto ha = HashTree(outs[0]);
  EXPECT_TRUE(ha.count("tracks.csv"));
  EXPECT_EQ(DiffTrees(ha, HashTree(outs[1])), "");
}

}  // namespace
}  // namespace shapetrack::reliability
