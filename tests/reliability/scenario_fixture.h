// A short scenario for the CLI reliability tests: one oncoming car, perturbations so that
// Monte-Carlo runs differ, few seconds so a batch takes seconds, not minutes.
#pragma once

#include <string>

namespace shapetrack::reliability {

inline std::string ShortScenarioYaml(double duration) {
  return "name: reliability-short\n"
         "duration: " + std::to_string(duration) + "\n"
         "ego:\n  motion:\n    start: {x: 0, y: 0, yaw_deg: 0, speed: 5}\n"
         "objects:\n"
         "  - id: oncoming\n    shape: car\n"
         "    motion:\n      start: {x: 30, y: 3.5, yaw_deg: 180, speed: 8}\n"
         "      segments:\n        - {duration: 1, yaw_rate_deg: 3}\n"
         "  - id: crossing\n    shape: pedestrian\n"
         "    motion:\n      start: {x: 15, y: -6, yaw_deg: 90, speed: 1.4}\n"
         "perturbations:\n  speed_scale: [0.8, 1.2]\n  lateral_offset: [-0.5, 0.5]\n";
}

}  // namespace shapetrack::reliability
