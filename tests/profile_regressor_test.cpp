#include "orient/profile_regressor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/synthetic_depth.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

using Method = ProfileRegressorParams::Method;

// ---- Labelled frames --------------------------------------------------------------------------

struct LabelledSet {
  std::vector<OrientationTrainingFrame> frames;
  OrientationFrameLoader loader() const {
    return [this](std::size_t i) { return frames.at(i); };
  }
};

// Frames first .. first + count - 1 (every step-th) of the simulator's "static" scenario (the 000
// protocol: 6 subjects x 4 distances x the 12 classes, 48 frames per subject) at 320x240, with
// the ground-truth boxes and orientations.
LabelledSet static_scenario(std::uint64_t seed, int count, int step) {
  sim::ScenarioParams sp;
  sp.name = "static";
  sp.seed = seed;
  sp.pinhole = {320, 240, 262.5, 262.5, 159.5, 119.5};
  const auto scenario = sim::Scenario::create(sp);
  LabelledSet set;
  for (int i = 0; i < count; i += step) {
    sim::SimFrame s = scenario->render(i);
    OrientationTrainingFrame t;
    t.frame = std::move(s.frame);
    t.camera = scenario->camera();
    for (const PersonLabel& p : s.label.persons) {
      t.boxes.push_back(*p.bbox);
      t.orientations_deg.push_back(*p.orientation_deg);
    }
    set.frames.push_back(std::move(t));
  }
  return set;
}

// The synthetic test person (support/synthetic_depth.hpp) at the 12 classes and three distances;
// `minus_180` labels the back-to-camera frames -180 instead of 180.
LabelledSet synthetic_set(bool minus_180 = false) {
  const Camera cam = synth::camera();
  LabelledSet set;
  for (double y : {1.5, 2.5, 3.5})
    for (int k = 0; k < kNumOrientationClasses; ++k) {
      double alpha = class_angle_deg(k);
      if (minus_180 && alpha == 180.0) alpha = -180.0;
      synth::Scene s;
      synth::add_floor(s);
      synth::add_wall(s, y + 1.5);
      synth::add_person(s, 0.1, y, alpha);
      synth::Rendered r = synth::render(s, cam);
      set.frames.push_back({std::move(r.frame), cam, r.persons, {alpha}});
    }
  return set;
}

struct Scores {
  double accuracy = 0.0;  ///< 12-class accuracy
  double maae_deg = 0.0;
  int missing = 0;
};

Scores score(const OrientationRegressor& reg, const LabelledSet& set,
             bool (*select)(double) = nullptr) {
  Scores s;
  int n = 0;
  for (const auto& t : set.frames)
    for (std::size_t k = 0; k < t.boxes.size(); ++k) {
      const double truth = t.orientations_deg[k];
      if (select && !select(truth)) continue;
      const auto e = reg.estimate(t.frame, t.camera, t.boxes[k]);
      if (!e) {
        ++s.missing;
        continue;
      }
      ++n;
      s.accuracy += orientation_class(e->orientation_deg) == orientation_class(truth);
      s.maae_deg += abs_diff_deg(e->orientation_deg, truth);
    }
  s.accuracy /= n;
  s.maae_deg /= n;
  return s;
}

ProfileRegressorParams with_method(Method m) {
  ProfileRegressorParams p;
  p.method = m;
  return p;
}

// ---- Accuracy on the simulator's 000 protocol -------------------------------------------------

class ProfileRegressorSim : public ::testing::Test {
 protected:
  // Train: the first 3 subjects of seed 1 (144 frames); test: every 5th frame of seed 2's 6
  // other subjects (58 frames, every class and distance).
  static void SetUpTestSuite() {
    train_ = new LabelledSet(static_scenario(1, 144, 1));
    test_ = new LabelledSet(static_scenario(2, 288, 5));
  }
  static void TearDownTestSuite() {
    delete train_;
    delete test_;
  }
  static std::unique_ptr<ProfileRegressor> train(const ProfileRegressorParams& p) {
    return ProfileRegressor::train(p, train_->frames.size(), train_->loader());
  }
  static LabelledSet* train_;
  static LabelledSet* test_;
};
LabelledSet* ProfileRegressorSim::train_ = nullptr;
LabelledSet* ProfileRegressorSim::test_ = nullptr;

TEST_F(ProfileRegressorSim, Svc12IsClearlyBetterThanChanceOnUnseenSubjects) {
  const auto reg = train(with_method(Method::svc12));
  EXPECT_EQ(reg->name(), "profile-svc12");
  EXPECT_EQ(reg->training_samples(), 144u);
  const Scores s = score(*reg, *test_);
  std::cout << "svc12: 12-class accuracy " << s.accuracy << ", MAAE " << s.maae_deg << " deg\n";
  EXPECT_EQ(s.missing, 0);
  // Measured 0.845 and 19.8 degrees; chance is 1/12 and 90 degrees.
  EXPECT_GT(s.accuracy, 0.7);
  EXPECT_LT(s.maae_deg, 30.0);
  // Every estimate is a class angle, with the class's std.
  for (const auto& t : test_->frames) {
    const auto e = reg->estimate(t.frame, t.camera, t.boxes[0]);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->orientation_deg, class_angle_deg(orientation_class(e->orientation_deg)));
    EXPECT_EQ(e->std_deg, 15.0);
    EXPECT_FALSE(e->truncated);
  }
}

TEST_F(ProfileRegressorSim, SvrOnRawDegreesFailsAtTheWrapAsTheDocumentsDoes) {
  const auto reg = train(with_method(Method::svr));
  EXPECT_EQ(reg->name(), "profile-svr");
  const Scores all = score(*reg, *test_);
  const Scores front = score(*reg, *test_, [](double a) { return std::abs(a) <= 30.0; });
  const Scores back = score(*reg, *test_, [](double a) { return std::abs(a) >= 150.0; });
  std::cout << "svr: 12-class accuracy " << all.accuracy << ", MAAE " << all.maae_deg
            << " deg (facing the camera " << front.maae_deg << ", back to it " << back.maae_deg
            << "); std_deg " << reg->std_deg() << "\n";
  // A line through -150 .. 180 cannot put -180 next to 180: the back-to-camera people, whose
  // labels straddle the wrap, come out far from the truth.
  EXPECT_GT(back.maae_deg, 90.0);
  EXPECT_GT(back.maae_deg, front.maae_deg + 30.0);
  // std_deg is the training RMS error: honest about the failure.
  EXPECT_GT(reg->std_deg(), 30.0);
  for (const auto& t : test_->frames) {
    const auto e = reg->estimate(t.frame, t.camera, t.boxes[0]);
    ASSERT_TRUE(e);
    EXPECT_GT(e->orientation_deg, -180.0);
    EXPECT_LE(e->orientation_deg, 180.0);
    EXPECT_EQ(e->std_deg, reg->std_deg());
  }
}

TEST_F(ProfileRegressorSim, SaveAndLoadGiveIdenticalEstimatesAndParams) {
  const test_support::TempDir dir;
  ProfileRegressorParams params;
  params.contours.line_heights_rel = {0.2, 0.45, 0.75, 0.95};
  params.contours.samples_per_line = 20;
  params.contours.append_widths_m = true;
  params.contours.band_behind_m = 0.45;
  params.contours.position.front_quantile = 0.1;
  for (Method m : {Method::svc12, Method::svr}) {
    params.method = m;
    const auto trained = train(params);
    const std::string path = dir.file(to_string(m) + ".model");
    trained->save(path);
    const auto loaded = ProfileRegressor::load(path);
    EXPECT_EQ(loaded->name(), trained->name());
    EXPECT_EQ(loaded->std_deg(), trained->std_deg());
    EXPECT_EQ(loaded->training_samples(), trained->training_samples());
    const ContourExtractorParams& c = loaded->params().contours;
    EXPECT_EQ(c.line_heights_rel, params.contours.line_heights_rel);
    EXPECT_EQ(c.samples_per_line, 20);
    EXPECT_TRUE(c.append_widths_m);
    EXPECT_EQ(c.band_behind_m, 0.45);
    EXPECT_EQ(c.position.front_quantile, 0.1);
    EXPECT_EQ(c.feature_size(), 4 * 21);
    for (const auto& t : test_->frames) {
      const auto a = trained->estimate(t.frame, t.camera, t.boxes[0]);
      const auto b = loaded->estimate(t.frame, t.camera, t.boxes[0]);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      EXPECT_EQ(a->orientation_deg, b->orientation_deg);
      EXPECT_EQ(a->std_deg, b->std_deg);
      EXPECT_EQ(a->truncated, b->truncated);
    }
    // Saving the loaded model writes the same bytes.
    loaded->save(path + ".again");
    const auto bytes = [](const std::string& p) {
      std::ifstream in(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    EXPECT_EQ(bytes(path), bytes(path + ".again"));
  }
}

// ---- Model files ------------------------------------------------------------------------------

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The text with the first `from` replaced by `to` (which must occur).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

class ProfileRegressorFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const LabelledSet set = synthetic_set();
    ProfileRegressor::train({}, set.frames.size(), set.loader())->save(good_);
    text_ = read_text(good_);
  }
  // Loading `text` throws BadInput naming the file and a reason containing `why`.
  void refused(const std::string& text, const std::string& why) {
    const std::string path = dir_.file("bad.model");
    write_text(path, text);
    try {
      ProfileRegressor::load(path);
      ADD_FAILURE() << "accepted; expected: " << why;
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(e.reason().find(why), std::string::npos) << e.what();
    }
  }
  test_support::TempDir dir_;
  std::string good_ = dir_.file("good.model");
  std::string text_;
};

TEST_F(ProfileRegressorFile, TheGoodFileLoads) {
  EXPECT_EQ(text_.rfind("orient-orientation-profile\nversion 1\nmethod svc12\n", 0), 0u);
  EXPECT_EQ(ProfileRegressor::load(good_)->params().contours.feature_size(), 96);
}

TEST_F(ProfileRegressorFile, WrongMagicOrVersionIsRefused) {
  refused(replaced(text_, "orient-orientation-profile", "orient-detector"),
          "not an orient profile orientation model");
  refused(replaced(text_, "version 1", "version 2"), "unsupported model format version 2");
  refused(replaced(text_, "method svc12", "method knn"), "unknown method 'knn'");
}

TEST_F(ProfileRegressorFile, TruncatedOrCorruptFilesAreRefused) {
  refused(text_.substr(0, text_.size() - 20), "truncated");
  refused(text_.substr(0, 60), "truncated");
  std::string corrupt = text_;
  corrupt[corrupt.size() - 30] ^= 0x01;
  refused(corrupt, "checksum");
  refused(text_ + "x", "trailing data");
  refused("", "not an orient profile orientation model");
  EXPECT_THROW(ProfileRegressor::load(dir_.file("missing.model")), BadInput);
}

TEST_F(ProfileRegressorFile, InconsistentHeadersAndPayloadsAreRefused) {
  refused(replaced(text_, "samples_per_line 32", "samples_per_line 31"), "feature_size");
  refused(replaced(text_, "value_unit_m 0.1", "value_unit_m -1"), "value_unit_m");
  refused(replaced(text_, "lines 3", "lines 0"), "line count");
  refused(replaced(text_, "line_height_rel 0.75", "line_height_rel 0.75 0.8"), "line_height_rel");
  // The svc12 payload is no SVR.
  refused(replaced(text_, "method svc12", "method svr"), "not an epsilon-SVR");
}

// ---- Training ---------------------------------------------------------------------------------

TEST(ProfileRegressorTraining, TheWrapIsOneClassAnd180ComesOutAs180) {
  // The back-to-camera frames labelled -180: the same class as 180, and the estimate is in
  // (-180, 180]. The synthetic body is front-back symmetric (the document tells front from back
  // by the face, section 2.3), so on its own training frames the class is right up to 180.
  const LabelledSet set = synthetic_set(true);
  const auto reg = ProfileRegressor::train({}, set.frames.size(), set.loader());
  int on_axis = 0;
  for (const auto& t : set.frames) {
    const auto e = reg->estimate(t.frame, t.camera, t.boxes[0]);
    ASSERT_TRUE(e);
    EXPECT_NE(e->orientation_deg, -180.0);
    const double err = abs_diff_deg(e->orientation_deg, t.orientations_deg[0]);
    on_axis += err < 1e-9 || err > 180.0 - 1e-9;
    if (t.orientations_deg[0] == -180.0) {
      EXPECT_TRUE(e->orientation_deg == 180.0 || e->orientation_deg == 0.0) << e->orientation_deg;
    }
  }
  EXPECT_GE(on_axis, static_cast<int>(set.frames.size()) - 2);
}

TEST(ProfileRegressorTraining, ReportsProgressAndSkipsBoxesWithoutProfiles) {
  LabelledSet set = synthetic_set();
  set.frames[3].boxes.push_back(Box{0, 0, 4, 4});  // a corner of floor: no torso surface
  set.frames[3].orientations_deg.push_back(0.0);
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  const auto reg = ProfileRegressor::train(
      {}, set.frames.size(), set.loader(),
      [&](std::size_t done, std::size_t total) { calls.emplace_back(done, total); });
  EXPECT_EQ(reg->training_samples(), set.frames.size());
  ASSERT_EQ(calls.size(), set.frames.size() + 1);
  for (std::size_t i = 0; i < set.frames.size(); ++i)
    EXPECT_EQ(calls[i], std::make_pair(i + 1, set.frames.size()));
  EXPECT_EQ(calls.back(), std::make_pair(set.frames.size(), set.frames.size()));
}

TEST(ProfileRegressorTraining, RefusesBadFramesAndParams) {
  LabelledSet set = synthetic_set();
  const auto loader = set.loader();
  ProfileRegressorParams p;
  p.c = 0.0;
  EXPECT_THROW(ProfileRegressor::train(p, 2, loader), InvalidParams);
  p = {};
  p.contours.samples_per_line = 0;
  try {
    ProfileRegressor::train(p, 2, loader);
    ADD_FAILURE();
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("samples_per_line"), std::string::npos);
  }
  // Nothing usable, one box, or one class only (frames 0, 12, 24: -150 at three distances).
  EXPECT_THROW(ProfileRegressor::train({}, 0, loader), InvalidParams);
  EXPECT_THROW(ProfileRegressor::train({}, 1, loader), InvalidParams);
  EXPECT_THROW(ProfileRegressor::train({}, 3, [&](std::size_t i) { return set.frames[12 * i]; }),
               InvalidParams);
  // Boxes and orientations of different counts.
  set.frames[1].orientations_deg.push_back(30.0);
  try {
    ProfileRegressor::train({}, 2, set.loader());
    ADD_FAILURE();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), "training frame 1");
  }
}

TEST(ProfileRegressor, ABoxAtTheBorderIsTruncatedWithAWiderStd) {
  const LabelledSet set = synthetic_set();
  const auto reg = ProfileRegressor::train({}, set.frames.size(), set.loader());
  const Camera cam = synth::camera();
  synth::Scene s;
  synth::add_floor(s);
  synth::add_person(s, 1.05, 2.0, 30.0);
  const synth::Rendered r = synth::render(s, cam);
  ASSERT_TRUE(touches_border(r.persons[0], cam.pinhole.width, cam.pinhole.height));
  const auto e = reg->estimate(r.frame, cam, r.persons[0]);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->truncated);
  EXPECT_EQ(e->std_deg, 30.0);  // 15 x truncated_std_factor 2
  // Nothing to say about an empty stretch of floor; a frame of the wrong size is bad input.
  EXPECT_FALSE(reg->estimate(r.frame, cam, Box{0, 0, 4, 4}));
  EXPECT_THROW(reg->estimate(r.frame, synth::camera(640, 480), r.persons[0]), BadInput);
}

}  // namespace
}  // namespace orient
