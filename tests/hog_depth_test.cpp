#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "orient/detector.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/trained_detector.hpp"

namespace orient {
namespace {

// One model for the suite, trained on synthetic scenes (not the test scenes below).
class HogDepthDetectorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trained_ = std::make_unique<TrainingResult>(synth::train_small_detector());
  }
  static void TearDownTestSuite() { trained_.reset(); }

  static std::unique_ptr<HogDepthDetector> detector(const HogDepthDetectorParams& p = {}) {
    return HogDepthDetector::create(p, trained_->model);
  }

  // A person facing alpha_deg at distance d, a pole beside them, a tall cabinet on the other
  // side and a wall behind.
  static synth::Rendered scene(double d, double alpha_deg, const Camera& cam = synth::camera()) {
    synth::Scene s;
    synth::add_floor(s);
    synth::add_wall(s, 5.5);
    synth::add_person(s, 0.15, d, alpha_deg);
    synth::add_pole(s, 0.15 + 0.45 * d, d + 0.3);
    synth::add_box(s, 0.15 - 0.45 * d, d, 0.25, 0.2, 1.7);
    return synth::render(s, cam);
  }

  static std::unique_ptr<TrainingResult> trained_;
};
std::unique_ptr<TrainingResult> HogDepthDetectorTest::trained_;

TEST_F(HogDepthDetectorTest, FindsThePersonAndNotThePoleOrTheCabinet) {
  const Camera cam = synth::camera();
  const auto det = detector();
  for (double d : {1.5, 2.5, 3.5})
    for (double alpha : {0.0, 90.0, -150.0}) {
      const synth::Rendered r = scene(d, alpha);
      const std::vector<Detection> found = det->detect(r.frame, cam);
      ASSERT_EQ(found.size(), 1u) << "at " << d << " m, alpha " << alpha;
      EXPECT_GE(iou(found[0].box, r.persons[0]), 0.5) << "at " << d << " m, alpha " << alpha;
      EXPECT_GT(found[0].score, 0.0);
      // depth_m is the visible torso, in front of the body's axis: by its semi-axis (0.11 m)
      // facing the camera, by up to an arm's reach side-on (the near arm covers the torso).
      if (alpha == 0.0) {
        EXPECT_NEAR(found[0].depth_m, d - 0.1, 0.03) << "at " << d << " m";
      }
      EXPECT_LT(found[0].depth_m, d);
      EXPECT_GT(found[0].depth_m, d - 0.3);
    }
}

TEST_F(HogDepthDetectorTest, MultiscaleSearchFindsThePersonToo) {
  const Camera cam = synth::camera();
  HogDepthDetectorParams p;
  p.search = SearchMode::multiscale;
  p.max_range_m = 4.0;  // keeps the blind pyramid small enough for a unit test
  p.multiscale_stride_cells = 2;
  const auto det = detector(p);
  for (double d : {1.5, 2.5, 3.5}) {
    const synth::Rendered r = scene(d, 30.0);
    const std::vector<Detection> found = det->detect(r.frame, cam);
    ASSERT_FALSE(found.empty()) << "at " << d << " m";
    // Best first: the best window is the person.
    EXPECT_GE(iou(found[0].box, r.persons[0]), 0.5) << "at " << d << " m";
  }
}

TEST_F(HogDepthDetectorTest, FindsAPersonWhoseHeadIsCutByTheTopOfTheImage) {
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_wall(s, 4.0);
  synth::add_person(s, 0.1, 1.0, 20.0);  // the view ends 1.66 m up at 1 m: below the head top
  const synth::Rendered r = synth::render(s, cam);
  ASSERT_EQ(r.persons[0].y, 0.0);
  const std::vector<Detection> found = detector()->detect(r.frame, cam);
  ASSERT_FALSE(found.empty());
  EXPECT_GE(iou(found[0].box, r.persons[0]), 0.5);
  EXPECT_GE(found[0].box.y, 0.0) << "the box is clipped to what is seen";
}

TEST_F(HogDepthDetectorTest, ABoxHugsItsPersonNotTheNeighbourBesideThem) {
  // Two people at the same depth, a hand's width apart: each window reaches over the other's
  // arm, and the box must stop at the gap between them.
  const Camera cam = synth::camera();
  for (double gap : {0.06, 0.1, 0.15}) {
    synth::Scene s;
    synth::add_floor(s);
    synth::add_wall(s, 5.5);
    synth::add_person(s, -0.26 - 0.5 * gap, 2.5, 0.0);
    synth::add_person(s, 0.26 + 0.5 * gap, 2.5, 0.0);
    const synth::Rendered r = synth::render(s, cam);
    const std::vector<Detection> found = detector()->detect(r.frame, cam);
    ASSERT_EQ(found.size(), 2u) << "gap " << gap;
    for (const Detection& d : found) {
      const std::size_t k = d.box.x + 0.5 * d.box.w < cam.pinhole.cx ? 0 : 1;
      const Box& mine = r.persons[k];
      const Box& other = r.persons[1 - k];
      EXPECT_GE(iou(d.box, mine), 0.7) << "gap " << gap;
      EXPECT_LT(intersect(d.box, other).area(), 0.02 * other.area()) << "gap " << gap;
    }
  }
}

TEST(HogDepthDetector, ABoxStaysOnWhatTheBorderLeavesOfAPerson) {
  // The walker of the walk-square test folder (docs/results.md), side-on at the Kinect's band
  // without depth on the left: the view leaves a sliver narrower than a side-on body. The box
  // must hug the sliver, not keep the whole window reaching 0.4 m into the empty room (IoU
  // 0.46 and 0.48 with the label's box of the part in view). Frames 32-33 are the first the
  // shipped model's linear stage finds: the sliver is 84-90 px wide there (the previous model
  // found it from 69). The verifier, off here, rejects such slivers; the box is the linear
  // stage's either way.
  sim::ScenarioParams sp;
  sp.name = "walk-square";
  sp.seed = 22;
  sp.frames = 150;
  const auto scenario = sim::Scenario::create(sp);
  HogDepthDetectorParams linear;
  linear.use_verifier = false;
  const auto det = HogDepthDetector::create(
      linear, DetectorModel::load(std::string(ORIENT_SOURCE_DIR) + "/models/detector.model"));
  for (int frame : {32, 33}) {
    const sim::SimFrame f = scenario->render(frame);
    ASSERT_EQ(f.label.persons.size(), 1u);
    const Box& label = *f.label.persons[0].bbox;
    ASSERT_LT(label.x + label.w, 95.0) << "frame " << frame << ": the walker is at the band";
    const std::vector<Detection> found = det->detect(f.frame, scenario->camera());
    ASSERT_EQ(found.size(), 1u) << "frame " << frame;
    EXPECT_GE(iou(found[0].box, label), 0.7) << "frame " << frame;
  }
}

TEST(HogDepthDetector, TheShippedVerifierFindsMorePeopleAndLessClutterThanTheLinearStage) {
  // The first frames of the multi-person test folder (four people, one of them half behind
  // another) and of the negatives one (plants, a coat stand).
  const DetectorModel model =
      DetectorModel::load(std::string(ORIENT_SOURCE_DIR) + "/models/detector.model");
  ASSERT_TRUE(model.verifier());
  HogDepthDetectorParams linear;
  linear.use_verifier = false;
  const auto with = HogDepthDetector::create({}, model);
  const auto without = HogDepthDetector::create(linear, model);
  const auto run = [](const std::string& name, unsigned seed, const HogDepthDetector& det) {
    sim::ScenarioParams sp;
    sp.name = name;
    sp.seed = seed;
    sp.frames = 150;
    const auto scenario = sim::Scenario::create(sp);
    std::pair<int, int> hits_alarms{0, 0};
    for (int frame = 0; frame < 14; ++frame) {
      const sim::SimFrame f = scenario->render(frame);
      for (const Detection& d : det.detect(f.frame, scenario->camera())) {
        double best = 0.0;
        for (const PersonLabel& p : f.label.persons)
          if (p.bbox) best = std::max(best, iou(d.box, *p.bbox));
        (best >= 0.5 ? hits_alarms.first : hits_alarms.second) += best >= 0.5 || best < 0.1;
      }
    }
    return hits_alarms;
  };
  const auto people_with = run("multi-person", 23, *with);
  const auto people_without = run("multi-person", 23, *without);
  EXPECT_GT(people_with.first, people_without.first);
  EXPECT_LE(people_with.second, people_without.second);
  EXPECT_LE(run("negatives", 24, *with).second, run("negatives", 24, *without).second);

  // Nothing passes an unreachable verifier threshold; a NaN one is refused.
  HogDepthDetectorParams strict;
  strict.verifier_threshold = 1e9;
  EXPECT_EQ(run("multi-person", 23, *HogDepthDetector::create(strict, model)).first, 0);
  strict.verifier_threshold = std::nan("");
  EXPECT_THROW(HogDepthDetector::create(strict, model), InvalidParams);
}

TEST_F(HogDepthDetectorTest, AnOccluderInFrontDoesNotSetThePersonsDepth) {
  // A cabinet as high as the camera, 1.5 m in front of a person at 3 m, hides the lower half
  // of their torso region: its depths are nearer than the window's size allows and must not
  // become the person's depth_m.
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_wall(s, 5.5);
  synth::add_person(s, 0.15, 3.0, 0.0);
  synth::add_box(s, 0.15, 1.5, 0.4, 0.1, 1.2);
  const synth::Rendered r = synth::render(s, cam);
  for (const double ratio : {0.0, HogDepthDetectorParams{}.occluder_depth_ratio}) {
    HogDepthDetectorParams p;
    p.occluder_depth_ratio = ratio;
    const std::vector<Detection> found = detector(p)->detect(r.frame, cam);
    ASSERT_FALSE(found.empty()) << "ratio " << ratio;
    EXPECT_GE(iou(found[0].box, r.persons[0]), 0.5) << "ratio " << ratio;
    if (ratio == 0.0) {
      EXPECT_LT(found[0].depth_m, 1.5) << "the cabinet's depth, when every depth counts";
    } else {
      EXPECT_NEAR(found[0].depth_m, 2.9, 0.1);
    }
  }
}

TEST_F(HogDepthDetectorTest, TheScaleClimbScoresFewerWindowsAndFindsThePeopleTheFullSearchFinds) {
  const Camera cam = synth::camera();
  HogDepthDetectorParams climb;
  climb.climb_scales = true;
  const auto climbing = detector(climb), full = detector();
  std::size_t climbed = 0, all = 0;
  for (double d : {1.5, 2.5, 3.5})
    for (double alpha : {0.0, 90.0, -150.0}) {
      const synth::Rendered r = scene(d, alpha);
      const std::vector<Detection> some = climbing->score_windows(r.frame, cam);
      const std::vector<Detection> each = full->score_windows(r.frame, cam);
      for (const Detection& w : some)
        EXPECT_TRUE(std::any_of(each.begin(), each.end(),
                                [&](const Detection& e) { return e.window == w.window; }))
            << "a window the full search does not score, at " << d << " m";
      climbed += some.size();
      all += each.size();
      const std::vector<Detection> a = climbing->detect(r.frame, cam),
                                   b = full->detect(r.frame, cam);
      ASSERT_EQ(a.size(), b.size()) << "at " << d << " m, alpha " << alpha;
      // The climb may stop one height short of the full search's best (the scores need not
      // fall off on both sides); the heights are 12 % apart.
      for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_GE(iou(a[i].box, b[i].box), 0.75) << "at " << d << " m, alpha " << alpha;
    }
  EXPECT_LT(climbed, all);
}

TEST_F(HogDepthDetectorTest, ScoreWindowsSeesEveryCandidateAndDetectKeepsTheGoodOnes) {
  const Camera cam = synth::camera();
  const synth::Rendered r = scene(2.5, 0.0);
  HogDepthDetectorParams all;
  all.cascade_margin = 1e9;  // score every proposed window
  const auto det = detector(all);
  const std::vector<Detection> scored = det->score_windows(r.frame, cam);
  EXPECT_EQ(scored.size(), propose_windows(r.frame, cam, all).size());
  std::size_t positive = 0;
  for (const Detection& d : scored) positive += d.score >= all.score_threshold;
  const std::vector<Detection> found = det->detect(r.frame, cam);
  EXPECT_GE(positive, found.size());
  EXPECT_LT(found.size(), scored.size());

  // The cascade skips the other windows of blobs whose first window scores low.
  EXPECT_LT(detector()->score_windows(r.frame, cam).size(), scored.size());
  EXPECT_EQ(detector()->detect(r.frame, cam).size(), found.size());
}

TEST_F(HogDepthDetectorTest, ReadsFloatFramesLikeSixteenBitOnes) {
  const Camera cam = synth::camera();
  const synth::Rendered r = scene(2.5, 60.0);
  DepthFrame metres = r.frame;
  metres.depth = r.frame.metres();
  const auto det = detector();
  const std::vector<Detection> a = det->detect(r.frame, cam), b = det->detect(metres, cam);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].box, b[i].box);
    EXPECT_NEAR(a[i].score, b[i].score, 1e-6);
  }
}

TEST_F(HogDepthDetectorTest, EmptyZeroAndMisfitFramesNeverCrash) {
  const Camera cam = synth::camera();
  const auto det = detector();
  DepthFrame zeros;
  zeros.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_16UC1, cv::Scalar(0));
  EXPECT_TRUE(det->detect(zeros, cam).empty());
  EXPECT_TRUE(det->score_windows(zeros, cam).empty());

  // Nothing but a wall and the floor: nobody.
  synth::Scene s;
  synth::add_floor(s);
  synth::add_wall(s, 2.0);
  EXPECT_TRUE(det->detect(synth::render(s, cam).frame, cam).empty());

  EXPECT_THROW(det->detect(DepthFrame{}, cam), BadInput);
  DepthFrame small;
  small.depth = cv::Mat(120, 160, CV_16UC1, cv::Scalar(2000));
  EXPECT_THROW(det->detect(small, cam), BadInput);
  DepthFrame colour;
  colour.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(det->detect(colour, cam), BadInput);
  DepthFrame nan;
  nan.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_32FC1, cv::Scalar(2.0f));
  nan.depth.at<float>(10, 10) = std::nanf("");
  EXPECT_THROW(det->detect(nan, cam), BadInput);

  // A depth frame of spikes and holes: whatever comes out lies inside the image.
  DepthFrame noise;
  noise.depth = cv::Mat(cam.pinhole.height, cam.pinhole.width, CV_16UC1);
  cv::randu(noise.depth, 0, 7000);
  for (const Detection& d : det->detect(noise, cam)) {
    EXPECT_GE(d.box.x, 0.0);
    EXPECT_LE(d.box.right(), cam.pinhole.width);
  }
}

TEST_F(HogDepthDetectorTest, CreateChecksParamsAndTheModelsLayout) {
  HogDepthDetectorParams p;
  p.min_range_m = 7.0;  // beyond max_range_m
  try {
    detector(p);
    FAIL() << "min_range_m > max_range_m accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("min_range_m"), std::string::npos);
  }
  p = HogDepthDetectorParams{};
  p.layout.depth_gain_per_m = 100.0;
  try {
    detector(p);
    FAIL() << "a layout other than the model's accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("layout"), std::string::npos);
  }
  for (auto bad : {+[](HogDepthDetectorParams& q) { q.nms_iou = 1.5; },
                   +[](HogDepthDetectorParams& q) { q.occluder_depth_ratio = -0.1; },
                   +[](HogDepthDetectorParams& q) { q.scale_step = 1.0; },
                   +[](HogDepthDetectorParams& q) { q.grid_step_px = 0; },
                   +[](HogDepthDetectorParams& q) { q.cut_head_top_m = 0.5; },
                   +[](HogDepthDetectorParams& q) { q.head_radius_m = 0.0; },
                   +[](HogDepthDetectorParams& q) { q.position.front_quantile = 2.0; }}) {
    HogDepthDetectorParams q;
    bad(q);
    EXPECT_THROW(detector(q), InvalidParams);
  }
}

TEST_F(HogDepthDetectorTest, ADetectorFromALoadedModelScoresLikeTheOriginal) {
  const std::string path = ::testing::TempDir() + "/hog_depth_test.model";
  trained_->model.save(path);
  const auto loaded = HogDepthDetector::create({}, DetectorModel::load(path));
  std::remove(path.c_str());
  const Camera cam = synth::camera();
  const synth::Rendered r = scene(2.5, -60.0);
  const std::vector<Detection> a = detector()->score_windows(r.frame, cam);
  const std::vector<Detection> b = loaded->score_windows(r.frame, cam);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].score, b[i].score);
}

}  // namespace
}  // namespace orient
