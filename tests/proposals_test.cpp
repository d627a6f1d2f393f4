#include <gtest/gtest.h>

#include <algorithm>

#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "support/synthetic_depth.hpp"

namespace orient {
namespace {

double best_iou(const std::vector<Box>& windows, const Box& truth) {
  double best = 0.0;
  for (const Box& w : windows) best = std::max(best, iou(w, truth));
  return best;
}

// The detector's window covers the box's height with a fixed aspect: compare heights and tops.
bool matches(const Box& window, const Box& truth) {
  return std::abs(window.y - truth.y) <= 0.1 * truth.h &&
         std::abs(window.h - truth.h) <= 0.15 * truth.h &&
         std::abs(window.cx() - truth.cx()) <= 0.15 * truth.h;
}

TEST(DepthGuidedProposals, PlaceAWindowOnEveryPersonFromTheHeadDown) {
  const Camera cam = synth::camera();
  for (double d : {1.5, 2.5, 3.5, 5.0})
    for (double alpha : {0.0, 90.0}) {
      synth::Scene s;
      synth::add_floor(s);
      synth::add_wall(s, 5.8);
      synth::add_person(s, -0.3, d, alpha);
      const synth::Rendered r = synth::render(s, cam);
      const std::vector<Box> w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
      ASSERT_FALSE(w.empty()) << d;
      EXPECT_TRUE(
          std::any_of(w.begin(), w.end(), [&](const Box& b) { return matches(b, r.persons[0]); }))
          << "at " << d << " m, alpha " << alpha;
      EXPECT_LE(w.size(), 3u) << "one blob, three heights";
    }
}

TEST(DepthGuidedProposals, AWallTheFloorAndLowBoxesProposeNothing) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_wall(s, 3.0);
  synth::add_box(s, -0.5, 2.0, 0.3, 0.3, 0.7);  // a low box: its top is no head
  synth::add_box(s, 0.6, 2.5, 0.4, 0.3, 1.0);
  EXPECT_TRUE(propose_windows(synth::render(s, cam).frame, cam, HogDepthDetectorParams{}).empty());
}

TEST(DepthGuidedProposals, SplitAGroupAtTheHeadsAndIgnoreTheWallBehindThem) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_wall(s, 3.2);  // close enough to be in range, flat: no head
  synth::add_person(s, -0.3, 2.5, 0.0);
  synth::add_person(s, 0.3, 2.5, 0.0);  // shoulder to shoulder: one blob on the floor grid
  const synth::Rendered r = synth::render(s, cam);
  const std::vector<Box> w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  for (const Box& truth : r.persons)
    EXPECT_TRUE(std::any_of(w.begin(), w.end(), [&](const Box& b) { return matches(b, truth); }));
  EXPECT_LE(w.size(), 12u) << "per person a slice and a head blob, three heights each";
}

TEST(DepthGuidedProposals, GiveAPersonHalfBehindAnotherWindowsOfTheirOwn) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  // A shorter person 0.2 m in front of a taller one and 0.3 m beside: one blob on the floor
  // grid, narrower than two people side by side, whose windows take the taller one's head.
  synth::add_person(s, -0.05, 2.5, 0.0, 0.95);
  synth::add_person(s, 0.25, 2.7, 0.0, 1.05);
  const synth::Rendered r = synth::render(s, cam);
  ASSERT_EQ(r.persons.size(), 2u);
  const auto found = [&](const HogDepthDetectorParams& p, const Box& truth) {
    const std::vector<Box> w = propose_windows(r.frame, cam, p);
    return std::any_of(w.begin(), w.end(), [&](const Box& b) { return matches(b, truth); });
  };
  HogDepthDetectorParams one_blob;
  one_blob.split_at_heads = false;
  EXPECT_FALSE(found(one_blob, r.persons[0]));
  EXPECT_TRUE(found(HogDepthDetectorParams{}, r.persons[0]));
  EXPECT_TRUE(found(HogDepthDetectorParams{}, r.persons[1]));
}

TEST(DepthGuidedProposals, ReachAboveTheImageForACutHeadAndBeyondASideBorder) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_person(s, 0.0, 1.0, 0.0);  // head above the view
  synth::Rendered r = synth::render(s, cam);
  ASSERT_EQ(r.persons[0].y, 0.0);
  std::vector<Box> w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  ASSERT_FALSE(w.empty());
  EXPECT_TRUE(std::all_of(w.begin(), w.end(), [](const Box& b) { return b.y < 0.0; }));
  EXPECT_GE(best_iou(w, r.persons[0]), 0.5);

  synth::Scene side;
  synth::add_floor(side);
  synth::add_person(side, -1.45, 2.5, 0.0);  // half outside the left border
  r = synth::render(side, cam);
  w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  ASSERT_FALSE(w.empty());
  EXPECT_TRUE(std::any_of(w.begin(), w.end(), [](const Box& b) { return b.x < 0.0; }));

  // The same when the view ends before the image does: a band without depth at the left edge
  // (as a Kinect's) cuts a person standing where the band begins.
  synth::Scene band;
  synth::add_floor(band);
  synth::add_person(band, -0.95, 2.5, 0.0);
  r = synth::render(band, cam);
  const std::vector<Box> uncut = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  const int edge = static_cast<int>(r.persons[0].x + 0.5 * r.persons[0].w);
  r.frame.depth.colRange(0, edge).setTo(0);
  w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  ASSERT_FALSE(w.empty());
  EXPECT_GT(w.size(), uncut.size()) << "the window shifted outward";
  EXPECT_TRUE(std::any_of(w.begin(), w.end(), [&](const Box& b) { return b.x < edge - 0.5 * b.w; }));
}

TEST(DepthGuidedProposals, RespectTheRangeAndTheCandidateLimit) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  for (int k = 0; k < 5; ++k) synth::add_person(s, -1.2 + 0.6 * k, 3.0 + 0.4 * k, 0.0);
  const synth::Rendered r = synth::render(s, cam);
  HogDepthDetectorParams p;
  EXPECT_GE(propose_windows(r.frame, cam, p).size(), 12u);
  p.max_candidates = 4;
  EXPECT_EQ(propose_windows(r.frame, cam, p).size(), 4u);
  p = HogDepthDetectorParams{};
  p.max_range_m = 3.2;  // only the nearest person
  EXPECT_EQ(propose_windows(r.frame, cam, p).size(), 3u);
}

TEST(DepthGuidedProposals, FollowThePitchedCameraSGround) {
  const Camera cam = synth::camera(320, 240, 1.6, 15.0);
  synth::Scene s;
  synth::add_floor(s);
  synth::add_person(s, 0.2, 2.5, 0.0);
  const synth::Rendered r = synth::render(s, cam);
  const std::vector<Box> w = propose_windows(r.frame, cam, HogDepthDetectorParams{});
  EXPECT_TRUE(
      std::any_of(w.begin(), w.end(), [&](const Box& b) { return matches(b, r.persons[0]); }));
}

TEST(MultiscaleProposals, TileThePyramidInsideTheImage) {
  const Camera cam = synth::camera();
  DepthFrame f;
  f.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_16UC1, cv::Scalar(0));
  HogDepthDetectorParams p;
  p.search = SearchMode::multiscale;
  const std::vector<Box> w = propose_windows(f, cam, p);
  ASSERT_GT(w.size(), 1000u);
  double smallest = 1e9, largest = 0.0;
  for (const Box& b : w) {
    EXPECT_GE(b.x, 0.0);
    EXPECT_GE(b.y, 0.0);
    EXPECT_LE(b.right(), cam.pinhole.width + 1e-9);
    EXPECT_LE(b.bottom(), cam.pinhole.height + 1e-9);
    EXPECT_NEAR(b.w / b.h, 0.75, 1e-9);
    smallest = std::min(smallest, b.h);
    largest = std::max(largest, b.h);
  }
  // From a 0.75 m body at 6 m up to the image height.
  EXPECT_NEAR(smallest, cam.pinhole.fy * 0.75 / 6.0, 1e-9);
  EXPECT_GT(largest, cam.pinhole.height / 1.1);
  p.scale_step = 1.3;
  EXPECT_LT(propose_windows(f, cam, p).size(), w.size());
}

TEST(Proposals, RejectAFrameThatDoesNotFitTheCamera) {
  const Camera cam = synth::camera();
  DepthFrame f;
  f.depth = cv::Mat(10, 10, CV_16UC1, cv::Scalar(0));
  EXPECT_THROW(propose_windows(f, cam, HogDepthDetectorParams{}), BadInput);
  EXPECT_THROW(propose_windows(DepthFrame{}, cam, HogDepthDetectorParams{}), BadInput);
}

}  // namespace
}  // namespace orient
