// Track life-cycle rules of the TrackManager on hand-made segments.
#include <gtest/gtest.h>

#include <cmath>

#include "shapetrack/tracker/assembly/factory.h"
#include "shapetrack/tracker/pipeline/track_manager.h"
#include "synthetic.h"

namespace shapetrack::tracker {
namespace {

TrackerFactory Kf() {
  return [](int id, uint64_t seed) { return MakeObjectTracker("kf", TrackerOptions{}, seed, id); };
}

// A short line of points (a face of an object) at x, from y0 to y1, and its segment.
void AddFace(double x, double y0, double y1, double t, std::vector<ScanPoint>& pts, std::vector<Segment>& segs) {
  Segment s;
  for (double y = y0; y <= y1 + 1e-9; y += 0.1) {
    ScanPoint p;
    p.time = t;
    p.p_vehicle = Vec2(x, y);
    p.range = p.p_vehicle.norm();
    p.azimuth = std::atan2(y, x);
    s.indices.push_back(static_cast<int>(pts.size()));
    pts.push_back(p);
  }
  segs.push_back(s);
}

TEST(TrackManager, PiecesBornTogetherAreOneTrackUnlessFarApart) {
  TrackManager m(Kf(), GatingOptions{}, TrackManagementOptions{}, MotionClassOptions{}, {}, 1);
  std::vector<ScanPoint> pts;
  std::vector<Segment> segs;
  AddFace(30.0, -1.0, 0.0, 0.0, pts, segs);   // two pieces 1.5 m apart: one object
  AddFace(30.0, 1.5, 2.5, 0.0, pts, segs);
  AddFace(30.0, 8.0, 9.0, 0.0, pts, segs);    // 5.5 m further: another object
  const auto tracks = m.Step(pts, segs, 0.0, EgoMotion{0.0, 0.04, 0.0, 0.0});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].point_indices.size(), segs[0].indices.size() + segs[1].indices.size());
  EXPECT_EQ(tracks[1].point_indices, segs[2].indices);
  EXPECT_EQ(m.num_ids(), 2);
}

TEST(TrackManager, ConfirmationCoastingAndDeletion) {
  TrackManagementOptions mg;
  TrackManager m(Kf(), GatingOptions{}, mg, MotionClassOptions{}, testing::FrontScanners(), 1);
  const double dt = 0.04;
  int id = -1;
  for (int k = 0; k < 10; ++k) {  // a static object seen for 10 sweeps
    std::vector<ScanPoint> pts;
    std::vector<Segment> segs;
    AddFace(20.0, -1.0, 1.0, k * dt, pts, segs);
    const auto tracks = m.Step(pts, segs, k * dt, EgoMotion{k * dt - dt, k * dt, 0.0, 0.0});
    ASSERT_EQ(tracks.size(), 1u);
    id = tracks[0].id;
    EXPECT_EQ(tracks[0].confirmed, k >= mg.confirm_hits - 1) << "sweep " << k;
    EXPECT_FALSE(tracks[0].moving);
  }
  // Then nothing: it coasts for max_coast_time, then it is gone; the id is never reused.
  int k = 10;
  for (; k < 200; ++k) {
    const auto tracks = m.Step({}, {}, k * dt, EgoMotion{k * dt - dt, k * dt, 0.0, 0.0});
    if (tracks.empty()) break;
    EXPECT_FALSE(tracks[0].updated);
  }
  EXPECT_NEAR((k - 9) * dt, mg.max_coast_time, 2 * dt);
  std::vector<ScanPoint> pts;
  std::vector<Segment> segs;
  AddFace(20.0, -1.0, 1.0, k * dt, pts, segs);
  const auto tracks = m.Step(pts, segs, k * dt, EgoMotion{k * dt - dt, k * dt, 0.0, 0.0});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_GT(tracks[0].id, id);
}

TEST(TrackManager, MissedTrackAtTheFovEdgeIsDeleted) {
  TrackManager m(Kf(), GatingOptions{}, TrackManagementOptions{}, MotionClassOptions{},
                 testing::FrontScanners(), 1);
  const double dt = 0.04;
  // An object right at the edge of the field of view (about 62 deg left of the front scanners).
  for (int k = 0; k < 5; ++k) {
    std::vector<ScanPoint> pts;
    std::vector<Segment> segs;
    AddFace(9.0, 10.0, 11.0, k * dt, pts, segs);
    ASSERT_EQ(m.Step(pts, segs, k * dt, EgoMotion{k * dt - dt, k * dt, 0.0, 0.0}).size(), 1u);
  }
  EXPECT_TRUE(m.Step({}, {}, 5 * dt, EgoMotion{4 * dt, 5 * dt, 0.0, 0.0}).empty());
}

// A spinning 360-degree sensor has no FOV edge: a missed track right behind it, on the seam at
// +-pi where its sweep starts and ends, coasts instead of being deleted as if it had left.
TEST(TrackManager, MissedTrackOnTheSeamOfA360DegreeSensorCoasts) {
  SensorInfo spin;
  spin.min_azimuth = -kPi;
  spin.max_azimuth = kPi;
  EXPECT_TRUE(spin.FullCircle());
  EXPECT_FALSE(testing::FrontScanners().front().FullCircle());
  TrackManager m(Kf(), GatingOptions{}, TrackManagementOptions{}, MotionClassOptions{}, {spin}, 1);
  const double dt = 0.1;
  for (int k = 0; k < 5; ++k) {  // an object 20 m behind the sensor, across the seam
    std::vector<ScanPoint> pts;
    std::vector<Segment> segs;
    AddFace(-20.0, -1.0, 1.0, k * dt, pts, segs);
    ASSERT_EQ(m.Step(pts, segs, k * dt, EgoMotion{k * dt - dt, k * dt, 0.0, 0.0}).size(), 1u);
  }
  const auto coasting = m.Step({}, {}, 5 * dt, EgoMotion{4 * dt, 5 * dt, 0.0, 0.0});
  ASSERT_EQ(coasting.size(), 1u);
  EXPECT_FALSE(coasting[0].updated);
}

TEST(TrackManager, RejectsBadOptions) {
  GatingOptions g;
  g.min_inlier_fraction = 2.0;
  EXPECT_THROW(TrackManager(Kf(), g, TrackManagementOptions{}, MotionClassOptions{}, {}, 1), std::invalid_argument);
  EXPECT_THROW(TrackManager(TrackerFactory{}, GatingOptions{}, TrackManagementOptions{}, MotionClassOptions{}, {}, 1),
               std::invalid_argument);
  MotionClassOptions mo;
  mo.static_speed = 2.0;  // above moving_speed
  EXPECT_EQ(mo.Validate(), "static_speed: must be <= moving_speed");
  // The constructor names each problem by its key path, like every options struct.
  try {
    TrackManager(Kf(), g, TrackManagementOptions{}, mo, {}, 1);
    ADD_FAILURE() << "bad options accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "track manager options: gating.min_inlier_fraction: must be in [0, 1]; "
                           "motion.static_speed: must be <= moving_speed");
  }
}

}  // namespace
}  // namespace shapetrack::tracker
