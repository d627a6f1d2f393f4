// Frame-level robustness of the whole pipeline (issue 8, docs/reliability.md): hostile or
// degenerate frames through Pipeline with the shipped models. Each case must neither crash nor
// throw (except the documented BadInput for unsanitised float depth) and every output must be
// finite and in range; where the right answer is known ("nobody") it is checked too.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/model_file.hpp"
#include "orient/dataset.hpp"
#include "orient/error.hpp"
#include "orient/pipeline.hpp"
#include "orient/sim/body.hpp"
#include "orient/sim/render.hpp"
#include "orient/sim/scenario.hpp"
#include "support/diamond_walk.hpp"
#include "orient/sim/sensor.hpp"
#include "support/temp_dir.hpp"

namespace orient {
namespace {

const std::string kModels = std::string(ORIENT_SOURCE_DIR) + "/models/";

std::unique_ptr<Pipeline> make_pipeline(const Camera& camera) {
  return Pipeline::create({}, camera, DetectorModel::load(kModels + "detector.model"),
                          load_orientation_model(kModels + "orientation.model"));
}

void expect_angle(const std::optional<double>& a, const char* field) {
  if (!a) return;
  EXPECT_TRUE(std::isfinite(*a) && *a > -180.0 && *a <= 180.0) << field << " = " << *a;
}

void expect_non_negative(const std::optional<double>& v, const char* field) {
  if (!v) return;
  EXPECT_TRUE(std::isfinite(*v) && *v >= 0.0) << field << " = " << *v;
}

/// The sanity every output must have, whatever the frame: finite numbers, angles in the
/// contract's (-180, 180], non-negative spreads and speeds, boxes on the image.
void expect_sane(const PipelineStep& step, const Camera& camera) {
  const double w = camera.pinhole.width, h = camera.pinhole.height;
  for (const Detection& d : step.detections) {
    EXPECT_TRUE(std::isfinite(d.score) && std::isfinite(d.depth_m));
    EXPECT_TRUE(d.box.w > 0.0 && d.box.h > 0.0 && std::isfinite(d.box.x) && std::isfinite(d.box.y));
  }
  EXPECT_LE(step.result.persons.size(), 64u);
  for (const PersonEstimate& p : step.result.persons) {
    SCOPED_TRACE("track " + std::to_string(p.track_id));
    EXPECT_TRUE(p.position_m.allFinite());
    EXPECT_GT(p.position_m.y(), 0.0) << "a person is ahead of the camera";
    EXPECT_TRUE(std::isfinite(p.bbox.x) && std::isfinite(p.bbox.y) && p.bbox.w >= 0.0 &&
                p.bbox.h >= 0.0);
    EXPECT_LT(p.bbox.x, w);
    EXPECT_LT(p.bbox.y, h);
    EXPECT_GT(p.bbox.x + p.bbox.w, 0.0);
    EXPECT_GT(p.bbox.y + p.bbox.h, 0.0);
    expect_angle(p.orientation_deg, "orientation_deg");
    expect_angle(p.measured_orientation_deg, "measured_orientation_deg");
    expect_angle(p.walking_direction_deg, "walking_direction_deg");
    expect_non_negative(p.orientation_std_deg, "orientation_std_deg");
    expect_non_negative(p.speed_mps, "speed_mps");
  }
}

DepthFrame frame_of(const cv::Mat& depth, int number, const Camera& camera) {
  DepthFrame f;
  f.number = number;
  f.timestamp_s = number / camera.fps;
  f.depth = depth;
  f.depth_scale = camera.depth_scale;
  return f;
}

/// Runs `frames` through a fresh pipeline, checks every step and returns the steps.
std::vector<PipelineStep> run(const Camera& camera, const std::vector<DepthFrame>& frames) {
  const auto pipeline = make_pipeline(camera);
  std::vector<PipelineStep> steps;
  for (const DepthFrame& f : frames) {
    SCOPED_TRACE("frame " + std::to_string(f.number));
    steps.push_back(pipeline->process(f));
    expect_sane(steps.back(), camera);
  }
  return steps;
}

std::size_t confirmed(const std::vector<PipelineStep>& steps) {
  std::size_t n = 0;
  for (const PipelineStep& s : steps) n += s.result.persons.size();
  return n;
}

std::size_t most_persons(const std::vector<PipelineStep>& steps) {
  std::size_t n = 0;
  for (const PipelineStep& s : steps) n = std::max(n, s.result.persons.size());
  return n;
}

// ---- synthetic worlds -------------------------------------------------------------------------

/// A camera `height_m` above the floor of G (= W), pitched down by pitch_deg, 640x480, f = 525.
Camera sim_camera(double height_m, double pitch_deg) {
  Camera c;
  c.ground.height_m = height_m;
  c.ground.pitch_deg = pitch_deg;
  c.height_given = true;
  return c;
}

/// A room: the floor and a wall `wall_m` ahead of the camera.
sim::Solids room(double wall_m) {
  sim::Primitive floor;
  floor.shape = sim::Shape::plane;
  sim::Primitive wall = floor;
  wall.p0 = Eigen::Vector3d(0.0, wall_m, 0.0);
  wall.axes << 1, 0, 0,  //
      0, 0, -1,          //
      0, 1, 0;           // normal (column 2) towards the camera
  return {floor, wall};
}

/// Adds person `id` standing at (x, y) in G facing the camera turned by yaw_offset_deg.
void add_person(sim::Solids& solids, std::mt19937_64& rng, int id, double x, double y,
                double yaw_offset_deg = 0.0) {
  const sim::Subject s = sim::random_subject(rng);
  sim::BodyState state;
  state.floor_xy = Eigen::Vector2d(x, y);
  state.yaw_deg = -90.0 + yaw_offset_deg;  // psi = -90: facing a camera at G's origin
  state.pose = sim::rest_pose(s);
  const sim::Solids body = sim::body_solids(s, state, id);
  solids.insert(solids.end(), body.begin(), body.end());
}

/// `count` Kinect v1 frames of the static `solids` (fresh sensor noise each), 16-bit millimetres.
std::vector<DepthFrame> render(const sim::Solids& solids, const Camera& camera, int count) {
  const auto renderer = sim::Renderer::create();
  const auto sensor = sim::SensorModel::create(sim::SensorParams::kinect1());
  const sim::RenderedFrame r =
      renderer->render(solids, camera.pinhole, camera.ground.ground_from_camera());
  std::vector<DepthFrame> frames;
  for (int i = 0; i < count; ++i) {
    DepthFrame f = frame_of(sensor->apply(r, camera.pinhole, 100 + i), i, camera);
    f.depth = quantize_depth(f, camera.depth_scale);
    frames.push_back(f);
  }
  return frames;
}

// ---- hostile frames ---------------------------------------------------------------------------

TEST(Robustness, AllZeroFramesFindNobody) {
  const Camera camera;
  std::vector<DepthFrame> frames;
  for (int i = 0; i < 8; ++i)
    frames.push_back(frame_of(cv::Mat::zeros(480, 640, CV_16UC1), i, camera));
  const auto steps = run(camera, frames);
  for (const PipelineStep& s : steps) {
    EXPECT_TRUE(s.detections.empty());
    EXPECT_TRUE(s.result.persons.empty());
  }
}

TEST(Robustness, UniformNoiseFramesAreSane) {
  const Camera camera;
  cv::RNG rng(8);
  std::vector<DepthFrame> frames;
  for (int i = 0; i < 8; ++i) {
    cv::Mat noise(480, 640, CV_16UC1);
    // Even frames: the whole 16-bit range; odd: only readings 0.5..8 m (what a sensor reports).
    if (i % 2 == 0)
      rng.fill(noise, cv::RNG::UNIFORM, 0, 65536);
    else
      rng.fill(noise, cv::RNG::UNIFORM, 500, 8000);
    frames.push_back(frame_of(noise, i, camera));
  }
  const auto steps = run(camera, frames);
  EXPECT_EQ(confirmed(steps), 0u) << "noise holds no person";
}

TEST(Robustness, DepthAtTheSixteenBitMaximum) {
  const Camera camera;
  std::vector<DepthFrame> frames;
  for (int i = 0; i < 6; ++i)
    frames.push_back(frame_of(cv::Mat(480, 640, CV_16UC1, cv::Scalar(65535)), i, camera));
  // A person before a background at 65.535 m: the wall behind and every hole at the maximum.
  sim::Solids solids = room(6.0);
  std::mt19937_64 rng(3);
  add_person(solids, rng, 1, 0.0, 2.0);
  for (DepthFrame& f : render(solids, camera, 6)) {
    f.depth.setTo(65535, (f.depth == 0) | (f.depth > 5000));
    f.number += 6;
    f.timestamp_s = f.number / camera.fps;
    frames.push_back(f);
  }
  const auto steps = run(camera, frames);
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(steps[i].result.persons.empty());
  EXPECT_GE(confirmed(steps), 1u) << "the person before the saturated background is found";
}

TEST(Robustness, NanAndInfInFloatDepth) {
  const auto scenario = test_support::diamond_walk(150);
  const Camera& camera = scenario->camera();
  const auto pipeline = make_pipeline(camera);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> col(0, 639), row(0, 479);
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity(), -1.0f};
  std::size_t persons = 0;
  for (int i = 25; i < 45; ++i) {
    DepthFrame f = scenario->render(i).frame;
    cv::Mat metres = f.metres();
    for (int k = 0; k < 20000; ++k) metres.at<float>(row(rng), col(rng)) = bad[k % 4];
    metres.row(0).setTo(std::numeric_limits<float>::quiet_NaN());  // a whole row lost
    f.depth = metres;
    EXPECT_THROW(pipeline->process(f), BadInput) << "unsanitised float depth is refused";
    int replaced = 0;
    f.depth = sanitize_float_depth(metres, &replaced);
    EXPECT_GE(replaced, 640);
    const PipelineStep step = pipeline->process(f);
    expect_sane(step, camera);
    persons += step.result.persons.size();
  }
  EXPECT_GE(persons, 5u) << "the walker is still found through the holes";
}

TEST(Robustness, PersonFillingTheFrame) {
  const Camera camera = sim_camera(1.2, 0.0);
  sim::Solids solids = room(4.0);
  std::mt19937_64 rng(11);
  add_person(solids, rng, 1, 0.0, 0.4 + 0.13);  // chest surface about 0.4 m from the lens
  const std::vector<DepthFrame> frames = render(solids, camera, 8);
  EXPECT_GT(cv::countNonZero(frames[0].depth == 0), 640 * 480 / 4)
      << "most of the person is nearer than the sensor's range";
  run(camera, frames);
}

TEST(Robustness, ThirtyPeopleInView) {
  const Camera camera = sim_camera(2.2, 15.0);
  sim::Solids solids = room(12.0);
  std::mt19937_64 rng(30);
  std::uniform_real_distribution<double> yaw(-180.0, 180.0);
  std::vector<Eigen::Vector2d> placed;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) {
      placed.emplace_back(-2.5 + c * 1.0 + (r % 2) * 0.5, 2.5 + r * 1.2);
      add_person(solids, rng, static_cast<int>(placed.size()), placed.back().x(), placed.back().y(),
                 yaw(rng));
    }
  const auto steps = run(camera, render(solids, camera, 8));
  // Measured: 3-6 detections per frame, 3 confirmed tracks (the crowd hides most bodies).
  EXPECT_GE(most_persons(steps), 2u) << "a crowd: some of the people are found";
  for (const PersonEstimate& p : steps.back().result.persons) {
    double nearest = 1e9;
    for (const Eigen::Vector2d& q : placed)
      nearest = std::min(nearest, (p.position_m.head<2>() - q).norm());
    EXPECT_LT(nearest, 0.5) << "track " << p.track_id << " is one of the people";
  }
}

TEST(Robustness, CameraPointedAtTheFloorOrCeiling) {
  // orient's pitch is positive looking down: +80 sees the floor (and the feet of a person 1 m
  // ahead), -80 looks up at the ceiling (here: nothing, the room has no ceiling).
  for (const double pitch : {80.0, -80.0}) {
    SCOPED_TRACE("pitch " + std::to_string(pitch));
    const Camera camera = sim_camera(1.2, pitch);
    sim::Solids solids = room(5.0);
    std::mt19937_64 rng(80);
    add_person(solids, rng, 1, 0.2, 1.0);
    const auto steps = run(camera, render(solids, camera, 6));
    if (pitch < 0.0) {
      for (const PipelineStep& s : steps) EXPECT_TRUE(s.result.persons.empty());
    }
  }
}

// ---- inputs the fuzz targets (fuzz/) found ----------------------------------------------------

std::string write_file(const test_support::TempDir& dir, const std::string& text) {
  const std::string path = dir.file("camera.yaml");
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(Robustness, CameraYamlThatOpenCvNeverFinishesIsBadInput) {
  // OpenCV 4.6's FileStorage loops forever on this (an indented first key, then a block
  // sequence): the file must not reach it.
  test_support::TempDir dir;
  EXPECT_THROW(read_camera_yaml(write_file(dir, "%YAML:1.0\n n: 1\nd:\n- 1\n")), BadInput);
  // And on this one (fuzz/corpus/camera_yaml/regression_opencv_hang2.yaml, ASCII-fied).
  EXPECT_THROW(read_camera_yaml(write_file(
                   dir, "%YAML:1.0xi%YA\n\n\n\n\n---------xx_@BGx6--ML:----x\n-----\n\n-")),
               BadInput);
}

TEST(Robustness, CameraYamlOnWhichOpenCvThrowsLengthErrorIsBadInput) {
  test_support::TempDir dir;
  const std::string text =
      "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
      "   rows: 3\n   cols: 3\n   : dtd\n   data: [ 525., 0., 319.5, 0., 525., 2391\n"
      "   cols: 5\n   dt: d\n   data: [ 0.1, -0.2, 0., 0., 0.05 ]\ndepth_scale: 0.001\n";
  try {
    read_camera_yaml(write_file(dir, text));
    FAIL() << "a damaged camera.yaml was read";
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), dir.file("camera.yaml"));
  }
}

TEST(Robustness, LibsvmPayloadsThatLibsvmMisreadsAreBadInput) {
  const std::string header = "svm_type c_svc\nkernel_type linear\nnr_class 2\ntotal_sv 1\n";
  const std::string good = header + "rho 0.5\nlabel 1 -1\nnr_sv 1 0\nSV\n1 1:0.1 2:-0.2\n";
  EXPECT_NE(detail::svm_model_from_text(good, "m"), nullptr);
  // libsvm would allocate nr_sv with an uninitialised nr_class, read past the SV list, parse a
  // null token or keep a NaN.
  for (const std::string& bad :
       {"nr_sv 1 0\n" + good, header + "rho 0.5\nrho 0.5\nlabel 1 -1\nnr_sv 1 0\nSV\n1 1:1\n",
        header + "rho 0.5\nlabel 1 -1\nnr_sv 1 0\nSV\n",
        header + "rho 0.5\nlabel 1 -1\nnr_sv 1 0\nSV\n1 1:0.1 2\n",
        header + "rho 0.5\nlabel 1 -1\nnr_sv 2 0\nSV\n1 1:0.1\n",
        header + "rho nan\nlabel 1 -1\nnr_sv 1 0\nSV\n1 1:0.1\n",
        header + "rho 0.5\nlabel 1 -1\nnr_sv 1 0\nSV\n1 2:0.1 1:0.2\n"}) {
    SCOPED_TRACE(bad);
    try {
      detail::svm_model_from_text(bad, "m.model");
      FAIL() << "libsvm was given a payload it misreads";
    } catch (const BadInput& e) {
      EXPECT_EQ(e.file(), "m.model");
      EXPECT_NE(e.reason().find("libsvm payload line"), std::string::npos) << e.reason();
    }
  }
}

}  // namespace
}  // namespace orient
