// The option registry: every field of the tracker's option structs, once (option_fields.h).
// A range written here must be what the struct's Validate() accepts for the field alone;
// tests/tracker/test_option_fields.cc checks every one just inside and just outside.
#include "shapetrack/tracker/core/option_fields.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "shapetrack/tracker/pipeline/pipeline.h"
#include "shapetrack/tracker/core/tracker_options.h"

namespace shapetrack::tracker {

using R = OptionRange;
constexpr bool kNoId = OptionVisitor::kNotIdentity;

// ---------------------------------------------------------------------------------------------
// The fields. Help texts: one line, unit first.

void GridTrackerOptions::VisitFields(OptionVisitor& v) {
  // vehicle_T_sensor is sensor geometry, not a tunable: it is left out of the registry.
  v.Int("num_particles", num_particles, R::Closed(1, 1000000), "particles per track (paper: 100)");
  v.Double("resample_threshold", resample_threshold, R::OpenClosed(0, 1),
           "resample when ESS < threshold * num_particles");
  v.Bool("shared_map", shared_map,
         "one map per track, updated at the weighted-mean pose (false: a map per particle, Eq. 22)");
  v.Double("cell_size", cell_size, R::Closed(0.005, 5), "m, grid cell edge (paper: 0.05 Scenario 1, 0.2 Scenario 2)");
  v.Double("max_grid_extent", max_grid_extent, R::OpenClosed(0, 1000),
           "m; hits farther than this from the anchor are dropped (at most 30000 cells)");
  v.Double("hit_probability", hit_probability, R::Open(0.5, 1),
           "inverse sensor model P(m|z) at the cell nearest a hit");
  v.Double("log_odds_min", log_odds_min, R::ClosedOpen(-30, 0), "lower clamp of the cell log-odds (Eq. 17)");
  v.Double("log_odds_max", log_odds_max, R::OpenClosed(0, 30),
           "upper clamp of the cell log-odds (Eq. 17); must leave P above offset/hull thresholds");
  v.Double("range_sigma", range_sigma, R::OpenClosed(0, 10), "m, 1-sigma range noise of the hit ellipse (Fig. 4)");
  v.Double("bearing_sigma", bearing_sigma, R::Closed(0, 0.5), "rad, 1-sigma bearing noise of the hit ellipse");
  v.Double("kernel_sigmas", kernel_sigmas, R::OpenClosed(0, 5), "Mahalanobis radius a hit covers");
  v.Double("insert_sigmas", insert_sigmas, R::Closed(0, 5),
           "Mahalanobis radius of the cells a hit adds evidence to (0: the hit's own cell)");
  v.Bool("per_scan_updates", per_scan_updates,
         "each cell at most one update per scan, a hit before a miss (false: per ray, Eq. 17)");
  v.Bool("free_space", free_space, "cells a ray crossed before its hit get negative evidence");
  v.Double("free_probability", free_probability, R::Open(0, 0.5), "inverse sensor model P(m|z) of a crossed cell");
  v.Double("free_margin", free_margin, R::Closed(0, 100), "m before the hit that get no free space");
  v.Double("free_length", free_length, R::Closed(0, 100), "m of ray before the margin that get free space");
  v.Enum("likelihood_map", likelihood_map,
         {{"occupancy", GridTrackerOptions::LikelihoodMap::kOccupancy},
          {"hits", GridTrackerOptions::LikelihoodMap::kHits},
          {"hit_counts", GridTrackerOptions::LikelihoodMap::kHitCounts}},
         "shared map: weigh O(z) on P(m) (occupancy, Eq. 21), on the hits alone, or on log hit counts");
  v.Double("alpha", alpha, R::Above(0), "alpha of p(z|X,S) = exp(alpha O(z)) (Eq. 19; paper 0.01..0.05)");
  v.Bool("normalize_likelihood", normalize_likelihood,
         "O(z) of Eq. 21 as the kernel-weighted mean occupancy in [0, 1] (alpha per point)");
  v.Int("max_likelihood_points", max_likelihood_points, R::Closed(0, 1000000),
        "a scan with more hits weighs as this many (0 = every hit counts fully)");
  v.Double("likelihood_cell", likelihood_cell, R::Closed(0, 100),
           "m; each hit weighs 1/n of the n hits in its square of this size (0 = each counts once)");
  v.Double("fov_extent_weight", fov_extent_weight, R::AtLeast(0),
           "nats per angular step a map reaches past the returns' real end opposite a FOV cut (0 = off)");
  v.Double("fov_border_margin", fov_border_margin, R::Closed(0, 1), "rad; returns this close to the FOV border are cut");
  v.Double("fov_extent_tolerance", fov_extent_tolerance, R::Closed(0, 1), "rad the map may reach past them for free");
  v.Double("fov_step", fov_step, R::OpenClosed(0, 1), "rad, the scanner's angular step (LD-MRS 0.25 deg)");
  v.Double("pass_length", pass_length, R::Closed(0, 10),
           "m of the ray before each hit weighed negatively (a beam model; 0 = off)");
  v.Double("pass_margin", pass_margin, R::Closed(0, 10), "m before the hit that this ray check leaves out");
  v.Double("pass_weight", pass_weight, R::Closed(0, 100), "total weight of those crossed cells");
  v.Int("offset_window", offset_window, R::Closed(1, 1000), "L, moving-average length of the offset (Eq. 24)");
  v.Double("offset_threshold", offset_threshold, R::Open(0.5, 1),
           "P(m) above which cells span the offset's bounding box (Sec. IV-B2)");
  v.Double("hull_threshold", hull_threshold, R::Open(0.5, 1),
           "P(m) above which cells form the hull and box (Sec. V safety margin)");
  v.Double("accel_sigma", accel_sigma, R::AtLeast(0), "m/s^2, white acceleration noise (CTRV)");
  v.Double("yaw_accel_sigma", yaw_accel_sigma, R::AtLeast(0), "rad/s^2, white yaw-acceleration noise (CTRV)");
  v.Double("jerk_sigma", jerk_sigma, R::AtLeast(0),
           "m/s^3; > 0 gives each particle an acceleration state random-walking with this jerk (0 = CTRV)");
  v.Double("lateral_jerk_sigma", lateral_jerk_sigma, R::AtLeast(0),
           "m/s^3; > 0 caps the yaw-acceleration noise at this / v (0 = constant)");
  v.Double("pivot_fraction", pivot_fraction, R::Closed(0, 1),
           "CTRV point this fraction of the length behind the box front (0 = cog, the paper)");
  v.Double("pivot_min_length", pivot_min_length, R::Closed(0, 100),
           "m; the length used for the pivot is at least this (partial views)");
  v.Double("pivot_long_width", pivot_long_width, R::Closed(0, 100),
           "m; objects at least this wide use pivot_long_length as that minimum (0 = off)");
  v.Double("pivot_long_length", pivot_long_length, R::Closed(0, 100), "m, the minimum length of wide objects");
  v.Double("init_position_sigma", init_position_sigma, R::AtLeast(0),
           "m, prior spread of the anchor around the mean point (Sec. V)");
  v.Double("init_yaw_sigma", init_yaw_sigma, R::AtLeast(0), "rad, prior spread of Psi around Psi0");
  v.Double("init_speed_sigma", init_speed_sigma, R::AtLeast(0), "m/s, prior spread of v around v0");
  v.Double("init_yaw_rate_sigma", init_yaw_rate_sigma, R::AtLeast(0), "rad/s, prior spread of omega around 0");
  v.Double("min_init_dt", min_init_dt, R::AtLeast(0), "s; a second scan closer in time repeats the first init step");
  v.Double("init_window", init_window, R::Closed(0, 10),
           "s; 0 = two-step initialization, > 0 = line fit over this window + delayed insertion");
  v.Double("init_min_speed", init_min_speed, R::AtLeast(0),
           "m/s; a slower fitted speed takes Psi0 from the points' rectangle (init_window > 0)");
  v.Double("shift_fraction", shift_fraction, R::Closed(0, 0.5),
           "shared_map: share of particles replaced by scan-matched shifted copies (0 = off)");
  v.Double("shift_max", shift_max, R::OpenClosed(0, 10), "m, largest shift the scan match tries");
  v.Double("shift_gain", shift_gain, R::AtLeast(0), "log-likelihood gain of the best shift that triggers the copies");
  v.Double("course_window", course_window, R::Closed(0, 10),
           "s; the mean points' course over this window decides a slow object's heading (0 = off)");
  v.Double("max_gap", max_gap, R::Above(0), "s; a longer Predict restarts the two-step initialization");
  v.Double("time_tolerance", time_tolerance, R::AtLeast(0),
           "s; a Predict this much into the past keeps the state, more throws");
  v.Int("num_threads", num_threads, R::Closed(0, 256),
        "threads for the particles, 0 = all cores (same results for any value)", kNoId);
  v.Bool("share_maps", share_maps, "copy-on-write map tiles; false = deep copies (same results)", kNoId);
}

void KalmanOptions::VisitFields(OptionVisitor& v) {
  v.Double("measurement_sigma", measurement_sigma, R::Above(0), "m, 1-sigma noise of the mean point per axis");
  v.Double("accel_sigma", accel_sigma, R::Above(0), "m/s^2, white acceleration noise (kf and ekf)");
  v.Double("yaw_accel_sigma", yaw_accel_sigma, R::Above(0), "rad/s^2, white yaw-acceleration noise (ekf)");
  v.Double("init_speed_sigma", init_speed_sigma, R::Above(0), "m/s, initial 1-sigma of the speed (per axis for kf)");
  v.Double("init_yaw_sigma", init_yaw_sigma, R::Above(0), "rad, initial 1-sigma of the yaw (ekf)");
  v.Double("init_yaw_rate_sigma", init_yaw_rate_sigma, R::Above(0), "rad/s, initial 1-sigma of the yaw rate (ekf)");
  v.Double("min_init_dt", min_init_dt, R::AtLeast(0), "s; a second scan closer in time repeats the first init step");
  v.Double("max_gap", max_gap, R::Above(0), "s; a longer Predict restarts the two-step initialization");
  v.Double("time_tolerance", time_tolerance, R::AtLeast(0),
           "s; a Predict this much into the past keeps the state, more throws");
}

void BoxTrackerOptions::VisitFields(OptionVisitor& v) {
  // sensor_origins is sensor geometry, not a tunable: it is left out of the registry.
  v.Double("fit_angle_step", fit_angle_step, R::OpenClosed(0, kPi / 4.0),
           "rad, heading search step of the L-shape fit, at most pi/4");
  v.Double("closeness_d0", closeness_d0, R::Above(0), "m, d0 of the closeness criterion (Zhang et al. 2017)");
  v.Double("min_extent", min_extent, R::Above(0), "m, box sides are at least this long");
  v.Double("center_sigma", center_sigma, R::Above(0), "m, 1-sigma of the measured box center per axis");
  v.Double("yaw_sigma", yaw_sigma, R::Above(0), "rad, 1-sigma of the measured box heading");
  v.Double("accel_sigma", accel_sigma, R::Above(0), "m/s^2, white acceleration noise (CTRV EKF)");
  v.Double("yaw_accel_sigma", yaw_accel_sigma, R::Above(0), "rad/s^2, white yaw-acceleration noise");
  v.Double("init_speed_sigma", init_speed_sigma, R::Above(0), "m/s, 1-sigma of v0 after the second step");
  v.Double("init_yaw_sigma", init_yaw_sigma, R::Above(0), "rad, 1-sigma of Psi0");
  v.Double("init_yaw_rate_sigma", init_yaw_rate_sigma, R::Above(0), "rad/s, 1-sigma of omega0");
  v.Double("min_init_dt", min_init_dt, R::Above(0), "s; a second scan closer in time repeats the first init step");
  v.Double("init_baseline", init_baseline, R::AtLeast(0), "s; the second init step waits this long after the first");
  v.Double("min_init_speed", min_init_speed, R::AtLeast(0), "m/s; below, Psi0 is the box's long axis");
  v.Double("init_axis_tolerance", init_axis_tolerance, R::Closed(0, kPi / 4.0),
           "rad; Psi0 snaps to the fitted box axis nearest the course only this close");
  v.Double("min_heading_extent", min_heading_extent, R::AtLeast(0),
           "m; smaller boxes (pedestrians) give no heading measurement");
  v.Double("yaw_gate", yaw_gate, R::AboveOrInf(0), "gate of the box heading measurement, innovation sigmas (inf: none)");
  v.Double("reseat_speed", reseat_speed, R::AboveOrInf(0),
           "m/s; a course this fast and far off the heading re-seats it on the nearest box axis (inf: never)");
  v.Double("reseat_margin", reseat_margin, R::ClosedOpen(0, kPi / 4.0), "rad beyond pi/4 for the re-seat");
  v.Double("max_gap", max_gap, R::Above(0), "s; a longer Predict restarts the two-step initialization");
  v.Double("time_tolerance", time_tolerance, R::AtLeast(0),
           "s; a Predict this much into the past keeps the state, more throws");
  v.Double("flip_speed", flip_speed, R::AtLeast(0), "m/s; an estimated speed below -this flips the heading by pi");
  v.Double("extent_grow", extent_grow, R::OpenClosed(0, 1), "weight of a larger measured extent");
  v.Double("extent_shrink", extent_shrink, R::Closed(0, 1), "weight of a smaller measured extent");
  v.Bool("anchor_corner", anchor_corner, "anchor the measured center at the box edges (false: fitted center)");
  v.Double("anchor_rate_tolerance", anchor_rate_tolerance, R::AtLeast(0),
           "m/s; an anchored edge moving this fast on the object is a cut (FOV, occluder)");
  v.Double("edge_rate_smoothing", edge_rate_smoothing, R::OpenClosed(0, 1),
           "weight of the latest edge rate (exponential mean)");
  v.Double("far_edge_view", far_edge_view, R::Closed(0, 1),
           "a smaller view shrinks an extent only if its far edge is seen over this share");
  v.Double("anchor_tolerance", anchor_tolerance, R::AtLeast(0),
           "m; centers this close let the anchor return to the edge facing the scanner");
}

void TrackerOptions::VisitFields(OptionVisitor& v) {
  v.Group("grid", grid);
  v.Group("kalman", kalman);
  v.Group("box", box);
}

void GroundOptions::VisitFields(OptionVisitor& v) {
  v.Bool("enabled", enabled, "drop returns that the mount geometry puts below max_height");
  v.Double("max_height", max_height, R::Any(), "m; returns computed below this height are ground");
}

void DbscanOptions::VisitFields(OptionVisitor& v) {
  v.Double("radial_eps", radial_eps, R::Above(0), "m, radial semi-axis of the neighbourhood at range 0");
  v.Double("radial_eps_per_m", radial_eps_per_m, R::AtLeast(0), "m per m of range added to the radial semi-axis");
  v.Double("tangential_eps", tangential_eps, R::Above(0), "m, minimum tangential semi-axis");
  v.Double("tangential_eps_rad", tangential_eps_rad, R::AtLeast(0), "rad; tangential semi-axis >= range * this");
  v.Int("min_points", min_points, R::AtLeast(1), "neighbours (the point included) that make a core point");
}

void SegmentationOptions::VisitFields(OptionVisitor& v) {
  v.Group("ground", ground);
  v.Group("dbscan", dbscan);
  v.Int("min_segment_points", min_segment_points, R::AtLeast(1), "smaller clusters are dropped as clutter");
}

void GatingOptions::VisitFields(OptionVisitor& v) {
  v.Double("base_distance", base_distance, R::Above(0), "m, gate of a well-known track (point-to-shape distance)");
  v.Double("sigma_factor", sigma_factor, R::AtLeast(0), "gate += this * sqrt(largest position variance)");
  v.Double("max_distance", max_distance, R::Above(0), "m, upper bound of every gate (>= base_distance)");
  v.Double("tentative_max_speed", tentative_max_speed, R::AtLeast(0),
           "m/s over ground an uninitialized track may move");
  v.Double("coast_gate_rate", coast_gate_rate, R::AtLeast(0), "m/s the gate grows per second without points");
  v.Double("min_inlier_fraction", min_inlier_fraction, R::Closed(0, 1),
           "share of a segment's points inside the gate, to be gated");
  v.Bool("split_segments", split_segments, "split a segment shared by several initialized tracks");
  v.Double("split_min_fraction", split_min_fraction, R::Closed(0, 1),
           "share of the segment's (or the track's last hit's) points that touches a segment");
  v.Int("split_min_points", split_min_points, R::AtLeast(1), "points in the gate that touch a segment");
  v.Int("max_shape_points", max_shape_points, R::AtLeast(1), "shape points per track and hit (thinned)");
  v.Double("shape_memory_time", shape_memory_time, R::AtLeast(0),
           "s; the predicted shape is made of the hits of this last stretch of time");
}

void TrackManagementOptions::VisitFields(OptionVisitor& v) {
  v.Int("min_birth_points", min_birth_points, R::AtLeast(1), "segments with fewer points start no track");
  v.Double("birth_merge_distance", birth_merge_distance, R::AtLeast(0),
           "m; new segments closer than this start one track (0 = off)");
  v.Int("confirm_hits", confirm_hits, R::AtLeast(1), "confirmed after this many sweeps with points ...");
  v.Int("confirm_window", confirm_window, R::AtLeast(1), "... within its first this many sweeps (>= confirm_hits)");
  v.Int("tentative_max_misses", tentative_max_misses, R::AtLeast(1), "consecutive misses that delete a tentative track");
  v.Int("max_init_sweeps", max_init_sweeps, R::AtLeast(0),
        "sweeps more a tentative track with enough hits may wait for its tracker's initialization");
  v.Double("max_coast_time", max_coast_time, R::Above(0), "s without points that delete a confirmed track");
  v.Double("fov_margin", fov_margin, R::AtLeast(0), "rad a missed track's reference must be inside some FOV");
  v.Double("range_margin", range_margin, R::AtLeast(0), "m beyond max_range that still counts as inside");
  v.Double("duplicate_distance", duplicate_distance, R::AtLeast(0),
           "m; a younger track this close to an older one's reference is a duplicate");
}

void MotionClassOptions::VisitFields(OptionVisitor& v) {
  v.Double("moving_speed", moving_speed, R::AtLeast(0), "m/s over ground to become moving ...");
  v.Double("min_displacement", min_displacement, R::AtLeast(0), "m ... having moved this far since birth ...");
  v.Int("min_moving_updates", min_moving_updates, R::AtLeast(1), "... for this many consecutive updates");
  v.Double("static_speed", static_speed, R::AtLeast(0), "m/s; a moving track below this ... (<= moving_speed)");
  v.Int("min_static_updates", min_static_updates, R::AtLeast(1), "... for this many updates becomes static");
  v.Double("max_moving_extent", max_moving_extent, R::Above(0), "m; longer segments (walls, kerbs) never move");
  v.Double("line_max_width", line_max_width, R::AtLeast(0), "m; aperture rule: thinner segments are line-like ...");
  v.Double("line_min_length", line_min_length, R::AtLeast(0), "m ... when longer than this");
  v.Int("min_beams", min_beams, R::AtLeast(1), "updates with fewer distinct beams carry no motion evidence");
  v.Double("motion_window", motion_window, R::Above(0), "s; window of the centroid and registration tests");
  v.Int("registration_points", registration_points, R::AtLeast(1), "points of the registration test (thinned)");
  v.Double("registration_clip", registration_clip, R::Above(0), "m, clip of the mean nearest distance");
  v.Double("registration_static_distance", registration_static_distance, R::AtLeast(0),
           "m; points that fit their past places this well are no motion evidence");
  v.Double("registration_ratio", registration_ratio, R::OpenClosed(0, 1),
           "moving the past points must fit better by this factor");
}

void PipelineOptions::VisitFields(OptionVisitor& v) {
  v.Group("segmentation", segmentation);
  v.Group("gating", gating);
  v.Group("management", management);
  v.Group("motion", motion);
}

// ---------------------------------------------------------------------------------------------
// Presets: settings applied on top of the struct defaults, in order, through SetOption.

namespace {

using Setting = std::pair<std::string, std::string>;

// The paper's literal choices (Schuetz et al. 2013), for every option the paper fixes. Add a
// line here when a new option has a paper value (e.g. new evidence models switched off).
const std::vector<Setting>& PaperSettings() {
  static const std::vector<Setting> s = {
      {"grid.num_particles", "100"},  // Sec. VI-A: "For this scenario 100 particles are used."
      {"grid.cell_size", "0.2"},      // Sec. VI-B, Fig. 7: 0.2 m cells (Scenario 1 uses 0.05 m)
      {"grid.alpha", "0.03"},         // Eq. 19: "we use 0.01 < alpha < 0.05"
      {"grid.offset_window", "10"},   // Eq. 24: L (the paper gives no value; 10 is ours)
      {"grid.shared_map", "false"},   // Eq. 22: each particle carries its own map
      {"grid.init_window", "0"},      // Sec. V: the two-step initialization
      {"grid.free_space", "false"},   // Sec. IV-C: no free space along the rays
      {"grid.insert_sigmas", "2"},    // Fig. 4: one ellipse inserts and weighs (= kernel_sigmas)
      {"grid.per_scan_updates", "false"},  // Eq. 17 per measurement
      {"grid.normalize_likelihood", "false"},  // Eq. 21 with P(m|z) as the weights
      {"grid.max_likelihood_points", "0"},     // Eq. 18: every point independent
      {"grid.pass_length", "0"},      // Eq. 21: the hit's ellipse only
      {"grid.fov_extent_weight", "0"},  // Sec. VI-B: the FOV borders are not modeled
      {"grid.likelihood_cell", "0"},  // Eq. 18: every point once
      {"grid.likelihood_map", "occupancy"},  // Eq. 21: P(m) of the map
      {"grid.pivot_fraction", "0"},   // Sec. IV-A: CTRV at the centre of gravity
      {"grid.pivot_long_width", "0"},
      {"grid.course_window", "0"},    // Sec. V: the particle weights alone
      {"grid.shift_fraction", "0"},   // Sec. IV-D: samples from the motion model only
      {"grid.lateral_jerk_sigma", "0"},
      {"grid.jerk_sigma", "0"},       // Sec. IV-A: CTRV, no acceleration state
      // The paper gives no value for these; the preset keeps the values the first wave used
      // with the paper's model (a03751a), so `paper` is the model the issue measured.
      {"grid.hit_probability", "0.9"},   // Eq. 17: P(m|z) at the cell of a hit
      {"grid.log_odds_min", "-4"},
      {"grid.log_odds_max", "4"},
      {"grid.bearing_sigma", "0.0022"},  // Fig. 4: the ellipse's bearing axis (0.125 deg)
      {"grid.accel_sigma", "1"},         // Sec. IV-A: CTRV process noise
      {"grid.yaw_accel_sigma", "1"},
      {"grid.free_probability", "0.4"},  // unused without free space
      {"grid.free_margin", "0.3"},
      {"grid.free_length", "2"},
  };
  return s;
}

}  // namespace

std::vector<std::string> PresetNames() { return {"default", "paper"}; }

std::vector<std::pair<std::string, std::string>> PresetSettings(const std::string& name) {
  if (name == "default") return {};
  if (name == "paper") return PaperSettings();
  throw std::invalid_argument("unknown preset '" + name + "'");
}

std::string ApplyPreset(TrackerOptions& tracker, PipelineOptions& pipeline, const std::string& name) {
  const std::vector<std::string> names = PresetNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return "preset: unknown preset '" + name + "' (known: " + list + ")";
  }
  TrackerOptions t;
  PipelineOptions p;
  for (const auto& [key, value] : PresetSettings(name))
    if (std::string e = SetOption(t, p, key, value); !e.empty()) return "preset " + name + ": " + e;
  tracker = t;
  pipeline = p;
  return "";
}

// ---------------------------------------------------------------------------------------------
// Listing, parsing, setting.

const char* OptionTypeName(OptionType type) {
  switch (type) {
    case OptionType::kDouble: return "double";
    case OptionType::kInt: return "int";
    case OptionType::kBool: return "bool";
    case OptionType::kEnum: return "enum";
  }
  return "?";
}

namespace {

std::string Shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string BoundText(double v) {
  if (std::abs(v - kPi / 4.0) < 1e-15) return "pi/4";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool IsNonFiniteText(const std::string& text) {
  std::string s = Lower(text);
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s = s.substr(1);
  return s == "nan" || s == ".nan" || s == "inf" || s == ".inf" || s == "infinity";
}

// Parses the whole text as a number; false (and *error) if it is not one.
bool ParseDouble(const std::string& text, double* out, std::string* error) {
  const std::string t = Trim(text);
  if (IsNonFiniteText(t)) {
    *error = "must be a finite number (got '" + text + "')";
    return false;
  }
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (b != e && *b == '+') ++b;
  double v = 0.0;
  const auto r = std::from_chars(b, e, v);
  if (t.empty() || r.ec == std::errc::invalid_argument || r.ptr != e) {
    *error = "expected a number (got '" + text + "')";
    return false;
  }
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(v)) {
    *error = "must be a finite number (got '" + text + "')";
    return false;
  }
  *out = v;
  return true;
}

bool ParseInt(const std::string& text, long long* out, std::string* error) {
  const std::string t = Trim(text);
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (b != e && *b == '+') ++b;
  long long v = 0;
  const auto r = std::from_chars(b, e, v);
  if (t.empty() || r.ec == std::errc::invalid_argument || r.ptr != e) {
    *error = "expected an integer (got '" + text + "')";
    return false;
  }
  if (r.ec == std::errc::result_out_of_range || v < std::numeric_limits<int>::min() ||
      v > std::numeric_limits<int>::max()) {
    *error = "integer out of range (got '" + text + "')";
    return false;
  }
  *out = v;
  return true;
}

bool ParseBool(const std::string& text, bool* out, std::string* error) {
  const std::string t = Lower(Trim(text));
  if (t == "true" || t == "yes" || t == "on" || t == "1") {
    *out = true;
    return true;
  }
  if (t == "false" || t == "no" || t == "off" || t == "0") {
    *out = false;
    return true;
  }
  *error = "expected true or false (got '" + text + "')";
  return false;
}

std::string RangeMessage(double v, const OptionRange& r, bool integer) {
  return "value " + Shortest(v) + " out of range: must be " + (integer ? "an integer " : "") + r.ToString();
}

// Walks the tree keeping the key path of the current group.
class PathVisitor : public OptionVisitor {
 public:
  void BeginGroup(const char* key) override { stack_.push_back(Path(key)); }
  void EndGroup() override { stack_.pop_back(); }

 protected:
  std::string Path(const char* key) const { return stack_.empty() ? key : stack_.back() + "." + key; }

 private:
  std::vector<std::string> stack_;
};

class ListVisitor : public PathVisitor {
 public:
  std::vector<OptionField> fields;
  void OnDouble(const OptionSpec& s, double& v) override {
    OptionField f = Base(s);
    f.value = Shortest(v);
    f.number = v;
    fields.push_back(std::move(f));
  }
  void OnInt(const OptionSpec& s, int& v) override {
    OptionField f = Base(s);
    f.value = std::to_string(v);
    f.number = v;
    fields.push_back(std::move(f));
  }
  void OnBool(const OptionSpec& s, bool& v) override {
    OptionField f = Base(s);
    f.value = v ? "true" : "false";
    f.boolean = v;
    fields.push_back(std::move(f));
  }
  void OnEnum(const OptionSpec& s, std::size_t& index) override {
    OptionField f = Base(s);
    f.value = index < s.choices.size() ? s.choices[index] : "?";
    fields.push_back(std::move(f));
  }

 private:
  OptionField Base(const OptionSpec& s) const {
    OptionField f;
    f.key = Path(s.key);
    f.type = s.type;
    f.range = s.range;
    f.choices = s.choices;
    f.help = s.help;
    f.identity = s.identity;
    return f;
  }
};

class SetVisitor : public PathVisitor {
 public:
  SetVisitor(std::string key, std::string text) : key_(std::move(key)), text_(std::move(text)) {}
  bool found = false;
  std::string error;

  void OnDouble(const OptionSpec& s, double& v) override {
    if (!Match(s)) return;
    double x = 0.0;
    if (s.range.inf_ok && (Trim(text_) == "inf" || Trim(text_) == ".inf")) {
      v = std::numeric_limits<double>::infinity();
      return;
    }
    if (!ParseDouble(text_, &x, &error)) return;
    if (!s.range.Contains(x)) {
      error = RangeMessage(x, s.range, false);
      return;
    }
    v = x;
  }
  void OnInt(const OptionSpec& s, int& v) override {
    if (!Match(s)) return;
    long long x = 0;
    if (!ParseInt(text_, &x, &error)) return;
    if (!s.range.Contains(static_cast<double>(x))) {
      error = RangeMessage(static_cast<double>(x), s.range, true);
      return;
    }
    v = static_cast<int>(x);
  }
  void OnBool(const OptionSpec& s, bool& v) override {
    if (!Match(s)) return;
    bool x = false;
    if (ParseBool(text_, &x, &error)) v = x;
  }
  void OnEnum(const OptionSpec& s, std::size_t& index) override {
    if (!Match(s)) return;
    const std::string t = Trim(text_);
    for (std::size_t i = 0; i < s.choices.size(); ++i)
      if (s.choices[i] == t) {
        index = i;
        return;
      }
    std::string list;
    for (const std::string& c : s.choices) list += (list.empty() ? "" : ", ") + c;
    error = "expected one of " + list + " (got '" + text_ + "')";
  }

 private:
  bool Match(const OptionSpec& s) {
    if (found || Path(s.key) != key_) return false;
    found = true;
    return true;
  }
  std::string key_, text_;
};

// Optimal string alignment distance (Levenshtein with adjacent transpositions).
std::size_t EditDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string LastSegment(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

}  // namespace

bool OptionRange::Contains(double v) const {
  if (inf_ok && v == std::numeric_limits<double>::infinity()) return true;
  if (!std::isfinite(v)) return false;
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string OptionRange::ToString() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "a finite number";
  if (!has_hi) return std::string(lo_open ? "> " : ">= ") + BoundText(lo) + (inf_ok ? " or inf" : "");
  if (!has_lo) return std::string(hi_open ? "< " : "<= ") + BoundText(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + BoundText(lo) + ", " + BoundText(hi) + (hi_open ? ")" : "]");
}

OptionRoot HarnessOptionRoot(TrackerOptions& tracker, PipelineOptions& pipeline) {
  return [&tracker, &pipeline](OptionVisitor& v) {
    tracker.VisitFields(v);
    v.Group("pipeline", pipeline);
  };
}

std::vector<OptionField> ListOptionFields(const OptionRoot& root) {
  ListVisitor v;
  root(v);
  return std::move(v.fields);
}

std::vector<OptionField> ListOptionFields(const TrackerOptions& tracker, const PipelineOptions& pipeline) {
  TrackerOptions t = tracker;  // the visitor interface takes fields by reference; list copies
  PipelineOptions p = pipeline;
  return ListOptionFields(HarnessOptionRoot(t, p));
}

std::vector<std::string> ClosestOptionKeys(const OptionRoot& root, const std::string& key_path, std::size_t max) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const OptionField& f : ListOptionFields(root)) {
    // A bare field name ("alpha") matches its full path ("grid.alpha") closely too.
    const std::size_t d = std::min(EditDistance(key_path, f.key),
                                   EditDistance(LastSegment(key_path), LastSegment(f.key)) + 1);
    scored.emplace_back(d, f.key);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scored.size() && i < max; ++i) out.push_back(scored[i].second);
  return out;
}

std::string SetOption(const OptionRoot& root, const std::string& key_path, const std::string& value_text) {
  // The visitor writes the field only when the text parsed and is in range, so a failure
  // leaves the tree unchanged.
  SetVisitor set(key_path, value_text);
  root(set);
  if (set.found) return set.error.empty() ? "" : key_path + ": " + set.error;
  const std::string shown = key_path.empty() ? std::string("(empty key)") : key_path;
  for (const OptionField& f : ListOptionFields(root))
    if (!key_path.empty() && f.key.rfind(key_path + ".", 0) == 0)
      return shown + ": is a group of options, not an option (e.g. " + f.key + ")";
  std::string list;
  for (const std::string& k : ClosestOptionKeys(root, key_path)) list += (list.empty() ? "" : ", ") + k;
  return shown + ": unknown option (closest: " + list + "; docs/tracker.md lists every key)";
}

std::string SetOption(TrackerOptions& tracker, PipelineOptions& pipeline, const std::string& key_path,
                      const std::string& value_text) {
  return SetOption(HarnessOptionRoot(tracker, pipeline), key_path, value_text);
}

}  // namespace shapetrack::tracker
