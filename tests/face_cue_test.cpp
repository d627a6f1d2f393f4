#include "orient/face_cue.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"

namespace orient {
namespace {

constexpr const char* kDefaultCascade =
    "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";

// The static scenario (docs/simulator.md): frame = subject * 48 + distance * 12 + class, the
// distances 1.5, 2, 2.5, 3 m, class c the angle -150 + 30 c; one person, fully in view.
constexpr int kSubjects = 6, kDistances = 4;
int static_index(int subject, int distance, int cls) {
  return subject * kDistances * kNumOrientationClasses + distance * kNumOrientationClasses + cls;
}

class FaceCueTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::ifstream(kDefaultCascade).good()) return;
    sim::ScenarioParams p;
    p.name = "static";
    p.colour = true;
    scenario_ = sim::Scenario::create(p);
    cue_ = FaceCue::create();
  }
  static void TearDownTestSuite() {
    scenario_.reset();
    cue_.reset();
  }
  void SetUp() override {
    if (!cue_) GTEST_SKIP() << kDefaultCascade << " is missing (package opencv-data)";
  }
  static sim::SimFrame frame(int index) { return scenario_->render(index); }
  static Box box(const sim::SimFrame& f) { return f.label.persons.at(0).bbox.value(); }

  static inline std::unique_ptr<sim::Scenario> scenario_;
  static inline std::unique_ptr<FaceCue> cue_;
};

// The static protocol (000 section 4.3: 12 orientations x 4 distances, 6 subjects), rendered
// once: found faces lie in the top of the box; a face is found facing the camera at 1.5-2.5 m,
// never with the back turned. Prints the hit table of docs/orientation-tracking.md.
TEST_F(FaceCueTest, HitRateOverTheStaticProtocol) {
  int hits[kNumOrientationClasses][kDistances] = {};
  for (int c = 0; c < kNumOrientationClasses; ++c)
    for (int s = 0; s < kSubjects; ++s)
      for (int d = 0; d < kDistances; ++d) {
        const sim::SimFrame f = frame(static_index(s, d, c));
        ASSERT_EQ(f.label.persons.size(), 1u);
        ASSERT_LT(abs_diff_deg(f.label.persons[0].orientation_deg.value(), class_angle_deg(c)),
                  10.0);
        const Box b = box(f);
        const std::optional<FaceCueResult> r = cue_->detect(f.frame, b);
        ASSERT_TRUE(r);
        EXPECT_EQ(cue_->facing_camera(f.frame, b), std::optional<bool>(r->face_found));
        if (!r->face_found) {
          EXPECT_TRUE(r->face.empty());
          continue;
        }
        ++hits[c][d];
        // In the top of the box, about a fifth of its height across.
        EXPECT_GE(r->face.x, b.x - 1.0);
        EXPECT_LE(r->face.right(), b.right() + 1.0);
        EXPECT_GE(r->face.y, b.y - 1.0);
        EXPECT_LE(r->face.bottom(), b.y + 0.4 * b.h);
        EXPECT_GT(r->face.h, 0.1 * b.h);
        EXPECT_LT(r->face.h, 0.4 * b.h);
      }
  std::printf("face cue hits (static scenario, seed 1, %d subjects) per alpha:\n", kSubjects);
  std::printf("  alpha  1.5m 2.0m 2.5m 3.0m  all\n");
  int at[kNumOrientationClasses] = {};
  for (int c = 0; c < kNumOrientationClasses; ++c) {
    std::printf("  %5.0f", class_angle_deg(c));
    for (int d = 0; d < kDistances; ++d) {
      std::printf("  %d/%d", hits[c][d], kSubjects);
      at[c] += hits[c][d];
    }
    std::printf("  %3.0f %%\n", 100.0 * at[c] / (kSubjects * kDistances));
  }
  const int front = orientation_class(0.0);
  EXPECT_GE(hits[front][0] + hits[front][1] + hits[front][2], 0.8 * 3 * kSubjects);
  for (double back : {180.0, 150.0, -150.0, 120.0, -120.0})
    EXPECT_EQ(at[orientation_class(back)], 0) << "a face with the back turned, alpha " << back;
  EXPECT_LE(at[orientation_class(90.0)], at[front]);
  EXPECT_LE(at[orientation_class(-90.0)], at[front]);
}

TEST_F(FaceCueTest, EmptyWithoutAColourFrameOrOutsideTheImage) {
  const sim::SimFrame f = frame(static_index(0, 0, orientation_class(0.0)));
  DepthFrame depth_only = f.frame;
  depth_only.colour = cv::Mat();
  EXPECT_FALSE(cue_->detect(depth_only, box(f)));
  EXPECT_FALSE(cue_->facing_camera(depth_only, box(f)));
  EXPECT_FALSE(cue_->detect(f.frame, Box{-500.0, -500.0, 100.0, 200.0}));
  EXPECT_FALSE(cue_->detect(f.frame, Box{}));
}

TEST_F(FaceCueTest, AColourFrameOfTheWrongKindIsBadInput) {
  const sim::SimFrame f = frame(static_index(0, 0, orientation_class(0.0)));
  DepthFrame grey = f.frame;
  grey.colour = cv::Mat(f.frame.depth.size(), CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(cue_->detect(grey, box(f)), BadInput);
  DepthFrame small = f.frame;
  small.colour = cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(cue_->detect(small, box(f)), BadInput);
  Box nan_box = box(f);
  nan_box.w = std::nan("");
  EXPECT_THROW(cue_->detect(f.frame, nan_box), BadInput);
}

TEST(FaceCue, FindsTheDefaultCascadeOrNamesThePath) {
  if (!std::ifstream(kDefaultCascade).good()) GTEST_SKIP() << "package opencv-data missing";
  EXPECT_EQ(FaceCue::create()->cascade_path(), kDefaultCascade);
  FaceCueParams p;
  p.cascade_path = "/nonexistent/haarcascade.xml";
  try {
    FaceCue::create(p);
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), p.cascade_path);
  }
  p.cascade_path = ORIENT_SOURCE_DIR "/CMakeLists.txt";  // exists, but is no cascade
  EXPECT_THROW(FaceCue::create(p), BadInput);
}

TEST(FaceCueParams, ValidateNamesTheField) {
  const auto expect_invalid = [](FaceCueParams p, const std::string& field) {
    try {
      p.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidParams& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  FaceCueParams p;
  EXPECT_NO_THROW(p.validate());
  p.head_bottom_rel = 0.0;
  expect_invalid(p, "head_bottom_rel");
  p = {};
  p.max_face_rel = p.min_face_rel;
  expect_invalid(p, "max_face_rel");
  p = {};
  p.scale_factor = 1.0;
  expect_invalid(p, "scale_factor");
  p = {};
  p.min_neighbours = -1;
  expect_invalid(p, "min_neighbours");
  p = {};
  p.min_face_px = 0.0;
  expect_invalid(p, "min_face_px");
}

}  // namespace
}  // namespace orient
