// Issue 8, scenario files: every bad-input class, fed to the real `shapetrack` binary, gives a
// located message (FILE:LINE:COL: key.path: message) and exit code 2 — never a crash, never a
// silently different scenario. Drives `validate` (all errors listed) and `simulate` (must
// refuse before writing anything).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cli.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct BadScenario {
  std::string name;      ///< test name and file stem
  std::string yaml;      ///< file contents
  std::string key_path;  ///< expected key path in the message ("" = top level)
  std::string message;   ///< expected part of the message
};

void PrintTo(const BadScenario& c, std::ostream* os) { *os << c.name; }

std::string Seg(const std::string& segments) {
  return "duration: 3\nobjects:\n  - id: a\n    shape: car\n    motion:\n      start: {x: 20, y: 0, speed: 10}\n"
         "      segments:\n" + segments;
}

std::vector<BadScenario> ScenarioCases() {
  std::vector<BadScenario> c;
  c.push_back({"empty_file", "", "", "empty"});
  c.push_back({"only_comments", "# nothing here\n\n# at all\n", "", "empty"});
  c.push_back({"binary_garbage", std::string("\x00\x01\x02\xff\xfe\x89PNG\r\n\x1a\n\x00\x00", 14), "", ""});
  c.push_back({"binary_nul_in_text", std::string("duration: 5\nname: a\x00" "b\n", 22), "", ""});
  c.push_back({"non_utf8_latin1", "name: \"caf\xe9\"\nduration: 5\n", "", "UTF-8"});
  c.push_back({"non_utf8_bad_sequence", "duration: 5\ndescription: \xc3\x28\xa0\xa1\n", "", "UTF-8"});
  c.push_back({"deep_nesting_flow", "a: " + std::string(3000, '[') + std::string(3000, ']') + "\n", "", "nesting is too deep"});
  {
    std::string deep;
    for (int i = 0; i < 2000; ++i) deep += "{a: ";
    deep += "1" + std::string(2000, '}') + "\n";
    c.push_back({"deep_nesting_maps", deep, "", "nesting is too deep"});
  }
  c.push_back({"list_where_map_belongs", "- name: x\n- duration: 3\n", "", "expected a mapping"});
  c.push_back({"objects_map_not_list", "objects:\n  id: a\n  shape: car\n", "objects", "expected a list"});
  c.push_back({"ego_list_not_map", "ego:\n  - shape: car\n", "ego", "expected a mapping"});
  c.push_back({"string_for_number", "duration: five\n", "duration", "expected a number"});
  c.push_back({"quoted_number_string", "physics_dt: \"fast\"\n", "physics_dt", "expected a number"});
  c.push_back({"list_for_number", "duration: [1, 2]\n", "duration", "expected a number"});
  c.push_back({"nan_number", "duration: .nan\n", "duration", "finite"});
  c.push_back({"inf_number", "duration: .inf\n", "duration", "finite"});
  c.push_back({"overflowing_number", "duration: 1e400\n", "duration", ""});
  c.push_back({"negative_scenario_duration", "duration: -5\n", "duration", "out of range"});
  c.push_back({"negative_segment_duration", Seg("        - {duration: -2}\n"), "objects[0].motion.segments[0].duration", "out of range"});
  c.push_back({"zero_segment_duration", Seg("        - {duration: 0}\n"), "objects[0].motion.segments[0].duration", "out of range"});
  c.push_back({"start_speed_over_limit", "ego:\n  motion:\n    start: {x: 0, y: 0, speed: 900}\n", "ego.motion.start.speed", "out of range"});
  c.push_back({"segment_speed_over_limit", Seg("        - {duration: 1, speed: 500}\n"), "objects[0].motion.segments[0].speed", "out of range"});
  c.push_back({"acceleration_to_impossible_speed", Seg("        - {duration: 100, acceleration: 49}\n"), "objects[0].motion.segments[0]", "speed"});
  c.push_back({"speed_becomes_negative", Seg("        - {duration: 20, acceleration: -1}\n"), "objects[0].motion.segments[0]", "negative"});
  c.push_back({"waypoints_coincide", "objects:\n  - id: w\n    shape: car\n    motion:\n      waypoints: [{x: 0, y: 0, speed: 1}, {x: 0, y: 0, speed: 1}]\n",
               "objects[0].motion.waypoints[1]", "coincides"});
  c.push_back({"unknown_key", "duraton: 5\n", "duraton", "unknown key"});
  c.push_back({"duplicate_key", "duration: 5\nduration: 6\n", "duration", "duplicate key"});
  c.push_back({"duplicate_object_id", "objects:\n  - {id: a, shape: car, motion: {start: {x: 20, y: 0}}}\n"
               "  - {id: a, shape: car, motion: {start: {x: 40, y: 0}}}\n", "objects[1].id", "duplicate object id"});
  c.push_back({"reserved_id", "objects:\n  - {id: ego, shape: car, motion: {start: {x: 20, y: 0}}}\n", "objects[0].id", "reserved"});
  c.push_back({"self_intersecting_polygon", "objects:\n  - id: bowtie\n    shape: {polygon: [[0,0],[2,2],[2,0],[0,2]]}\n    motion: {start: {x: 20, y: 0}}\n",
               "objects[0].shape.polygon", ""});
  c.push_back({"collinear_polygon", "objects:\n  - id: line\n    shape: {polygon: [[0,0],[1,0],[2,0],[3,0]]}\n    motion: {start: {x: 20, y: 0}}\n",
               "objects[0].shape.polygon", ""});
  c.push_back({"unknown_template", "objects:\n  - {id: a, shape: spaceship, motion: {start: {x: 20, y: 0}}}\n", "objects[0].shape", "unknown shape template"});
  c.push_back({"bad_frequency", "sensors:\n  - {frequency_hz: 30}\n", "sensors[0].frequency_hz", "12.5, 25 or 50"});
  c.push_back({"yaml_syntax_error", "duration: 5\nego: {shape: car\n", "", "YAML syntax error"});
  c.push_back({"tab_indentation", "duration: 5\nego:\n\tshape: car\n", "", "YAML"});
  c.push_back({"undefined_alias", "objects:\n  - *nothing\n", "", ""});
  c.push_back({"disappear_before_appear", "objects:\n  - {id: a, shape: car, appear: 5, disappear: 3, motion: {start: {x: 20, y: 0}}}\n",
               "objects[0].disappear", "later than appear"});
  return c;
}

class BadScenarioTest : public ::testing::TestWithParam<BadScenario> {};

// FILE:LINE:COL: key.path: message, as Diagnostic::ToString prints it.
std::regex LocatedLine(const std::string& file, const std::string& key_path) {
  const auto esc = [](const std::string& s) { return std::regex_replace(s, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"); };
  const std::string key = key_path.empty() ? "[^:]*" : esc(key_path);
  return std::regex("(^|\n)" + esc(file) + ":[0-9]+:[0-9]+: " + key + ": [^\n]+");
}

TEST_P(BadScenarioTest, ValidateGivesLocatedMessageAndExit2) {
  const BadScenario& c = GetParam();
  const std::string dir = FreshDir("bad-scenarios/" + c.name);
  const std::string file = dir + "/" + c.name + ".yaml";
  WriteFile(file, c.yaml);
  const ProcessResult r = RunShapetrack({"validate", file});
  EXPECT_EQ(r.signal, 0) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(std::regex_search(r.out, LocatedLine(file, c.key_path)))
      << "expected FILE:LINE:COL: " << c.key_path << ": ...\n" << r.Describe();
  EXPECT_THAT(r.out, HasSubstr(c.message)) << r.Describe();
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("bad file"))) << "misleading yaml-cpp text\n" << r.Describe();
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr(": ok"))) << r.Describe();
}

TEST_P(BadScenarioTest, SimulateRefusesBeforeWritingAnything) {
  const BadScenario& c = GetParam();
  const std::string dir = FreshDir("bad-scenarios-sim/" + c.name);
  const std::string file = dir + "/" + c.name + ".yaml";
  WriteFile(file, c.yaml);
  const std::string out = dir + "/out";
  const ProcessResult r = RunShapetrack({"simulate", file, "--out", out});
  EXPECT_EQ(r.signal, 0) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(std::regex_search(r.err, LocatedLine(file, c.key_path))) << r.Describe();
  EXPECT_FALSE(fs::exists(out + "/scans.csv")) << "an invalid scenario produced output";
}

INSTANTIATE_TEST_SUITE_P(Classes, BadScenarioTest, ::testing::ValuesIn(ScenarioCases()),
                         [](const ::testing::TestParamInfo<BadScenario>& i) { return i.param.name; });

TEST(BadScenarioFiles, MissingFileIsBadInput) {
  const std::string dir = FreshDir("missing-file");
  const ProcessResult r = RunShapetrack({"validate", dir + "/does-not-exist.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_THAT(r.out + r.err, HasSubstr("does-not-exist.yaml")) << r.Describe();
}

TEST(BadScenarioFiles, FolderInsteadOfFileIsBadInput) {
  const std::string dir = FreshDir("folder-as-file");
  const ProcessResult r = RunShapetrack({"validate", dir});
  EXPECT_EQ(r.signal, 0) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
}

// A huge file: either refused up front with a clear message, or read; never a crash or an
// out-of-memory kill. 20 MiB of objects is far beyond any real scenario (while unlimited,
// yaml-cpp spends about a minute on it).
TEST(BadScenarioFiles, HugeFileIsRefusedWithAClearMessage) {
  const std::string dir = FreshDir("huge-file");
  const std::string file = dir + "/huge.yaml";
  std::string yaml = "duration: 5\nobjects:\n";
  const std::string row = "  - {id: oXXXXXXXX, shape: car, motion: {start: {x: 100, y: 100, speed: 1}}}\n";
  yaml.reserve(20u << 20);
  while (yaml.size() < (20u << 20)) yaml += row;
  WriteFile(file, yaml);
  const ProcessResult r = RunShapetrack({"validate", file});
  EXPECT_EQ(r.signal, 0) << r.Describe();
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_TRUE(std::regex_search(r.out, LocatedLine(file, ""))) << r.Describe();
  EXPECT_THAT(r.out, HasSubstr("too large")) << r.Describe().substr(0, 2000);
}

// Objects that start overlapping each other or the ego: the scenario is valid (it is what was
// written) but a warning names both ids.
TEST(ScenarioWarnings, OverlappingObjectsAreReportedWithTheirIds) {
  const std::string dir = FreshDir("overlap");
  const std::string file = dir + "/overlap.yaml";
  WriteFile(file,
            "duration: 2\nobjects:\n"
            "  - {id: first, shape: car, motion: {start: {x: 20, y: 0, speed: 0}}}\n"
            "  - {id: second, shape: van, motion: {start: {x: 21, y: 0.5, speed: 0}}}\n"
            "  - {id: far, shape: car, motion: {start: {x: 60, y: 10, speed: 0}}}\n"
            "statics:\n"
            "  - {id: on_ego, shape: {box: {length: 2, width: 2}}, pose: {x: 1, y: 0}}\n");
  const ProcessResult r = RunShapetrack({"validate", file});
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  const std::string all = r.out + r.err;
  EXPECT_TRUE(std::regex_search(all, std::regex("warning.*first.*second|warning.*second.*first|first.*second.*warning")))
      << r.Describe();
  EXPECT_TRUE(std::regex_search(all, std::regex("on_ego[^\n]*ego|ego[^\n]*on_ego"))) << r.Describe();
  EXPECT_THAT(all, ::testing::Not(HasSubstr("far"))) << "a separated object was reported\n" << r.Describe();
}

TEST(ScenarioFiles, EveryShippedScenarioValidates) {
  for (const auto& e : fs::directory_iterator(fs::path(SHAPETRACK_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const ProcessResult r = RunShapetrack({"validate", e.path().string()});
    EXPECT_EQ(r.exit_code, 0) << e.path() << "\n" << r.Describe();
  }
}

}  // namespace
}  // namespace shapetrack::reliability
