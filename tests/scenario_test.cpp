#include "orient/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <sstream>

#include "orient/angles.hpp"
#include "orient/depth_source.hpp"
#include "orient/error.hpp"

namespace orient::sim {
namespace {

namespace fs = std::filesystem;

ScenarioParams params(const std::string& name, SensorKind sensor = SensorKind::kinect1) {
  ScenarioParams p;
  p.name = name;
  p.seed = 3;
  p.sensor = sensor;
  return p;
}

// Index of the static protocol frame for subject s, distance index d (1.5, 2, 2.5, 3 m), class c.
int static_index(int s, int d, int c) { return s * 48 + d * 12 + c; }

Eigen::Vector2d project_g(const Camera& cam, const Eigen::Vector3d& p_g) {
  return cam.pinhole.project(cam.ground.to_camera(p_g));
}

TEST(Scenario, EveryScenarioRendersAValidLabelledFrame) {
  for (const std::string& name : scenario_names()) {
    SCOPED_TRACE(name);
    auto p = params(name);
    p.frames = 3;
    const auto sc = Scenario::create(p);
    ASSERT_EQ(sc->size(), 3);
    const SimFrame f = sc->render(2);
    EXPECT_EQ(f.frame.depth.type(), CV_16UC1);
    EXPECT_EQ(f.frame.width(), 640);
    EXPECT_EQ(f.frame.number, 2);
    EXPECT_EQ(f.label.frame, 2);
    EXPECT_GT(cv::countNonZero(f.frame.depth), 640 * 480 / 3) << "mostly holes";
    if (name == "negatives") {
      EXPECT_TRUE(f.label.persons.empty());
    } else {
      EXPECT_FALSE(f.label.persons.empty());
    }
    for (const PersonLabel& l : f.label.persons) {
      ASSERT_TRUE(l.bbox && l.position_m && l.orientation_deg);
      EXPECT_GT(l.position_m->z(), 0.3);
      EXPECT_LT(l.position_m->z(), 2.2);
      EXPECT_GT(*l.orientation_deg, -180.0);
      EXPECT_LE(*l.orientation_deg, 180.0);
      EXPECT_EQ(l.joints.size(), kJointNames.size());
    }
  }
}

TEST(Scenario, StaticProtocolHasTheNominalAnglesAndDistances) {
  const auto sc = Scenario::create(params("static"));
  EXPECT_EQ(sc->size(), 6 * 4 * 12);
  for (int c : {0, 5, 8, 11}) {
    const SimFrame f = sc->render(static_index(1, 2, c));
    ASSERT_EQ(f.label.persons.size(), 1u);
    const PersonLabel& l = f.label.persons[0];
    EXPECT_LT(abs_diff_deg(*l.orientation_deg, class_angle_deg(c)), 6.0);
    EXPECT_NEAR(l.position_m->y(), 2.5, 0.15);
    EXPECT_NEAR(l.position_m->x(), 0.0, 0.15);
  }
}

TEST(Scenario, ContinuousSpreadsAnglesAndSpotsWithThePersonInView) {
  const auto sc = Scenario::create(params("continuous"));
  EXPECT_EQ(sc->size(), 288);
  std::vector<double> angles;
  double max_abs_x = 0.0;
  for (int i = 0; i < sc->size(); i += 4) {
    const SimFrame f = sc->render(i);
    ASSERT_EQ(f.label.persons.size(), 1u);
    const PersonLabel& l = f.label.persons[0];
    EXPECT_GE(l.position_m->y(), 1.4);
    EXPECT_LE(l.position_m->y(), 3.6);
    EXPECT_LE(std::abs(l.position_m->x()), 1.3);
    max_abs_x = std::max(max_abs_x, std::abs(l.position_m->x()));
    EXPECT_FALSE(touches_border(*l.bbox, 640, 480, 0.5)) << "frame " << i;
    angles.push_back(*l.orientation_deg);
  }
  EXPECT_GT(max_abs_x, 0.6) << "people stand off the optical axis too";
  // Continuous angles: all 12 classes occur and few sit near a nominal angle.
  std::vector<int> classes(kNumOrientationClasses, 0);
  int nominal = 0;
  for (double a : angles) {
    ++classes[orientation_class(a)];
    nominal += abs_diff_deg(a, class_angle_deg(orientation_class(a))) < 1.0;
  }
  for (int c : classes) EXPECT_GT(c, 0);
  EXPECT_LT(nominal, static_cast<int>(angles.size()) / 5);
  // Frames of one spot share the angle up to sway; the next spot has a new one.
  const double a0 = *sc->render(0).label.persons[0].orientation_deg;
  EXPECT_LT(abs_diff_deg(*sc->render(3).label.persons[0].orientation_deg, a0), 5.0);
}

TEST(Scenario, DepthAtTheChestIsTheDistanceWithinTheNoise) {
  for (SensorKind kind : {SensorKind::ideal, SensorKind::kinect1, SensorKind::tof}) {
    const auto sc = Scenario::create(params("static", kind));
    for (int d = 0; d < 4; ++d) {
      const SimFrame f = sc->render(static_index(0, d, 5));  // facing the camera
      const PersonLabel& l = f.label.persons.at(0);
      // Chest surface: about half the chest depth in front of the torso centre, on the ray.
      const Eigen::Vector3d centre_c = sc->camera().ground.to_camera(*l.position_m);
      const Eigen::Vector2d uv = sc->camera().pinhole.project(centre_c);
      std::vector<float> samples;
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const float z =
              f.frame.metres_at(static_cast<int>(uv.x()) + dx, static_cast<int>(uv.y()) + dy);
          if (z > 0) samples.push_back(z);
        }
      ASSERT_GT(samples.size(), 20u);
      std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
      const double z = samples[samples.size() / 2];
      const double sigma = 0.003 * centre_c.z() * centre_c.z() + 0.005;  // kinect1 at z^2
      EXPECT_LT(z, centre_c.z() - 0.04) << "chest surface must lie in front of the body axis";
      EXPECT_GT(z, centre_c.z() - 0.2 - 3 * sigma);
    }
  }
}

TEST(Scenario, PlusNinetyFacesImageRight) {
  const auto sc = Scenario::create(params("static", SensorKind::ideal));
  const SimFrame f = sc->render(static_index(2, 1, 8));  // class 8 = +90
  const PersonLabel& l = f.label.persons.at(0);
  EXPECT_LT(abs_diff_deg(*l.orientation_deg, 90.0), 6.0);
  // Facing +x with the camera behind its right side: the right shoulder is nearer (smaller y).
  EXPECT_LT(l.joints.at("right_shoulder").y(), l.joints.at("left_shoulder").y() - 0.2);
}

TEST(Scenario, BoxesContainThePersonsPixelsAndJointsProjectOntoTheBody) {
  const auto sc = Scenario::create(params("static", SensorKind::ideal));
  for (int i : {static_index(0, 0, 3), static_index(3, 1, 7), static_index(5, 3, 10)}) {
    const SimFrame f = sc->render(i);
    const PersonLabel& l = f.label.persons.at(0);
    const Box& b = *l.bbox;
    int inside = 0, above_hips = 0;
    for (int y = 0; y < f.owner.rows; ++y)
      for (int x = 0; x < f.owner.cols; ++x) {
        if (f.owner.at<std::uint16_t>(y, x) != l.id || y > b.bottom()) continue;
        ++above_hips;
        inside += b.contains(x + 0.5, y + 0.5) ? 1 : 0;
      }
    ASSERT_GT(above_hips, 500);
    EXPECT_GT(static_cast<double>(inside) / above_hips, 0.95);
    int in_view = 0, on_body = 0;
    for (const auto& [name, p] : l.joints) {
      const Eigen::Vector2d uv = project_g(sc->camera(), p);
      const int x = static_cast<int>(uv.x()), y = static_cast<int>(uv.y());
      if (x < 0 || y < 0 || x >= f.owner.cols || y >= f.owner.rows) continue;  // legs below view
      ++in_view;
      on_body += f.owner.at<std::uint16_t>(y, x) == l.id ? 1 : 0;
    }
    EXPECT_GE(in_view, 8);
    EXPECT_GE(on_body, in_view - 1) << "joints must project onto the person";
  }
}

TEST(Scenario, HaarFindsTheFaceAtZeroAndNotAtOneEighty) {
  const std::string path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  cv::CascadeClassifier cascade;
  if (!cascade.load(path)) GTEST_SKIP() << "no cascade at " << path;
  auto p = params("static", SensorKind::ideal);
  p.colour = true;
  const auto sc = Scenario::create(p);
  int found_front = 0, found_back = 0, n = 0;
  for (int s = 0; s < 6; ++s)
    for (int d : {0, 1}) {
      for (int c : {5, 11}) {
        const SimFrame f = sc->render(static_index(s, d, c));
        const cv::Rect box = f.label.persons.at(0).bbox->to_rect(640, 480);
        cv::Mat grey;
        cv::cvtColor(f.frame.colour(box), grey, cv::COLOR_BGR2GRAY);
        std::vector<cv::Rect> faces;
        cascade.detectMultiScale(grey, faces, 1.1, 3, 0, cv::Size(20, 20));
        (c == 5 ? found_front : found_back) += faces.empty() ? 0 : 1;
      }
      ++n;
    }
  // Haar on 20-30 px faces misses some, as on real faces; three in four is the floor we hold.
  EXPECT_GE(4 * found_front, 3 * n) << "front faces found " << found_front << " of " << n;
  EXPECT_EQ(found_back, 0);
}

TEST(Scenario, DeterministicFromTheSeed) {
  const auto a = Scenario::create(params("multi-person"));
  const auto b = Scenario::create(params("multi-person"));
  auto other = params("multi-person");
  other.seed = 4;
  const auto c = Scenario::create(other);
  const SimFrame fa = a->render(40), fb = b->render(40), fc = c->render(40);
  EXPECT_EQ(cv::norm(fa.frame.depth, fb.frame.depth, cv::NORM_INF), 0.0);
  EXPECT_TRUE(fa.label == fb.label);
  EXPECT_GT(cv::norm(fa.frame.depth, fc.frame.depth, cv::NORM_L1), 0.0);
}

TEST(Scenario, PeopleKeepApart) {
  // Walkers' paths and standing spots are drawn so that no two people overlap: the floor points
  // between their hips stay 0.5 m apart (before, 127 of seed 91's 300 frames had a pair nearer
  // than 0.45 m, some at 0.16 m).
  for (const auto& [name, seed] :
       {std::pair{"multi-person", 91u}, {"multi-person", 95u}, {"moving-camera", 44u}}) {
    SCOPED_TRACE(std::string(name) + " " + std::to_string(seed));
    auto p = params(name, SensorKind::ideal);
    p.seed = seed;
    const auto sc = Scenario::create(p);
    double nearest = 1e9;
    for (int i = 0; i < sc->size(); i += 10) {
      std::vector<Eigen::Vector2d> hips;
      for (const PersonLabel& l : sc->render(i).label.persons)
        hips.push_back(0.5 * (l.joints.at("left_hip") + l.joints.at("right_hip")).head<2>());
      for (std::size_t a = 0; a < hips.size(); ++a)
        for (std::size_t b = a + 1; b < hips.size(); ++b)
          nearest = std::min(nearest, (hips[a] - hips[b]).norm());
    }
    EXPECT_GE(nearest, 0.5);
    EXPECT_LT(nearest, 5.0) << "two people in view at once";
  }
}

TEST(Scenario, SquareWalkTurnsThroughFourHeadings) {
  const auto sc = Scenario::create(params("walk-square", SensorKind::ideal));
  EXPECT_GT(sc->size(), 400);  // two laps of 8 m at <= 1.3 m/s and 30 fps
  std::array<int, 4> seen{};
  double last = 0.0, max_step = 0.0;
  int walking = 0;
  for (int i = 0; i < sc->size(); i += 3) {
    const SimFrame f = sc->render(i);
    if (f.label.persons.empty()) continue;
    const PersonLabel& l = f.label.persons[0];
    const double a = *l.orientation_deg;
    for (int k = 0; k < 4; ++k) seen[k] += abs_diff_deg(a, -90.0 + 90.0 * k) < 15.0 ? 1 : 0;
    if (i > 0) max_step = std::max(max_step, abs_diff_deg(a, last));
    last = a;
    walking += l.walking.value_or(false) ? 1 : 0;
    EXPECT_LE(std::abs(l.position_m->x()), 1.2);
    EXPECT_NEAR(l.position_m->y(), 2.5, 1.2);
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 5) << "heading " << -90 + 90 * k;
  EXPECT_LT(max_step, 30.0) << "turns are smooth (3 frames apart)";
  EXPECT_GT(walking, sc->size() / 3 * 0.8);
}

TEST(Scenario, MovingCameraPosesAndWorldYawAgree) {
  const auto sc = Scenario::create(params("moving-camera", SensorKind::ideal));
  ASSERT_TRUE(sc->has_poses());
  for (int i : {0, 50, 120, 250}) {
    const SimFrame f = sc->render(i);
    ASSERT_TRUE(f.frame.world_from_camera.has_value());
    const Eigen::Vector3d fwd = f.frame.world_from_camera->linear().col(2);
    const double yaw_fwd = rad2deg(std::atan2(fwd.y(), fwd.x()));
    for (const PersonLabel& l : f.label.persons) {
      ASSERT_TRUE(l.world_yaw_deg && l.world_position_m);
      EXPECT_LT(abs_diff_deg(*l.world_yaw_deg, *l.orientation_deg - 180.0 + yaw_fwd), 1e-6);
    }
  }
}

TEST(Scenario, SynthesizeWritesADatasetThatReadsBackAndIsThreadIndependent) {
  const fs::path dir = fs::temp_directory_path() / "orient_scenario_test";
  fs::remove_all(dir);
  auto p = params("walk-diamond");
  p.frames = 12;
  SynthOptions one;
  one.threads = 1;
  SynthOptions two;
  two.threads = 2;
  std::size_t calls = 0;
  two.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 12u);
    EXPECT_EQ(done, ++calls);
  };
  synthesize(p, (dir / "a").string(), one);
  synthesize(p, (dir / "b").string(), two);
  EXPECT_EQ(calls, 12u);
  auto slurp = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  for (const char* f : {"labels.jsonl", "frames.csv", "camera.yaml", "depth/000011.png"})
    EXPECT_EQ(slurp(dir / "a" / f), slurp(dir / "b" / f)) << f;
  auto source = open_depth_source((dir / "a").string());
  EXPECT_EQ(source->size(), 12u);
  DepthFrame frame;
  ASSERT_TRUE(source->read(frame));
  const SimFrame direct = Scenario::create(p)->render(0);
  EXPECT_EQ(cv::norm(frame.depth, direct.frame.depth, cv::NORM_INF), 0.0);
  EXPECT_THROW(synthesize(p, (dir / "a").string(), one), BadInput);  // not empty, no --force
  fs::remove_all(dir);
}

TEST(Scenario, BadParamsAreRefusedByName) {
  auto p = params("walk-hexagon");
  try {
    Scenario::create(p);
    FAIL();
  } catch (const InvalidParams& e) {
    EXPECT_NE(std::string(e.what()).find("walk-hexagon"), std::string::npos);
  }
  p = params("static");
  p.frames = -1;
  EXPECT_THROW(Scenario::create(p), InvalidParams);
  p.frames = 0;
  p.views = 0;
  EXPECT_THROW(Scenario::create(p), InvalidParams);
}

}  // namespace
}  // namespace orient::sim
