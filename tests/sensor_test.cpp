#include "orient/sim/sensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

const PinholeCamera kCam;  // 640x480, f = 525

/// A rendered frame of planes and boxes, built by hand: depth, albedo and |cos incidence|.
struct Scene {
  RenderedFrame frame;
  explicit Scene(const PinholeCamera& cam = kCam) {
    frame.depth_m = cv::Mat::zeros(cam.height, cam.width, CV_32FC1);
    frame.ir_albedo = cv::Mat::zeros(cam.height, cam.width, CV_32FC1);
    frame.cos_incidence = cv::Mat::zeros(cam.height, cam.width, CV_32FC1);
    frame.owner = cv::Mat::zeros(cam.height, cam.width, CV_16UC1);
  }
  /// A fronto-parallel surface at depth z over `roi` (all of the image by default).
  Scene& wall(double z, float albedo = 0.6f,
              cv::Rect roi = cv::Rect(0, 0, kCam.width, kCam.height)) {
    for (int v = roi.y; v < roi.y + roi.height; ++v) {
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        const double x = (u - kCam.cx) / kCam.fx, y = (v - kCam.cy) / kCam.fy;
        set(u, v, z, albedo, 1.0 / std::sqrt(1.0 + x * x + y * y));
      }
    }
    return *this;
  }
  /// The floor of a level camera height_m above it, nearer than whatever is already drawn.
  Scene& floor(double height_m, float albedo = 0.5f) {
    for (int v = 0; v < kCam.height; ++v) {
      const double y = (v - kCam.cy) / kCam.fy;
      if (y <= 0.0) continue;
      for (int u = 0; u < kCam.width; ++u) {
        const double x = (u - kCam.cx) / kCam.fx, z = height_m / y;
        const float old = frame.depth_m.at<float>(v, u);
        if (old > 0.f && old <= z) continue;
        set(u, v, z, albedo, y / std::sqrt(1.0 + x * x + y * y));
      }
    }
    return *this;
  }
  void set(int u, int v, double z, float albedo, double cos) {
    frame.depth_m.at<float>(v, u) = static_cast<float>(z);
    frame.ir_albedo.at<float>(v, u) = albedo;
    frame.cos_incidence.at<float>(v, u) = static_cast<float>(cos);
  }
};

cv::Mat run(const SensorParams& p, const RenderedFrame& f, std::uint64_t seed = 1) {
  return SensorModel::create(p)->apply(f, kCam, seed);
}

/// Std and mean of the readings inside roi; the share of roi that has a reading.
struct Summary {
  double mean = 0, std = 0, valid = 0;
};
Summary summarise(const cv::Mat& z, cv::Rect roi) {
  const cv::Mat r = z(roi);
  const cv::Mat ok = r > 0.f;
  cv::Scalar mean, std;
  cv::meanStdDev(r, mean, std, ok);
  return {mean[0], std[0], cv::countNonZero(ok) / static_cast<double>(roi.area())};
}

const cv::Rect kCentre(220, 140, 200, 200);

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

/// Per row of the box's rows, the run of no reading just left (or right) of the box's readings.
double median_band(const cv::Mat& z, int box_u0, int box_u1, int v0, int v1, float z_split,
                   bool left) {
  std::vector<double> widths;
  for (int v = v0; v < v1; ++v) {
    const float* r = z.ptr<float>(v);
    int u = left ? box_u0 + 8 : box_u1 - 8;  // inside the box
    const int dir = left ? -1 : 1;
    while (u > 0 && u < z.cols - 1 && r[u + dir] > 0.f && r[u + dir] < z_split) u += dir;
    int n = 0;
    for (u += dir; u > 0 && u < z.cols - 1 && r[u] == 0.f; u += dir) ++n;
    widths.push_back(n);
  }
  return median(widths);
}

// ---- names and parameters ----

TEST(SensorKind, ParsesEveryNameAndBack) {
  for (const SensorKind k :
       {SensorKind::ideal, SensorKind::kinect1, SensorKind::tof, SensorKind::stereo}) {
    EXPECT_EQ(parse_sensor_kind(to_string(k)), k);
  }
  EXPECT_EQ(parse_sensor_kind("kinect1"), SensorKind::kinect1);
}

TEST(SensorKind, UnknownNameListsTheValidOnes) {
  try {
    parse_sensor_kind("kinect3");
    FAIL() << "accepted an unknown sensor";
  } catch (const InvalidParams& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("kinect3"), std::string::npos);
    for (const char* name : {"ideal", "kinect1", "tof", "stereo"}) {
      EXPECT_NE(msg.find(name), std::string::npos) << name;
    }
  }
  EXPECT_THROW(parse_sensor_kind(""), InvalidParams);
  EXPECT_THROW(parse_sensor_kind("Kinect1"), InvalidParams);
}

TEST(SensorParams, PresetsAreValidAndOfTheirKind) {
  EXPECT_EQ(SensorParams::ideal().kind, SensorKind::ideal);
  EXPECT_EQ(SensorParams::kinect1().kind, SensorKind::kinect1);
  EXPECT_EQ(SensorParams::tof().kind, SensorKind::tof);
  EXPECT_EQ(SensorParams::stereo().kind, SensorKind::stereo);
  for (const auto& p : {SensorParams::ideal(), SensorParams::kinect1(), SensorParams::tof(),
                        SensorParams::stereo()}) {
    EXPECT_NO_THROW(p.validate());
    EXPECT_EQ(SensorModel::create(p)->params().kind, p.kind);
  }
}

void expect_field_named(SensorParams p, const std::string& field) {
  try {
    p.validate();
    ADD_FAILURE() << field << ": bad value accepted";
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
  EXPECT_THROW(SensorModel::create(p), InvalidParams) << field;
}

TEST(SensorParams, ValidateNamesTheBadField) {
  SensorParams p;
  p.min_range_m = -1;
  expect_field_named(p, "min_range_m");
  p = {};
  p.max_range_m = 0.2;  // below min_range_m
  expect_field_named(p, "max_range_m");
  p = {};
  p.baseline_m = 0.0;
  expect_field_named(p, "baseline_m");
  p = {};
  p.registration_offset_m = 0.1;
  expect_field_named(p, "registration_offset_m");
  p = {};
  p.signal_high = p.signal_low / 2;
  expect_field_named(p, "signal_high");
  p = {};
  p.fatten_jitter_px = 2.0;
  expect_field_named(p, "fatten_jitter_px");
  p = {};
  p.edge_hole_prob = 1.5;
  expect_field_named(p, "edge_hole_prob");
  p = {};
  p.border_top_px = -1;
  expect_field_named(p, "border_top_px");
  p = SensorParams::tof();
  p.tof_sigma0_m = -0.01;
  expect_field_named(p, "tof_sigma0_m");
  p = SensorParams::tof();  // positive at both range ends, negative at 2 m
  p.tof_sigma0_m = 0.001;
  p.tof_sigma1_m = -0.002;
  p.tof_sigma2_m = 0.0005;
  expect_field_named(p, "tof_sigma0_m");
  p = {};
  p.disparity_noise_px = std::nan("");
  expect_field_named(p, "disparity_noise_px");
  p = {};
  p.disparity_focal_px = -1.0;
  expect_field_named(p, "disparity_focal_px");
  p = {};
  p.edge_disparity_px = 0.0;
  expect_field_named(p, "edge_disparity_px");
}

// ---- every model ----

TEST(IdealSensor, ReturnsTheTrueDepth) {
  Scene s;
  s.wall(3.0).wall(1.2, 0.3f, cv::Rect(100, 100, 50, 80));
  s.frame.depth_m(cv::Rect(0, 0, 20, 480)).setTo(0.f);  // nothing hit
  s.frame.depth_m.at<float>(5, 300) = 120.f;            // very far
  const cv::Mat z = run(SensorParams::ideal(), s.frame);
  ASSERT_EQ(z.type(), CV_32FC1);
  EXPECT_EQ(cv::norm(z, s.frame.depth_m, cv::NORM_INF), 0.0);
  EXPECT_NE(z.data, s.frame.depth_m.data);
  // It needs nothing but depth.
  RenderedFrame depth_only;
  depth_only.depth_m = s.frame.depth_m;
  EXPECT_EQ(cv::norm(run(SensorParams::ideal(), depth_only), s.frame.depth_m, cv::NORM_INF), 0.0);
}

TEST(SensorModel, RejectsFramesThatDoNotFit) {
  Scene s;
  s.wall(2.0);
  for (const auto& p : {SensorParams::ideal(), SensorParams::kinect1(), SensorParams::tof(),
                        SensorParams::stereo()}) {
    const auto model = SensorModel::create(p);
    PinholeCamera small = kCam;
    small.width = 320;
    EXPECT_THROW(model->apply(s.frame, small, 1), BadInput) << to_string(p.kind);
    RenderedFrame wrong_type = s.frame;
    s.frame.depth_m.convertTo(wrong_type.depth_m, CV_64F);
    EXPECT_THROW(model->apply(wrong_type, kCam, 1), BadInput) << to_string(p.kind);
    PinholeCamera bad = kCam;
    bad.fx = 0;
    EXPECT_THROW(model->apply(s.frame, bad, 1), InvalidParams) << to_string(p.kind);
    if (p.kind != SensorKind::ideal) {
      RenderedFrame no_albedo = s.frame;
      no_albedo.ir_albedo = cv::Mat();
      EXPECT_THROW(model->apply(no_albedo, kCam, 1), BadInput) << to_string(p.kind);
    }
  }
}

TEST(SensorModel, SameSeedSameImageOtherSeedOtherNoise) {
  Scene s;
  s.wall(3.0).floor(1.0).wall(1.5, 0.5f, cv::Rect(280, 150, 80, 200));
  for (const auto& p : {SensorParams::kinect1(), SensorParams::tof(), SensorParams::stereo()}) {
    const auto model = SensorModel::create(p);
    const cv::Mat a = model->apply(s.frame, kCam, 7);
    const cv::Mat b = model->apply(s.frame, kCam, 7);
    const cv::Mat c = model->apply(s.frame, kCam, 8);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << to_string(p.kind);
    const double differ = cv::countNonZero(a != c) / static_cast<double>(a.total());
    EXPECT_GT(differ, 0.2) << to_string(p.kind);
  }
}

TEST(SensorModel, ConcurrentCallsGiveTheSameImages) {
  Scene s;
  s.wall(3.0).floor(1.0).wall(1.5, 0.5f, cv::Rect(280, 150, 80, 200));
  for (const auto& p : {SensorParams::kinect1(), SensorParams::tof(), SensorParams::stereo()}) {
    const auto model = SensorModel::create(p);
    std::vector<cv::Mat> alone(4), together(4);
    for (int i = 0; i < 4; ++i) alone[i] = model->apply(s.frame, kCam, 10 + i);
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) {
      threads.emplace_back([&, i] { together[i] = model->apply(s.frame, kCam, 10 + i); });
    }
    for (auto& t : threads) t.join();
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(cv::norm(alone[i], together[i], cv::NORM_INF), 0.0) << to_string(p.kind) << i;
    }
  }
}

TEST(SensorModel, NoReadingOutsideTheRange) {
  for (const auto& p : {SensorParams::kinect1(), SensorParams::tof(), SensorParams::stereo()}) {
    Scene near, far;
    near.wall(p.min_range_m * 0.9, 0.9f);
    far.wall(p.max_range_m * 1.15, 0.9f);
    EXPECT_EQ(cv::countNonZero(run(p, near.frame)), 0) << to_string(p.kind);
    EXPECT_EQ(cv::countNonZero(run(p, far.frame)), 0) << to_string(p.kind);
    Scene inside;
    inside.wall(p.min_range_m + 0.3, 0.9f);
    EXPECT_GT(summarise(run(p, inside.frame), kCentre).valid, 0.97) << to_string(p.kind);
  }
  // The tof preset is libfreenect2's 0.5-4.5 m.
  Scene at46;
  at46.wall(4.6, 0.9f);
  EXPECT_EQ(cv::countNonZero(run(SensorParams::tof(), at46.frame)), 0);
}

// ---- kinect1 ----

/// f * b of a disparity sensor's measurement: disparity in pixels = fb / z.
double fb(const SensorParams& p) {
  return (p.disparity_focal_px > 0 ? p.disparity_focal_px : kCam.fx) * std::abs(p.baseline_m);
}

/// The depth std a disparity sensor's parameters predict on a fronto-parallel wall: Gaussian,
/// quantisation and low-frequency disparity errors, through z = f*b/d.
double disparity_sigma_m(const SensorParams& p, double z) {
  const double sd = std::sqrt(p.disparity_noise_px * p.disparity_noise_px +
                              p.disparity_step_px * p.disparity_step_px / 12.0 +
                              p.lowfreq_noise_px * p.lowfreq_noise_px);
  return z * z * sd / fb(p);
}

TEST(Kinect1, NoiseGrowsWithTheSquareOfDepth) {
  const SensorParams p = SensorParams::kinect1();
  // Khoshelham & Elberink 2012 report 1.425e-3 z^2 m (about half a 1/8 px disparity step of the
  // IR camera); the preset gives ~1.5e-3 z^2.
  EXPECT_NEAR(disparity_sigma_m(p, 1.0), 1.45e-3, 0.15e-3);
  for (const double z : {1.0, 2.0, 3.0, 4.0}) {
    Scene s;
    s.wall(z);
    double var = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Summary r = summarise(run(p, s.frame, seed), kCentre);
      EXPECT_GT(r.valid, 0.97) << z;
      EXPECT_NEAR(r.mean, z, 3 * disparity_sigma_m(p, z)) << z;
      var += r.std * r.std / 3;
    }
    EXPECT_NEAR(std::sqrt(var) / disparity_sigma_m(p, z), 1.0, 0.25) << "at " << z << " m";
  }
}

TEST(Kinect1, DepthComesInDisparitySteps) {
  const SensorParams p = SensorParams::kinect1();
  Scene s;
  s.wall(3.0);
  const cv::Mat z = run(p, s.frame);
  std::set<float> values;
  for (int v = kCentre.y; v < kCentre.br().y; ++v) {
    for (int u = kCentre.x; u < kCentre.br().x; ++u) values.insert(z.at<float>(v, u));
  }
  values.erase(0.f);
  ASSERT_GE(values.size(), 3U);
  ASSERT_LE(values.size(), 12U);  // a few levels, not a continuum
  std::vector<double> gaps;
  for (auto it = std::next(values.begin()); it != values.end(); ++it) {
    gaps.push_back(*it - *std::prev(it));
  }
  // dz = z^2 * step / (f * b) = 9 * 0.125 / (580 * 0.075) = 25.9 mm at 3 m.
  EXPECT_NEAR(median(gaps), 9.0 * p.disparity_step_px / fb(p), 1.5e-3);
}

TEST(Kinect1, LowFrequencyErrorIsSpatiallyCorrelated) {
  // Means of 80x80 blocks average the pixel noise away but keep the smooth field.
  const auto block_mean_std = [](const SensorParams& p) {
    Scene s;
    s.wall(2.0);
    std::vector<double> means;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const cv::Mat z = run(p, s.frame, seed);
      for (int v = 40; v + 80 <= 440; v += 80) {
        for (int u = 40; u + 80 <= 600; u += 80) {
          means.push_back(summarise(z, cv::Rect(u, v, 80, 80)).mean);
        }
      }
    }
    double m = 0, s2 = 0;
    for (const double x : means) m += x / means.size();
    for (const double x : means) s2 += (x - m) * (x - m) / means.size();
    return std::sqrt(s2);
  };
  SensorParams p = SensorParams::kinect1();
  const double expected = 4.0 * p.lowfreq_noise_px / fb(p);  // ~2 mm at 2 m
  const double with = block_mean_std(p);
  EXPECT_GT(with, 0.5 * expected);
  EXPECT_LT(with, 1.5 * expected);
  p.lowfreq_noise_px = 0.0;
  const double without = block_mean_std(p);
  EXPECT_LT(without, 0.45 * expected);
  EXPECT_LT(without, 0.5 * with);
}

TEST(Kinect1, ShadowBandLeftOfTheForegroundWithTheGeometricWidth) {
  Scene s;
  s.wall(3.0).wall(1.5, 0.6f, cv::Rect(300, 150, 100, 180));
  const double dinv = 1.0 / 1.5 - 1.0 / 3.0;
  // Raw IR depth, no window effect: exactly the projector's shadow, f*b*(1/z_fg - 1/z_bg).
  SensorParams raw = SensorParams::kinect1();
  raw.registration_offset_m = 0.0;
  raw.fatten_px = raw.fatten_jitter_px = 0.0;
  raw.edge_hole_prob = 0.0;
  const cv::Mat zr = run(raw, s.frame);
  EXPECT_NEAR(median_band(zr, 300, 400, 170, 310, 2.25f, true), kCam.fx * 0.075 * dinv, 1.0);
  EXPECT_LE(median_band(zr, 300, 400, 170, 310, 2.25f, false), 0.0);

  // The preset: registered to the colour camera 25 mm towards the projector, so 2/3 of the band
  // stays left and the IR camera's own occlusion adds 1/3 on the right; the foreground grows
  // about fatten_px into each band.
  const SensorParams p = SensorParams::kinect1();
  std::vector<double> left, right;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const cv::Mat z = run(p, s.frame, seed);
    left.push_back(median_band(z, 300, 400, 170, 310, 2.25f, true));
    right.push_back(median_band(z, 300, 400, 170, 310, 2.25f, false));
  }
  const double shrink = p.fatten_px;
  const double want_left = kCam.fx * (p.baseline_m - p.registration_offset_m) * dinv - shrink;
  const double want_right = kCam.fx * p.registration_offset_m * dinv - shrink;
  EXPECT_NEAR(median(left), want_left, 2.0);
  EXPECT_NEAR(median(right), want_right, 2.0);
  EXPECT_GT(median(left), median(right) + 2.0);

  // A mirrored rig (projector on the left) puts the band on the right.
  raw.baseline_m = -0.075;
  const cv::Mat zm = run(raw, s.frame);
  EXPECT_LE(median_band(zm, 300, 400, 170, 310, 2.25f, true), 0.0);
  EXPECT_NEAR(median_band(zm, 300, 400, 170, 310, 2.25f, false), kCam.fx * 0.075 * dinv, 1.0);
}

TEST(Kinect1, ForegroundIsFattenedAndItsContourRough) {
  Scene s;
  s.wall(3.0).wall(1.5, 0.6f, cv::Rect(300, 150, 100, 180));
  SensorParams p = SensorParams::kinect1();
  p.registration_offset_m = 0.0;
  p.edge_hole_prob = 0.0;
  const cv::Mat z = run(p, s.frame);
  // Right of the box (no shadow there) the foreground reaches past its true edge in most rows,
  // by a varying amount.
  std::vector<double> reach;
  for (int v = 170; v < 310; ++v) {
    int u = 399;
    while (u + 1 < 640 && z.at<float>(v, u + 1) > 0.f && z.at<float>(v, u + 1) < 2.25f) ++u;
    reach.push_back(u - 399);
  }
  EXPECT_NEAR(median(reach), p.fatten_px, 1.0);
  EXPECT_GT(*std::max_element(reach.begin(), reach.end()),
            *std::min_element(reach.begin(), reach.end()));
}

TEST(Kinect1, DarkAndGrazingSurfacesLoseTheirReadings) {
  Scene s;
  s.wall(2.0, 0.6f).wall(2.0, 0.01f, cv::Rect(100, 100, 100, 100));
  for (int v = 300; v < 400; ++v) {
    for (int u = 400; u < 500; ++u) s.frame.cos_incidence.at<float>(v, u) = 0.08f;
  }
  const cv::Mat z = run(SensorParams::kinect1(), s.frame);
  EXPECT_LT(summarise(z, cv::Rect(110, 110, 80, 80)).valid, 0.02);  // dark
  EXPECT_LT(summarise(z, cv::Rect(410, 310, 80, 80)).valid, 0.02);  // grazing
  EXPECT_GT(summarise(z, cv::Rect(250, 100, 100, 100)).valid, 0.97);
}

TEST(Kinect1, ReadingsThinOutTowardsTheFarLimit) {
  const SensorParams p = SensorParams::kinect1();
  Scene mid;
  mid.wall(p.max_range_m - p.range_ramp_m / 2, 1.0f);
  const double valid = summarise(run(p, mid.frame), kCentre).valid;
  EXPECT_GT(valid, 0.3);
  EXPECT_LT(valid, 0.7);
}

TEST(Kinect1, MarginsOfRegisteredDepthAreEmpty) {
  const SensorParams p = SensorParams::kinect1();
  Scene s;
  s.wall(2.0);
  const cv::Mat z = run(p, s.frame);
  EXPECT_EQ(cv::countNonZero(z.colRange(0, p.border_left_px)), 0);
  EXPECT_EQ(cv::countNonZero(z.colRange(640 - p.border_right_px, 640)), 0);
  EXPECT_EQ(cv::countNonZero(z.rowRange(0, p.border_top_px)), 0);
  EXPECT_GT(cv::countNonZero(z.col(p.border_left_px + 2)), 400);
}

// ---- tof ----

TEST(Tof, FlyingPixelsOnlyAtEdgesAndNoShadowBand) {
  Scene s;
  s.wall(3.0).wall(1.5, 0.6f, cv::Rect(300, 150, 100, 180));
  const SensorParams p = SensorParams::tof();
  const cv::Mat z = run(p, s.frame);
  cv::Mat near_edge = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(near_edge, cv::Rect(298, 148, 104, 184), cv::Scalar(1), 4);  // +-2 px of the edge
  int flying = 0, stray = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float d = z.at<float>(v, u);
      if (d > 1.6f && d < 2.9f) (near_edge.at<std::uint8_t>(v, u) ? flying : stray)++;
    }
  }
  EXPECT_EQ(stray, 0);
  // Edge pixels: 2 sides x (2 x 100 + 2 x 180); about flying_pixel_prob of them mix.
  EXPECT_GT(flying, 150);
  EXPECT_LT(median_band(z, 300, 400, 170, 310, 2.25f, true), 1.0);
  EXPECT_LT(median_band(z, 300, 400, 170, 310, 2.25f, false), 1.0);
}

TEST(Tof, NoiseGrowsMildlyWithDepthAndWithWeakSignal) {
  const SensorParams p = SensorParams::tof();
  SensorParams no_multipath = p;
  no_multipath.multipath_gain = 0.0;  // a single plane has none anyway; keep the test about noise
  const auto sigma = [&](double z) {
    return p.tof_sigma0_m + z * (p.tof_sigma1_m + z * p.tof_sigma2_m);
  };
  for (const double z : {1.0, 2.0, 4.0}) {
    Scene s;
    s.wall(z);
    const Summary r = summarise(run(no_multipath, s.frame), kCentre);
    EXPECT_NEAR(r.std / sigma(z), 1.0, 0.15) << z;
    EXPECT_NEAR(r.mean, z, 1e-3) << z;
  }
  Scene dark;
  dark.wall(2.0, 0.15f);
  const Summary r = summarise(run(no_multipath, dark.frame), kCentre);
  EXPECT_NEAR(r.std / (sigma(2.0) * std::sqrt(0.6 / 0.15)), 1.0, 0.15);
}

TEST(Tof, MultipathPushesTheFloorWallCornerAway) {
  Scene s;
  s.wall(3.0, 0.7f).floor(1.0, 0.5f);
  SensorParams p = SensorParams::tof();
  const cv::Mat z = run(p, s.frame);
  // Floor rows: the floor meets the wall at v = cy + f * 1.0 / 3.0 = 414.5.
  const auto excess = [&](int v0, int v1) {
    const cv::Rect roi(200, v0, 240, v1 - v0);
    return summarise(z, roi).mean - summarise(s.frame.depth_m, roi).mean;
  };
  const double corner = excess(418, 430);  // floor within ~0.3 m of the wall
  const double away = excess(465, 478);    // floor ~0.7 m from the camera's feet
  EXPECT_GT(corner, 0.005);
  EXPECT_LT(corner, p.multipath_max_m + 0.005);
  EXPECT_GT(corner, away + 0.003);
  // A lone plane has no second surface to bounce off.
  Scene plane;
  plane.wall(3.0, 0.7f);
  EXPECT_NEAR(summarise(run(p, plane.frame), kCentre).mean, 3.0, 1e-3);
}

// ---- stereo ----

TEST(Stereo, RmsErrorGrowsWithTheSquareOfDepthAtIntelsRate) {
  const SensorParams p = SensorParams::stereo();
  // Intel's formula: RMS = z^2 * subpixel / (f * b), subpixel 0.08: 12 mm at 2 m.
  EXPECT_NEAR(4.0 * p.disparity_noise_px / fb(p), 0.0122, 0.0005);
  for (const double z : {1.0, 2.0, 3.0, 4.0}) {
    Scene s;
    s.wall(z, 0.9f);
    const Summary r = summarise(run(p, s.frame), kCentre);
    EXPECT_GT(r.valid, 0.95) << z;
    EXPECT_NEAR(r.std / disparity_sigma_m(p, z), 1.0, 0.25) << "at " << z << " m";
  }
}

TEST(Stereo, DarkSurfacesGetHoles) {
  Scene s;
  s.wall(2.0, 0.6f).wall(2.0, 0.015f, cv::Rect(300, 200, 100, 100));
  const cv::Mat z = run(SensorParams::stereo(), s.frame);
  EXPECT_LT(summarise(z, cv::Rect(310, 210, 80, 80)).valid, 0.05);
  EXPECT_GT(summarise(z, cv::Rect(100, 200, 100, 100)).valid, 0.95);
}

TEST(Stereo, LeftBorderBandIsWhatTheRightImagerCannotSee) {
  const SensorParams p = SensorParams::stereo();
  for (const double zw : {1.0, 2.5}) {
    Scene s;
    s.wall(zw, 0.8f);
    const cv::Mat z = run(p, s.frame);
    std::vector<double> first;
    for (int v = 20; v < 460; ++v) {
      int u = 0;
      while (u < 640 && z.at<float>(v, u) == 0.f) ++u;
      first.push_back(u);
    }
    EXPECT_NEAR(median(first), kCam.fx * p.baseline_m / zw, 1.5) << zw;
  }
}

TEST(Stereo, OcclusionBandLeftOfTheForeground) {
  Scene s;
  s.wall(3.0, 0.8f).wall(1.0, 0.8f, cv::Rect(300, 150, 100, 180));
  SensorParams p = SensorParams::stereo();
  const double geometric = kCam.fx * p.baseline_m * (1.0 - 1.0 / 3.0);  // 17.5 px
  const cv::Mat z = run(p, s.frame);
  const double left = median_band(z, 300, 400, 170, 310, 2.0f, true);
  EXPECT_NEAR(left, geometric - p.fatten_px, 2.0);
  EXPECT_LE(median_band(z, 300, 400, 170, 310, 2.0f, false), 2.0);  // edge speckle only
  // Without the speckle nothing at all is lost on the right: the right imager sees that side.
  p.edge_hole_prob = 0.0;
  EXPECT_LE(median_band(run(p, s.frame), 300, 400, 170, 310, 2.0f, false), 0.0);
}

}  // namespace
}  // namespace orient::sim
