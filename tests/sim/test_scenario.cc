#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim {
namespace {
using ::testing::HasSubstr;

std::string AllErrors(const LoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += e.ToString() + "\n";
  return s;
}

const char* kMinimal = R"(name: t
duration: 2
objects:
  - id: car1
    shape: car
    motion:
      start: {x: 20, y: 0, yaw_deg: 180, speed: 5}
)";

TEST(Scenario, EveryShippedScenarioValidatesAndRoundTrips) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SHAPETRACK_SOURCE_DIR "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const LoadResult r = LoadScenarioFile(entry.path().string());
    ASSERT_TRUE(r.scenario) << AllErrors(r);
    const std::string resolved = ResolvedYaml(*r.scenario);
    const LoadResult again = LoadScenarioString(resolved, "resolved.yaml");
    ASSERT_TRUE(again.scenario) << AllErrors(again) << resolved;
    EXPECT_EQ(ResolvedYaml(*again.scenario), resolved) << entry.path();
  }
  EXPECT_GE(count, 8);
}

TEST(Scenario, DefaultsAreFilledIn) {
  const LoadResult r = LoadScenarioString(kMinimal, "min.yaml");
  ASSERT_TRUE(r.scenario) << AllErrors(r);
  const ScenarioSpec& s = *r.scenario;
  ASSERT_EQ(s.sensors.size(), 2u);
  EXPECT_DOUBLE_EQ(s.sensors[0].mount.x, 3.6);
  EXPECT_DOUBLE_EQ(s.sensors[0].mount.y, 0.8);
  EXPECT_DOUBLE_EQ(s.sensors[1].mount.y, -0.8);
  ASSERT_EQ(s.sensors[0].layers.size(), 4u);
  EXPECT_NEAR(s.sensors[0].layers[0].elevation * 180 / M_PI, -1.2, 1e-12);
  EXPECT_NEAR(s.sensors[0].layers[3].elevation * 180 / M_PI, 1.2, 1e-12);
  EXPECT_NEAR((s.sensors[0].layers[0].max_azimuth - s.sensors[0].layers[0].min_azimuth) * 180 / M_PI, 110, 1e-9);
  EXPECT_NEAR((s.sensors[0].layers[3].max_azimuth - s.sensors[0].layers[3].min_azimuth) * 180 / M_PI, 85, 1e-9);
  EXPECT_DOUBLE_EQ(s.sensors[0].range_sigma, 0.1);
  EXPECT_EQ(s.objects.at(0).kind, "car");
  EXPECT_EQ(s.name, "t");
}

TEST(Scenario, SensorDefaultsAndFrequencyStep) {
  const LoadResult r = LoadScenarioString(std::string(kMinimal) + "sensor_defaults: {frequency_hz: 12.5, ground: false}\n", "f.yaml");
  ASSERT_TRUE(r.scenario) << AllErrors(r);
  for (const auto& s : r.scenario->sensors) {
    EXPECT_DOUBLE_EQ(s.frequency, 12.5);
    EXPECT_NEAR(s.angular_step * 180 / M_PI, 0.125, 1e-12);
    EXPECT_FALSE(s.ground);
  }
}

struct BadCase {
  const char* name;
  std::string yaml;
  std::string path;     // expected key path
  std::string message;  // expected substring
};

TEST(Scenario, EachBadInputClassGivesItsMessage) {
  const std::string obj = "objects:\n  - id: a\n    shape: car\n    motion: {start: {x: 10, speed: 1}}\n";
  const std::vector<BadCase> cases = {
      {"unknown key", "durration: 3\n", "durration", "unknown key 'durration'"},
      {"duplicate key", "duration: 3\nduration: 4\n", "duration", "duplicate key 'duration' (first defined at line 1)"},
      {"wrong type", "duration: [1, 2]\n", "duration", "expected a number"},
      {"not a number", "duration: fast\n", "duration", "expected a number (got 'fast')"},
      {"out of range", "duration: -1\n", "duration", "out of range"},
      {"nan", "duration: .nan\n", "duration", "must be a finite number"},
      {"inf", "physics_dt: .inf\n", "physics_dt", "must be a finite number"},
      {"polygon < 3", "objects:\n  - id: a\n    shape: {polygon: [[0, 0], [1, 0]]}\n    motion: {}\n",
       "objects[0].shape.polygon", "fewer than 3 vertices"},
      {"self-intersecting", "objects:\n  - id: a\n    shape: {polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]}\n    motion: {}\n",
       "objects[0].shape.polygon", "self-intersecting"},
      {"zero area", "objects:\n  - id: a\n    shape: {polygon: [[0, 0], [1, 0], [2, 0]]}\n    motion: {}\n",
       "objects[0].shape.polygon", "zero area"},
      {"unknown template", "objects:\n  - id: a\n    shape: tank\n    motion: {}\n", "objects[0].shape",
       "unknown shape template 'tank'"},
      {"missing key", "objects:\n  - id: a\n    motion: {}\n", "objects[0]", "missing required key 'shape'"},
      {"reserved id", "objects:\n  - id: ground\n    shape: car\n    motion: {}\n", "objects[0].id", "reserved"},
      {"duplicate id", obj + "  - id: a\n    shape: car\n    motion: {}\n", "objects[1].id", "duplicate object id 'a'"},
      {"negative speed", "ego:\n  motion:\n    start: {speed: 2}\n    segments: [{duration: 3, acceleration: -1}]\n",
       "ego.motion.segments[0]", "speed becomes negative"},
      {"frequency", "sensor_defaults: {frequency_hz: 30}\n", "sensor_defaults.frequency_hz", "12.5, 25 or 50"},
      {"height band", "objects:\n  - id: a\n    shape: {template: car, height: [1.5, 0.3]}\n    motion: {}\n",
       "objects[0].shape.height", "z_min < z_max"},
      {"waypoints", "objects:\n  - id: a\n    shape: car\n    motion: {waypoints: [{x: 0, y: 0, speed: 1}]}\n",
       "objects[0].motion.waypoints", "at least 2 waypoints"},
      {"syntax", "duration: [1, 2\nname: x\n", "", "YAML syntax error"},
      {"deep nesting", std::string(3000, '[') + std::string(3000, ']') + "\n", "", "nesting is too deep"},
      {"not a mapping", "- 1\n- 2\n", "", "expected a mapping"},
      {"empty", "", "", "empty"},
      // yaml-cpp decodes the escape "\_" to the lone byte 0xA0 (found by fuzz_scenario_loader).
      {"escape not UTF-8", "name: \"a\\_b\"\n", "name", "not valid UTF-8 once its escapes are decoded"},
      {"escaped NUL", "objects:\n  - id: \"a\\0\"\n    shape: car\n    motion: {}\n", "objects[0].id",
       "holds a NUL character"},
  };
  for (const BadCase& c : cases) {
    LoadResult r;
    ASSERT_NO_THROW(r = LoadScenarioString(c.yaml, "bad.yaml")) << c.name;
    EXPECT_FALSE(r.scenario) << c.name;
    bool found = false;
    for (const auto& e : r.errors) {
      if (e.key_path == c.path && e.message.find(c.message) != std::string::npos) found = true;
    }
    EXPECT_TRUE(found) << c.name << ": got\n" << AllErrors(r);
  }
}

TEST(Scenario, AllErrorsAreReportedWithLineAndColumn) {
  const std::string yaml =
      "name: x\n"
      "duration: -3\n"
      "bogus: 1\n"
      "objects:\n"
      "  - id: a\n"
      "    shape: {polygon: [[0, 0], [1, 0]]}\n"
      "    motion: {start: {x: 1, speed: .inf}}\n";
  const LoadResult r = LoadScenarioString(yaml, "multi.yaml");
  ASSERT_FALSE(r.scenario);
  const std::string all = AllErrors(r);
  EXPECT_THAT(all, HasSubstr("multi.yaml:2:11: duration: value -3 out of range"));
  EXPECT_THAT(all, HasSubstr("multi.yaml:3:1: bogus: unknown key 'bogus'"));
  EXPECT_THAT(all, HasSubstr("multi.yaml:6:22: objects[0].shape.polygon: polygon has fewer than 3 vertices"));
  EXPECT_THAT(all, HasSubstr("multi.yaml:7:35: objects[0].motion.start.speed: must be a finite number"));
  EXPECT_EQ(r.errors.size(), 4u) << all;
}

TEST(Scenario, MissingFileIsAnError) {
  const LoadResult r = LoadScenarioFile("/nonexistent/x.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_THAT(r.errors[0].ToString(), HasSubstr("cannot open"));
}

TEST(Scenario, PerturbationsAreDrawnFromTheSeedWithinTheirRanges) {
  const LoadResult r = LoadScenarioFile(SHAPETRACK_SOURCE_DIR "/scenarios/oncoming-trailer-truck.yaml");
  ASSERT_TRUE(r.scenario) << AllErrors(r);
  const ScenarioSpec& base = *r.scenario;
  ASSERT_FALSE(base.perturbations.Empty());
  const ScenarioSpec a = ApplyPerturbations(base, 11), b = ApplyPerturbations(base, 11), c = ApplyPerturbations(base, 12);
  EXPECT_EQ(ResolvedYaml(a), ResolvedYaml(b));
  EXPECT_NE(ResolvedYaml(a), ResolvedYaml(c));
  for (std::size_t i = 0; i < base.objects.size(); ++i) {
    const double k = a.objects[i].motion.start_speed / base.objects[i].motion.start_speed;
    EXPECT_GE(k, 0.85);
    EXPECT_LE(k, 1.15);
  }
  EXPECT_GE(a.sensors[0].range_sigma, 0.05);
  EXPECT_LE(a.sensors[0].range_sigma, 0.15);
  EXPECT_TRUE(a.perturbations.Empty());
  // A scenario without perturbations is returned unchanged.
  const LoadResult m = LoadScenarioString(kMinimal, "min.yaml");
  EXPECT_EQ(ResolvedYaml(ApplyPerturbations(*m.scenario, 5)), ResolvedYaml(*m.scenario));
}

}  // namespace
}  // namespace shapetrack::sim

namespace shapetrack::sim {
namespace {
TEST(Scenario, DocumentedExampleValidates) {
  std::ifstream in(SHAPETRACK_SOURCE_DIR "/docs/scenarios.md");
  ASSERT_TRUE(in);
  std::string line, yaml;
  bool inside = false, done = false;
  while (!done && std::getline(in, line)) {
    if (!inside && line == "```yaml") { inside = true; continue; }
    if (inside && line == "```") { done = true; continue; }
    if (inside) yaml += line + "\n";
  }
  ASSERT_TRUE(done);
  const LoadResult r = LoadScenarioString(yaml, "docs/scenarios.md");
  ASSERT_TRUE(r.scenario) << AllErrors(r);
  EXPECT_EQ(r.scenario->objects.size(), 5u);
  EXPECT_FALSE(r.scenario->perturbations.Empty());
}
}  // namespace
}  // namespace shapetrack::sim
