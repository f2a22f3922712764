// Scenario variants by key path (sim::OverrideScenarioText, what `mc --sweep` applies).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim {
namespace {

const char* kOverrideBase = R"(name: base
duration: 4
objects:
  - id: lead
    shape: car
    motion:
      start: {x: 30, y: 0, yaw_deg: 180, speed: 7}
      segments:
        - {duration: 2}
        - {duration: 2, yaw_rate_deg: -30}
  - id: other
    shape: van
    motion: {start: {x: 50, y: 4, speed: 3}}
)";

ScenarioSpec LoadOverridden(const std::vector<ScenarioOverride>& o) {
  const OverrideResult r = OverrideScenarioText(kOverrideBase, o);
  EXPECT_EQ(r.error, "");
  const LoadResult loaded = LoadScenarioString(r.yaml, "variant");
  EXPECT_TRUE(loaded.errors.empty()) << (loaded.errors.empty() ? "" : loaded.errors[0].ToString());
  return loaded.scenario.value_or(ScenarioSpec{});
}

TEST(ScenarioOverride, SetsByIndexAndByIdAndKeepsTheRest) {
  const ScenarioSpec s = LoadOverridden({{"objects[0].motion.start.speed", "11"},
                                         {"objects[other].motion.start.y", "-2.5"},
                                         {"objects[lead].motion.segments[1].yaw_rate_deg", "-10"}});
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.name, "base");
  EXPECT_DOUBLE_EQ(s.duration, 4.0);
  EXPECT_DOUBLE_EQ(s.objects[0].motion.start_speed, 11.0);
  EXPECT_DOUBLE_EQ(s.objects[1].motion.start.y, -2.5);
  EXPECT_DOUBLE_EQ(s.objects[1].motion.start.x, 50.0);
  ASSERT_EQ(s.objects[0].motion.segments.size(), 2u);
  EXPECT_NEAR(s.objects[0].motion.segments[1].yaw_rate, -10.0 * M_PI / 180.0, 1e-12);
}

TEST(ScenarioOverride, CreatesMissingMapsSoDerivedKeysFollow) {
  // No sensor is written in the file: sensor_defaults is created, and the angular step follows
  // the new frequency as it would in a file (12.5 Hz: 0.125 deg).
  const ScenarioSpec s = LoadOverridden({{"sensor_defaults.frequency_hz", "12.5"}});
  ASSERT_FALSE(s.sensors.empty());
  for (const SensorSpec& x : s.sensors) {
    EXPECT_DOUBLE_EQ(x.frequency, 12.5);
    EXPECT_NEAR(x.angular_step, 0.125 * M_PI / 180.0, 1e-12);
  }
  const ScenarioSpec all = LoadOverridden({{"objects[*].motion.start.speed", "4"}});
  for (const ObjectSpec& o : all.objects) EXPECT_DOUBLE_EQ(o.motion.start_speed, 4.0);
}

TEST(ScenarioOverride, RefusesWhatItCannotFindWithTheKeyPath) {
  auto error = [](const std::string& key, const std::string& value = "1") {
    return OverrideScenarioText(kOverrideBase, {{key, value}}).error;
  };
  EXPECT_EQ(error("objects[5].motion.start.speed"), "objects[5].motion.start.speed: objects has 2 items, so no [5]");
  EXPECT_EQ(error("objects[bus].motion.start.speed"),
            "objects[bus].motion.start.speed: objects has no item with id 'bus' (ids: lead, other)");
  EXPECT_EQ(error("statics[0].pose.x"), "statics[0].pose.x: statics is not in the scenario file, so it has no items");
  EXPECT_EQ(error("duration.x"), "duration.x: duration is not a map");
  EXPECT_EQ(error("objects[0]"), "objects[0]: a list item cannot be replaced whole; name a key inside it (objects[0].KEY)");
  EXPECT_NE(error("objects[0..motion").find("not a key path"), std::string::npos);
  EXPECT_NE(error("objects[0].motion.start.speed", "[1, ").find("is not YAML"), std::string::npos);
  // A key the loader does not know is created here and refused there, with its key path.
  const OverrideResult r = OverrideScenarioText(kOverrideBase, {{"objects[0].motion.start.sped", "3"}});
  ASSERT_EQ(r.error, "");
  const LoadResult loaded = LoadScenarioString(r.yaml, "variant");
  ASSERT_FALSE(loaded.errors.empty());
  EXPECT_EQ(loaded.errors[0].key_path, "objects[0].motion.start.sped");
}

}  // namespace
}  // namespace shapetrack::sim
