#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "orient/error.hpp"
#include "orient/tracker.hpp"
#include "support/synthetic_depth.hpp"

namespace orient {
namespace {

constexpr double kDt = 1.0 / 30.0;

// The detection of an upper body (0.55 m x 0.85 m, head top 1.76 m high) whose torso surface is
// at (x, y) in G, seen by the camera; noise in pixels.
Detection person_at(const Camera& cam, double x, double y, double noise_px = 0.0,
                    std::mt19937* rng = nullptr) {
  const auto px = [&](double gx, double gz) {
    return cam.pinhole.project(cam.ground.to_camera(Eigen::Vector3d(gx, y, gz)));
  };
  const Eigen::Vector2d tl = px(x - 0.275, 1.76), br = px(x + 0.275, 0.91);
  const Box box{tl.x() + 0.5, tl.y() + 0.5, br.x() - tl.x(), br.y() - tl.y()};
  Detection d{box, 1.0, y, box};
  if (rng) {
    std::normal_distribution<double> n(0.0, noise_px);
    d.box.x += n(*rng);
    d.box.y += n(*rng);
  }
  return d;
}

const Track* find(const std::vector<Track>& tracks, int id) {
  for (const Track& t : tracks)
    if (t.id == id) return &t;
  return nullptr;
}

TEST(BoxTracker, FollowsAConstantVelocityBoxWithOneStableId) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  std::mt19937 rng(1);
  int id = -1;
  for (int k = 0; k < 60; ++k) {
    const double x = -0.8 + 0.8 * k * kDt;  // 0.8 m/s to the right at 2.5 m
    const std::vector<Track> tracks = tracker->update({person_at(cam, x, 2.5, 2.0, &rng)}, k * kDt);
    ASSERT_EQ(tracks.size(), 1u) << "frame " << k;
    if (k == 0) id = tracks[0].id;
    EXPECT_EQ(tracks[0].id, id);
    EXPECT_TRUE(tracks[0].confirmed) << "in view from the first frame (confirm_at_start)";
    EXPECT_TRUE(tracks[0].target);
  }
  const Track t = tracker->tracks()[0];
  EXPECT_EQ(t.hits, 60);
  EXPECT_EQ(t.age, 60);
  EXPECT_EQ(t.misses, 0);
  // G position and velocity of the torso centre: x, 2.5 m + the body's half depth.
  const double x_end = -0.8 + 0.8 * 59 * kDt;
  EXPECT_NEAR(t.position_m.x(), x_end, 0.05);
  EXPECT_NEAR(t.position_m.y(), 2.6, 0.05);
  EXPECT_NEAR(t.velocity_mps.x(), 0.8, 0.15);
  EXPECT_NEAR(t.velocity_mps.y(), 0.0, 0.1);
  ASSERT_TRUE(tracker->target());
  EXPECT_EQ(tracker->target()->id, id);
}

TEST(BoxTracker, PredictsThroughMissedDetectionsAndDropsTheTrackLater) {
  const Camera cam = synth::camera(640, 480);
  BoxTrackerParams p;
  const auto tracker = BoxTracker::create(p, cam);
  const auto x_at = [](int k) { return -0.8 + 0.8 * k * kDt; };
  int k = 0;
  for (; k < 30; ++k) tracker->update({person_at(cam, x_at(k), 2.5)}, k * kDt);
  const int id = tracker->tracks().at(0).id;
  // Fig. 14: the detector misses; the tracker holds the person where they should be.
  for (int miss = 1; miss <= 10; ++miss, ++k) {
    const std::vector<Track> tracks = tracker->update({}, k * kDt);
    ASSERT_EQ(tracks.size(), 1u);
    EXPECT_EQ(tracks[0].id, id);
    EXPECT_EQ(tracks[0].misses, miss);
    const Box truth = person_at(cam, x_at(k), 2.5).box;
    EXPECT_GT(iou(tracks[0].box, truth), 0.8) << "miss " << miss;
    EXPECT_LT(std::abs(tracks[0].box.cx() - truth.cx()), 5.0) << "miss " << miss;
    // Reported while the extrapolation is short, then kept hidden for the id.
    EXPECT_EQ(tracks[0].hidden, miss * kDt > p.max_reported_coast_s) << "miss " << miss;
  }
  // The person comes back: same id.
  EXPECT_EQ(tracker->update({person_at(cam, x_at(k), 2.5)}, k * kDt).at(0).id, id);
  ++k;
  // Then nothing for longer than max_missed_time_s: dropped.
  const double last = (k - 1) * kDt;
  for (; (k - 1) * kDt - last <= p.max_missed_time_s + 2 * kDt; ++k) {
    const std::vector<Track> tracks = tracker->update({}, k * kDt);
    const bool expired = k * kDt - last > p.max_missed_time_s;
    EXPECT_EQ(tracks.empty(), expired) << "at " << k * kDt - last << " s";
  }
  EXPECT_FALSE(tracker->target());
}

TEST(BoxTracker, ADetectedTrackReportsItsDetectionsBoxAndACoastingOneItsPrediction) {
  const Camera cam = synth::camera(640, 480);
  for (const bool report : {true, false}) {
    BoxTrackerParams p;
    p.report_detection_box = report;
    const auto tracker = BoxTracker::create(p, cam);
    std::mt19937 rng(4);
    Detection d;
    for (int k = 0; k < 20; ++k) {
      d = person_at(cam, -0.8 + 0.8 * k * kDt, 2.5, 3.0, &rng);
      const Track t = tracker->update({d}, k * kDt).at(0);
      if (k > 0) {
        EXPECT_EQ(t.box == d.box, report) << "frame " << k << ": the filter smooths";
      }
    }
    const Track coasting = tracker->update({}, 20 * kDt).at(0);
    EXPECT_FALSE(coasting.box == d.box);
    EXPECT_GT(coasting.box.cx(), d.box.cx()) << "predicted on to the right";
  }
}

TEST(BoxTracker, WithTheFrameACoastingTrackEndsWhenItsPlaceIsEmptyAndHidesBehindAnOccluder) {
  const Camera cam = synth::camera(640, 480);
  synth::Scene with_person, empty, occluded;
  for (synth::Scene* s : {&with_person, &empty, &occluded}) {
    synth::add_floor(*s);
    synth::add_wall(*s, 5.0);
  }
  synth::add_person(with_person, 0.0, 2.5);
  synth::add_box(occluded, 0.0, 1.5, 0.6, 0.2, 2.0);  // a screen between camera and person
  const DepthFrame seen = synth::render(with_person, cam).frame;
  const DepthFrame gone = synth::render(empty, cam).frame;
  const DepthFrame hidden = synth::render(occluded, cam).frame;
  const Detection d = person_at(cam, 0.0, 2.5);
  for (const DepthFrame* next : {&seen, &gone, &hidden}) {
    const auto tracker = BoxTracker::create({}, cam);
    int k = 0;
    for (; k < 5; ++k) tracker->update({d}, k * kDt, &seen);
    const std::vector<Track> tracks = tracker->update({}, k * kDt, next);
    // Still seen or hidden behind something nearer: coast (Fig. 14). Seen through: gone.
    ASSERT_EQ(tracks.size(), next == &gone ? 0u : 1u);
    if (next == &gone) continue;
    // Behind the screen the track is kept for its id but not reported, nor the target.
    EXPECT_EQ(tracks[0].hidden, next == &hidden);
    EXPECT_EQ(tracks[0].target, next != &hidden);
    // Seen again: the same track, reported.
    const std::vector<Track> back = tracker->update({d}, (k + 1) * kDt, &seen);
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].id, tracks[0].id);
    EXPECT_FALSE(back[0].hidden);
  }
  // Without the frame the track coasts whatever is there.
  const auto blind = BoxTracker::create({}, cam);
  for (int k = 0; k < 5; ++k) blind->update({d}, k * kDt);
  EXPECT_EQ(blind->update({}, 5 * kDt).size(), 1u);
  const DepthFrame small = synth::render(empty, synth::camera(320, 240)).frame;
  EXPECT_THROW(blind->update({}, 6 * kDt, &small), BadInput);
}

TEST(BoxTracker, APersonWhoJumpsIsReportedOnceNotTwice) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  int k = 0;
  for (; k < 10; ++k) tracker->update({person_at(cam, 0.0, 2.0)}, k * kDt);
  const int old_id = tracker->tracks().at(0).id;
  // The person is now 0.6 m farther: the gate refuses the jump, and the track, coasting at a
  // place the detection covers, restarts there with its id instead of a second track starting.
  const Detection jumped = person_at(cam, 0.0, 2.6);
  const std::vector<Track> after = tracker->update({jumped}, k * kDt);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].id, old_id);
  EXPECT_TRUE(after[0].confirmed);
  EXPECT_NEAR(after[0].depth_m, 2.6, 1e-9);
  EXPECT_EQ(after[0].misses, 0);
  EXPECT_EQ(after[0].detection, 0);
  EXPECT_EQ(tracker->update({}, (k + 1) * kDt).at(0).detection, -1) << "coasting";
}

TEST(BoxTracker, TwoCrossingPeopleKeepTheirIds) {
  const Camera cam = synth::camera(640, 480);
  for (const double far_y : {3.0, 2.5}) {  // at different distances, and at the same distance
    const auto tracker = BoxTracker::create({}, cam);
    int near_id = -1, far_id = -1;
    for (int k = 0; k < 90; ++k) {
      const double t = k * kDt;
      const Detection a = person_at(cam, -1.0 + 0.7 * t, 2.5);   // walks right
      const Detection b = person_at(cam, 1.0 - 0.7 * t, far_y);  // walks left
      std::vector<Detection> dets = {b, a};
      // Behind the nearer person the farther one is not detected while they overlap.
      if (far_y > 2.5 && iou(a.box, b.box) > 0.2) dets = {a};
      const std::vector<Track> tracks = tracker->update(dets, t);
      if (k == 5) {
        ASSERT_EQ(tracks.size(), 2u);
        for (const Track& tr : tracks) (tr.box.cx() < 320 ? near_id : far_id) = tr.id;
      }
    }
    // After the crossing the one who walked right is on the right.
    const Track* right_walker = find(tracker->tracks(), near_id);
    const Track* left_walker = find(tracker->tracks(), far_id);
    ASSERT_TRUE(right_walker && left_walker) << far_y;
    EXPECT_GT(right_walker->box.cx(), 320.0) << far_y;
    EXPECT_LT(left_walker->box.cx(), 320.0) << far_y;
    EXPECT_GT(right_walker->velocity_mps.x(), 0.3);
    EXPECT_LT(left_walker->velocity_mps.x(), -0.3);
  }
}

TEST(BoxTracker, TheTargetIsTheLargestConfirmedBox) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  int k = 0;
  for (; k < 5; ++k)
    tracker->update({person_at(cam, -0.6, 3.5), person_at(cam, 0.6, 2.0)}, k * kDt);
  ASSERT_TRUE(tracker->target());
  const Track near = *tracker->target();
  EXPECT_NEAR(near.depth_m, 2.0, 0.05);
  // A third person appears closer still: not the target until confirmed.
  std::vector<Track> tracks = tracker->update(
      {person_at(cam, -0.6, 3.5), person_at(cam, 0.6, 2.0), person_at(cam, 0.0, 1.4)}, k++ * kDt);
  EXPECT_EQ(tracker->target()->id, near.id);
  for (int j = 0; j < 3; ++j)
    tracks = tracker->update(
        {person_at(cam, -0.6, 3.5), person_at(cam, 0.6, 2.0), person_at(cam, 0.0, 1.4)}, k++ * kDt);
  ASSERT_TRUE(tracker->target());
  EXPECT_NEAR(tracker->target()->depth_m, 1.4, 0.05);
  int targets = 0;
  for (const Track& t : tracks) targets += t.target;
  EXPECT_EQ(targets, 1);
}

TEST(BoxTracker, ATentativeTrackThatMissesIsAFalseAlarm) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  for (int k = 0; k < 3; ++k) tracker->update({}, k * kDt);  // past the start
  EXPECT_EQ(tracker->update({person_at(cam, 0.0, 2.0)}, 3 * kDt).size(), 1u);
  EXPECT_FALSE(tracker->update({person_at(cam, 0.0, 2.0)}, 4 * kDt).at(0).confirmed);
  EXPECT_TRUE(tracker->update({}, 5 * kDt).empty());
}

TEST(BoxTracker, ConfirmsTheTracksOfItsFirstUpdatesAtOnceAsSortDoes) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  const Detection a = person_at(cam, -0.8, 2.5), b = person_at(cam, 0.8, 2.5);
  const Detection c = person_at(cam, 0.0, 3.5);
  // In the first min_hits = 3 updates a new track is confirmed by its first detection.
  std::vector<Track> tracks = tracker->update({a}, 0.0);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_TRUE(tracks[0].confirmed);
  tracks = tracker->update({a, b}, kDt);
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_TRUE(tracks[0].confirmed && tracks[1].confirmed);
  // Later a newcomer needs its 3 detections.
  for (int k = 2; k < 5; ++k) tracker->update({a, b}, k * kDt);
  for (int k = 5; k < 8; ++k) {
    tracks = tracker->update({a, b, c}, k * kDt);
    ASSERT_EQ(tracks.size(), 3u);
    EXPECT_EQ(tracks[2].confirmed, k == 7) << "frame " << k;
  }
  // Confirmed at the start is not yet proven: missed before its 3rd detection, it is dropped.
  tracker->reset();
  tracker->update({a}, 0.0);
  EXPECT_TRUE(tracker->update({}, kDt).empty());
  // Off: the first frame's people wait for their 3 detections too.
  BoxTrackerParams p;
  p.confirm_at_start = false;
  EXPECT_FALSE(BoxTracker::create(p, cam)->update({a}, 0.0).at(0).confirmed);
}

TEST(BoxTracker, HidesACoastingTrackBehindSomebodySeenInFrontOfIt) {
  // Somebody at 3.5 m stands behind somebody at 1.5 m whose box covers theirs; then the detector
  // loses the far one. Without a frame the depth tests cannot tell; the boxes can.
  const Camera cam = synth::camera(640, 480);
  const Detection far = person_at(cam, 0.0, 3.5), near = person_at(cam, 0.0, 1.5);
  for (const double cover : {0.5, 0.0}) {
    BoxTrackerParams p;
    p.hidden_cover = cover;
    const auto tracker = BoxTracker::create(p, cam);
    for (int k = 0; k < 10; ++k) tracker->update({near, far}, k * kDt);
    const int far_id = tracker->tracks().at(1).id;
    const std::vector<Track> tracks = tracker->update({near}, 10 * kDt);
    const Track* t = find(tracks, far_id);
    ASSERT_NE(t, nullptr) << "kept for its id";
    EXPECT_EQ(t->hidden, cover > 0.0) << "hidden_cover " << cover;
  }
  // The near one coasting in front of the far one is not hidden by it (a smaller box).
  const auto tracker = BoxTracker::create({}, cam);
  for (int k = 0; k < 10; ++k) tracker->update({near, far}, k * kDt);
  const int near_id = tracker->tracks().at(0).id;
  EXPECT_FALSE(find(tracker->update({far}, 10 * kDt), near_id)->hidden);
  BoxTrackerParams bad;
  bad.hidden_cover = 1.5;
  EXPECT_THROW(BoxTracker::create(bad, cam), InvalidParams);
}

TEST(BoxTracker, EqualOrBackwardTimestampsNeverGiveNaN) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  for (int k = 0; k < 5; ++k) tracker->update({person_at(cam, 0.1 * k, 2.0)}, 1.0 + k * kDt);
  const int id = tracker->tracks().at(0).id;
  // The same timestamp twice: an update without prediction.
  std::vector<Track> tracks = tracker->update({person_at(cam, 0.45, 2.0)}, 1.0 + 4 * kDt);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, id);
  EXPECT_TRUE(tracks[0].position_m.allFinite());
  EXPECT_TRUE(tracks[0].velocity_mps.allFinite());
  // Time runs backwards (a new recording): everything starts afresh with new ids.
  tracks = tracker->update({person_at(cam, 0.0, 2.0)}, 0.0);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_GT(tracks[0].id, id);
  EXPECT_TRUE(tracks[0].confirmed) << "the new recording's first update";
  EXPECT_TRUE(tracks[0].position_m.allFinite());
  // A long gap: the old track is stale and replaced, nothing explodes.
  tracks = tracker->update({person_at(cam, 0.0, 2.0)}, 1000.0);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_TRUE(tracks[0].box.w > 0.0 && std::isfinite(tracks[0].box.x));

  EXPECT_THROW(tracker->update({}, std::nan("")), BadInput);
  Detection bad = person_at(cam, 0.0, 2.0);
  bad.depth_m = 0.0;
  EXPECT_THROW(tracker->update({bad}, 1001.0), BadInput);
  bad = person_at(cam, 0.0, 2.0);
  bad.box.w = std::numeric_limits<double>::infinity();
  EXPECT_THROW(tracker->update({bad}, 1001.0), BadInput);
}

TEST(BoxTracker, ResetForgetsTracksButNotIds) {
  const Camera cam = synth::camera(640, 480);
  const auto tracker = BoxTracker::create({}, cam);
  const int first = tracker->update({person_at(cam, 0.0, 2.0)}, 0.0).at(0).id;
  tracker->reset();
  EXPECT_TRUE(tracker->tracks().empty());
  EXPECT_GT(tracker->update({person_at(cam, 0.0, 2.0)}, 0.0).at(0).id, first);
}

TEST(BoxTracker, AFrameRateChangeKeepsTheFilterAlike) {
  // Q scales with dt, so at 15 fps the predicted spread after one second is the same as at 30.
  const Camera cam = synth::camera(640, 480);
  double spread[2] = {0.0, 0.0};
  for (int r = 0; r < 2; ++r) {
    const double dt = r == 0 ? kDt : 2 * kDt;
    const auto tracker = BoxTracker::create({}, cam);
    int k = 0;
    for (; k * dt < 1.0; ++k) tracker->update({person_at(cam, 0.0, 2.5)}, k * dt);
    for (int m = 0; m < 5; ++m, ++k) tracker->update({}, k * dt);  // drift apart by velocity
    spread[r] = tracker->tracks().at(0).box.cx();
  }
  EXPECT_NEAR(spread[0], spread[1], 1.0);
}

TEST(BoxTrackerParams, ValidateNamesTheField) {
  const Camera cam = synth::camera();
  BoxTrackerParams p;
  p.min_hits = 0;
  try {
    BoxTracker::create(p, cam);
    FAIL() << "min_hits = 0 accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("min_hits"), std::string::npos);
  }
  for (auto bad : {+[](BoxTrackerParams& q) { q.distance_noise = -0.01; },
                   +[](BoxTrackerParams& q) { q.gate_mahalanobis2 = 0.0; },
                   +[](BoxTrackerParams& q) { q.max_reported_coast_s = -1.0; },
                   +[](BoxTrackerParams& q) { q.min_visible_fraction = 1.5; },
                   +[](BoxTrackerParams& q) {
                     q.coast_depth_tolerance_m = std::numeric_limits<double>::quiet_NaN();
                   }}) {
    BoxTrackerParams q;
    bad(q);
    EXPECT_THROW(BoxTracker::create(q, cam), InvalidParams);
  }
  Camera bad = cam;
  bad.pinhole.fx = 0.0;
  EXPECT_THROW(BoxTracker::create({}, bad), InvalidParams);
}

}  // namespace
}  // namespace orient
