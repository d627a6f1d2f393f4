#include "orient/hog_regressor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

using test_support::TempDir;

// Rendered frames with one labelled person each (boxes and angles from the simulator).
struct Sample {
  DepthFrame frame;
  Camera camera;
  Box box;
  double alpha_deg = 0.0;
  double x_m = 0.0;  ///< lateral position in G
};

std::vector<Sample> render(const std::string& scenario, std::uint64_t seed, int frames,
                           int step = 1) {
  sim::ScenarioParams p;
  p.name = scenario;
  p.seed = seed;
  p.frames = frames;
  const auto sc = sim::Scenario::create(p);
  std::vector<Sample> out;
  for (int i = 0; i < frames; i += step) {
    sim::SimFrame f = sc->render(i);
    const PersonLabel& l = f.label.persons.at(0);
    out.push_back({f.frame, sc->camera(), *l.bbox, *l.orientation_deg, l.position_m->x()});
  }
  return out;
}

// The samples as training frames, one labelled box each.
OrientationFrameLoader loader_of(const std::vector<Sample>& samples) {
  return [&samples](std::size_t i) {
    OrientationTrainingFrame t;
    t.frame = samples[i].frame;
    t.camera = samples[i].camera;
    t.boxes = {samples[i].box};
    t.orientations_deg = {samples[i].alpha_deg};
    return t;
  };
}

// Two small models for the whole suite, on range crops and on virtual camera crops: the 288
// frames of one static protocol (other subjects and rooms than the test sets'), people on the
// optical axis only.
class HogRegressorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::vector<Sample> train = render("static", 101, 288);
    const OrientationFrameLoader load = loader_of(train);
    HogRegressorParams range;
    range.virtual_camera = false;
    model_ = HogRegressor::train(range, train.size(), load).release();
    virtual_model_ = HogRegressor::train({}, train.size(), load).release();
    HogRegressorParams basis;
    basis.basis_size = kBasis;
    basis_model_ = HogRegressor::train(basis, train.size(), load).release();
  }
  static void TearDownTestSuite() {
    delete model_;
    delete virtual_model_;
    delete basis_model_;
    model_ = virtual_model_ = basis_model_ = nullptr;
  }
  static const HogRegressor& model() { return *model_; }
  static const HogRegressor& virtual_model() { return *virtual_model_; }
  /// Kernel ridge regression on kBasis k-means centres, virtual camera crops.
  static const HogRegressor& basis_model() { return *basis_model_; }
  static constexpr std::size_t kBasis = 150;

 private:
  static HogRegressor* model_;
  static HogRegressor* virtual_model_;
  static HogRegressor* basis_model_;
};
HogRegressor* HogRegressorTest::model_ = nullptr;
HogRegressor* HogRegressorTest::virtual_model_ = nullptr;
HogRegressor* HogRegressorTest::basis_model_ = nullptr;

std::string name_of(const HogRegressor& m) {
  if (m.params().basis_size > 0) return "kernel ridge on a basis, virtual camera crops";
  return m.params().virtual_camera ? "virtual camera crops" : "range crops";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST_F(HogRegressorTest, ReachesTheAccuracyOfASmallModelOnUnseenSubjects) {
  // Static protocol frames of other subjects and rooms: every 3rd of 144 (12 classes x 4
  // distances x 3 subjects).
  const std::vector<Sample> test = render("static", 21, 144, 3);
  for (const HogRegressor* m : {&model(), &virtual_model(), &basis_model()}) {
    SCOPED_TRACE(name_of(*m));
    double sum = 0.0;
    int n = 0, correct = 0;
    for (const Sample& s : test) {
      const auto e = m->estimate(s.frame, s.camera, s.box);
      ASSERT_TRUE(e);
      EXPECT_FALSE(e->truncated);
      sum += abs_diff_deg(e->orientation_deg, s.alpha_deg);
      correct += orientation_class(e->orientation_deg) == orientation_class(s.alpha_deg);
      ++n;
    }
    std::cout << name_of(*m) << ": MAAE " << sum / n << " deg, 12-class " << 100.0 * correct / n
              << " %\n";
    // Measured: range 18.7 degrees, 75 %; virtual camera 21.6 degrees, 85 %; kernel ridge 21.2
    // degrees, 83 % (the shipped model, trained on 8000 frames of `train`, does much better:
    // docs/orientation-regressor.md).
    EXPECT_LT(sum / n, 30.0) << "MAAE";
    EXPECT_GE(static_cast<double>(correct) / n, 0.65) << "12-class accuracy";
  }
}

TEST(HogRegressorShipped, OffAxisPeopleAreNotBiasedByTheirBearing) {
  // The shipped model (trained on the simulator's `train` set), on unseen subjects. Left and
  // right of the image the mean signed error stays small and does not take the sign of the
  // bearing (the ray's angle is 10-35 degrees there): without the ray correction the two sides'
  // errors would differ by about twice the mean bearing.
  const auto model =
      HogRegressor::load(std::string(ORIENT_SOURCE_DIR) + "/models/orientation.model");
  double left = 0.0, right = 0.0;
  int nl = 0, nr = 0;
  for (const Sample& s : render("continuous", 22, 288, 2)) {
    if (std::abs(s.x_m) < 0.5) continue;
    const auto e = model->estimate(s.frame, s.camera, s.box);
    ASSERT_TRUE(e);
    const double d = diff_deg(e->orientation_deg, s.alpha_deg);
    if (std::abs(d) > 45.0) continue;  // a front/back confusion is not a bias
    (s.x_m < 0 ? left : right) += d;
    ++(s.x_m < 0 ? nl : nr);
  }
  ASSERT_GE(nl, 5);
  ASSERT_GE(nr, 5);
  // Measured: -0.0 and -0.2 degrees.
  EXPECT_LT(std::abs(left / nl), 3.0);
  EXPECT_LT(std::abs(right / nr), 3.0);
  EXPECT_LT(std::abs(right / nr - left / nl), 4.0);
}

TEST_F(HogRegressorTest, BackToTheCameraIsFoundOnBothSidesOfTheWrap) {
  // Class 180: the truth sits at +-180 and the estimates land on either side of the wrap.
  int n = 0;
  for (const Sample& s : render("static", 21, 48)) {
    if (orientation_class(s.alpha_deg) != 11) continue;
    const auto e = model().estimate(s.frame, s.camera, s.box);
    ASSERT_TRUE(e);
    EXPECT_GT(e->orientation_deg, -180.0);
    EXPECT_LE(e->orientation_deg, 180.0);
    EXPECT_LT(abs_diff_deg(e->orientation_deg, s.alpha_deg), 30.0)
        << "truth " << s.alpha_deg << " estimate " << e->orientation_deg;
    ++n;
  }
  EXPECT_EQ(n, 4);
}

TEST_F(HogRegressorTest, AMirroredFrameGivesTheMirroredAngle) {
  // The default camera's principal point is the image centre, so mirroring the frame mirrors
  // the rays: alpha -> -alpha. Averaging each crop's answer with its mirror's (the default)
  // makes the model nearly symmetric.
  const std::vector<Sample> test = render("continuous", 23, 40, 4);
  TempDir dir;
  for (const HogRegressor* model : {&model(), &virtual_model()}) {
    SCOPED_TRACE(model->params().virtual_camera ? "virtual camera crops" : "range crops");
    ASSERT_TRUE(model->params().mirror_average);
    model->save(dir.file("m.model"));
    HogRegressorParams single;
    single.mirror_average = false;
    const auto unaveraged = HogRegressor::load(dir.file("m.model"), single);
    double sum[2] = {0.0, 0.0};
    for (const Sample& s : test) {
      DepthFrame m = s.frame;
      m.depth = cv::Mat();  // not into the shared buffer
      cv::flip(s.frame.depth, m.depth, 1);
      const Box mb{s.camera.pinhole.width - s.box.right(), s.box.y, s.box.w, s.box.h};
      int k = 0;
      for (const HogRegressor* r : {model, static_cast<const HogRegressor*>(unaveraged.get())}) {
        const auto a = r->estimate(s.frame, s.camera, s.box);
        const auto b = r->estimate(m, s.camera, mb);
        ASSERT_TRUE(a && b);
        sum[k++] += abs_diff_deg(a->orientation_deg, -b->orientation_deg) / test.size();
      }
    }
    std::cout << (model->params().virtual_camera ? "virtual camera" : "range")
              << " crops: mean |a + b| " << sum[0] << " deg averaged, " << sum[1]
              << " deg unaveraged\n";
    EXPECT_LT(sum[0], 10.0);  // measured: range 6.1, virtual camera 4.8
    // Unaveraged, this small model is about as symmetric (range 5.0, virtual camera 3.3), so
    // only a clear loss of symmetry fails.
    EXPECT_LT(sum[0], sum[1] + 5.0);
  }
}

TEST_F(HogRegressorTest, AVirtualCameraModelRecordsItsCropSourceInItsFile) {
  TempDir dir;
  virtual_model().save(dir.file("v.model"));
  model().save(dir.file("r.model"));
  EXPECT_NE(
      read_file(dir.file("v.model")).find("\ntarget sin_cos_of_virtual_axis_relative_angle\n"),
      std::string::npos);
  EXPECT_NE(read_file(dir.file("r.model")).find("\ntarget sin_cos_of_ray_relative_angle\n"),
            std::string::npos);
  // The file's crop source wins over the one passed to load (a model cannot be run on features
  // made another way).
  HogRegressorParams other;
  other.virtual_camera = false;
  const auto v = HogRegressor::load(dir.file("v.model"), other);
  EXPECT_TRUE(v->params().virtual_camera);
  other.virtual_camera = true;
  const auto r = HogRegressor::load(dir.file("r.model"), other);
  EXPECT_FALSE(r->params().virtual_camera);
  v->save(dir.file("v2.model"));
  EXPECT_EQ(read_file(dir.file("v.model")), read_file(dir.file("v2.model")));
  int differ = 0;
  for (const Sample& s : render("continuous", 24, 8, 2)) {
    const auto a = virtual_model().estimate(s.frame, s.camera, s.box);
    const auto b = v->estimate(s.frame, s.camera, s.box);
    const auto c = model().estimate(s.frame, s.camera, s.box);
    const auto d = r->estimate(s.frame, s.camera, s.box);
    ASSERT_TRUE(a && b && c && d);
    EXPECT_EQ(a->orientation_deg, b->orientation_deg);
    EXPECT_EQ(c->orientation_deg, d->orientation_deg);
    differ += a->orientation_deg != c->orientation_deg;
  }
  EXPECT_GT(differ, 0) << "the two crop sources gave the same estimates";
}

TEST_F(HogRegressorTest, AVirtualCameraModelEstimatesABoxCutByTheImageBorder) {
  // A box beyond the image's left edge: the crop's samples outside the source are marked as
  // such (background, +coarse_range_m), as the range crop's are, not read as holes.
  const Sample s = render("static", 21, 6).back();
  const int shift = static_cast<int>(s.box.x + 0.3 * s.box.w);
  DepthFrame cut = s.frame;
  cut.depth = cv::Mat(s.frame.depth.size(), s.frame.depth.type(), cv::Scalar(0));
  s.frame.depth.colRange(shift, s.frame.depth.cols)
      .copyTo(cut.depth.colRange(0, cut.depth.cols - shift));
  const Box box{0.0, s.box.y, s.box.right() - shift, s.box.h};
  const auto e = virtual_model().estimate(cut, s.camera, box);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->truncated);
  EXPECT_GE(e->std_deg, 30.0);
}

TEST_F(HogRegressorTest, ABoxAtTheImageBorderWidensTheUncertainty) {
  // The same model without widening, to compare with.
  TempDir dir;
  model().save(dir.file("m.model"));
  HogRegressorParams plain;
  plain.truncated_std_factor = 1.0;
  plain.truncated_min_std_deg = 0.0;
  const auto unwidened = HogRegressor::load(dir.file("m.model"), plain);

  const Sample s = render("static", 21, 6).back();  // facing the camera at 1.5 m
  const auto inside = model().estimate(s.frame, s.camera, s.box);
  ASSERT_TRUE(inside);
  EXPECT_FALSE(inside->truncated);
  EXPECT_EQ(inside->std_deg, unwidened->estimate(s.frame, s.camera, s.box)->std_deg);
  // Shift the picture so the person's left part leaves the image; the clipped box touches the
  // left border.
  const int shift = static_cast<int>(s.box.x + 0.3 * s.box.w);
  DepthFrame cut = s.frame;
  cut.depth = cv::Mat(s.frame.depth.size(), s.frame.depth.type(), cv::Scalar(0));  // new buffer
  s.frame.depth.colRange(shift, s.frame.depth.cols)
      .copyTo(cut.depth.colRange(0, cut.depth.cols - shift));
  const Box box{0.0, s.box.y, s.box.right() - shift, s.box.h};
  const auto e = model().estimate(cut, s.camera, box);
  const auto u = unwidened->estimate(cut, s.camera, box);
  ASSERT_TRUE(e && u);
  EXPECT_TRUE(e->truncated);
  EXPECT_EQ(e->orientation_deg, u->orientation_deg);
  EXPECT_DOUBLE_EQ(e->std_deg, std::min(180.0, std::max(30.0, 3.0 * u->std_deg)));
  EXPECT_GE(e->std_deg, 30.0);

  // A band without depth at the side of the view (a Kinect's) cuts the person the same way; the
  // band at the top, which this near subject's head reaches (box top above row 34), does not.
  ASSERT_LT(s.box.y, 34.0);
  DepthFrame band = s.frame;
  band.depth = s.frame.depth.clone();
  band.depth.colRange(0, shift).setTo(0);
  const Box seen{static_cast<double>(shift), s.box.y, s.box.right() - shift, s.box.h};
  const auto b = model().estimate(band, s.camera, seen);
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->truncated);
  EXPECT_GE(b->std_deg, 30.0);
}

TEST_F(HogRegressorTest, SavesAndLoadsTheSameModel) {
  EXPECT_EQ(basis_model().support_vectors(), kBasis);
  for (const HogRegressor* m : {&model(), &basis_model()}) {
    SCOPED_TRACE(name_of(*m));
    TempDir dir;
    m->save(dir.file("a.model"));
    const auto loaded = HogRegressor::load(dir.file("a.model"));
    EXPECT_EQ(loaded->support_vectors(), m->support_vectors());
    EXPECT_EQ(loaded->feature_count(), m->feature_count());
    EXPECT_EQ(loaded->params().layout, m->params().layout);
    loaded->save(dir.file("b.model"));
    EXPECT_EQ(read_file(dir.file("a.model")), read_file(dir.file("b.model")));
    for (const Sample& s : render("continuous", 24, 8, 2)) {
      const auto a = m->estimate(s.frame, s.camera, s.box);
      const auto b = loaded->estimate(s.frame, s.camera, s.box);
      ASSERT_TRUE(a && b);
      EXPECT_EQ(a->orientation_deg, b->orientation_deg);
      EXPECT_EQ(a->std_deg, b->std_deg);
    }
  }
}

TEST_F(HogRegressorTest, RefusesBadModelFiles) {
  TempDir dir;
  const std::string good = dir.file("good.model");
  model().save(good);
  const std::string text = read_file(good);
  auto expect_refused = [&](const std::string& name, const std::string& content,
                            const std::string& reason) {
    const std::string path = dir.file(name);
    write_file(path, content);
    try {
      HogRegressor::load(path);
      ADD_FAILURE() << name << " was accepted";
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(e.reason().find(reason), std::string::npos) << name << ": " << e.reason();
    }
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  expect_refused("magic.model", replaced("orient-orientation-hog", "orient-detector"),
                 "not an orient HOG orientation model");
  expect_refused("version.model", replaced("version 2", "version 1"), "version");
  const std::string count = "support_vectors " + std::to_string(model().support_vectors());
  expect_refused("none.model", replaced(count, "support_vectors 0"), "no support vectors");
  expect_refused(
      "count.model",
      replaced(count, "support_vectors " + std::to_string(model().support_vectors() + 1)),
      "section support-vectors holds");
  expect_refused("gamma.model", replaced("\ngamma ", "\ngamma -"), "gamma");
  expect_refused("layout.model", replaced("coarse 12 12", "coarse 4 4"), "features");
  expect_refused("params.model", replaced("cell 8", "cell 7"), "layout");
  expect_refused("target.model",
                 replaced("target sin_cos_of_ray_relative_angle", "target sin_cos_of_yaw"),
                 "unknown target");
  expect_refused("truncated.model", text.substr(0, text.size() / 2), "");
  std::string corrupt = text;
  corrupt[corrupt.size() - 100] = corrupt[corrupt.size() - 100] == '1' ? '2' : '1';
  expect_refused("corrupt.model", corrupt, "");
  EXPECT_THROW(HogRegressor::load(dir.file("missing.model")), BadInput);
}

TEST_F(HogRegressorTest, NoDepthIsNoEstimateAndAWrongSizeIsBadInput) {
  const Sample s = render("static", 21, 1).front();
  DepthFrame empty = s.frame;
  empty.depth = cv::Mat(s.frame.depth.size(), s.frame.depth.type(), cv::Scalar(0));
  EXPECT_FALSE(model().estimate(empty, s.camera, s.box));
  EXPECT_FALSE(model().estimate(s.frame, s.camera, Box{-500, -500, 100, 150}));
  DepthFrame small = s.frame;
  small.depth = cv::Mat::zeros(240, 320, s.frame.depth.type());
  EXPECT_THROW(model().estimate(small, s.camera, s.box), BadInput);
  EXPECT_EQ(model().name(), "hog-svr");
}

TEST(HogRegressorParams, ValidateNamesTheField) {
  HogRegressorParams p;
  EXPECT_NO_THROW(p.validate());
  p.coarse_cols = 0;
  EXPECT_THROW(
      {
        try {
          p.validate();
        } catch (const InvalidParams& e) {
          EXPECT_NE(std::string(e.what()).find("coarse_cols"), std::string::npos);
          throw;
        }
      },
      InvalidParams);
  p = {};
  p.layout.cell_px = 7;
  EXPECT_THROW(p.validate(), InvalidParams);
  p = {};
  p.truncated_std_factor = 0.5;
  EXPECT_THROW(p.validate(), InvalidParams);
  p = {};
  p.ridge = 0.0;
  EXPECT_THROW(p.validate(), InvalidParams);
  // The virtual camera's square crop is as tall as the window: a wider window does not fit.
  p = {};
  p.virtual_camera = true;
  EXPECT_NO_THROW(p.validate());
  p.layout.window_width_px = 64;
  EXPECT_NO_THROW(p.layout.validate());
  try {
    p.validate();
    ADD_FAILURE() << "a 64x56 window was accepted with the virtual camera";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("virtual_camera"), std::string::npos) << e.what();
  }
}

TEST(HogRegressorTrain, RefusesTooFewBoxes) {
  const std::vector<Sample> few = render("continuous", 101, 3);
  EXPECT_THROW(HogRegressor::train({}, few.size(), loader_of(few)), InvalidParams);
}

}  // namespace
}  // namespace orient
