#include "orient/contours.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"
#include "support/synthetic_depth.hpp"

namespace orient {
namespace {

// One square centimetre in the profiles' default unit (value_unit_m = 0.1: square decimetres).
constexpr float kCm2 = 0.01f;

synth::Rendered person_at(double x, double y, double alpha, const Camera& cam,
                          const synth::Noise& noise = {}, double wall_m = 0.0) {
  synth::Scene s;
  synth::add_floor(s);
  if (wall_m > 0.0) synth::add_wall(s, wall_m);
  synth::add_person(s, x, y, alpha);
  return synth::render(s, cam, noise);
}

std::vector<float> extract_or_fail(const ContourExtractor& ex, const synth::Rendered& r,
                                   const Camera& cam) {
  const auto f = ex.extract(r.frame, cam, r.persons.at(0));
  EXPECT_TRUE(f);
  return f ? *f : std::vector<float>(static_cast<std::size_t>(ex.feature_size()), 0.0f);
}

// Line `line`'s samples.
std::vector<float> line_of(const std::vector<float>& f, int line, int samples) {
  return {f.begin() + line * samples, f.begin() + (line + 1) * samples};
}

double mean(const std::vector<float>& v, std::size_t from, std::size_t to) {
  return std::accumulate(v.begin() + static_cast<std::ptrdiff_t>(from),
                         v.begin() + static_cast<std::ptrdiff_t>(to), 0.0) /
         static_cast<double>(to - from);
}

// Right third minus left third of a line: > 0 when the surface recedes toward image right.
double rise_to_right(const std::vector<float>& line) {
  const std::size_t n = line.size(), third = n / 3;
  return mean(line, n - third, n) - mean(line, 0, third);
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

double mean_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m += std::abs(static_cast<double>(a[i]) - b[i]);
  return m / static_cast<double>(a.size());
}

// Where the body is nearest, averaged over the lines, from -0.5 (left end) to 0.5 (right end).
// Silhouette edges always recede steeply (the surface turns away from the ray there), so the
// nearest point, not the ends, tells which shoulder is in front.
double nearest_side(const std::vector<float>& f, int samples) {
  const int lines = static_cast<int>(f.size()) / samples;
  double sum = 0.0;
  for (int line = 0; line < lines; ++line) {
    const auto l = line_of(f, line, samples);
    sum += static_cast<double>(std::min_element(l.begin(), l.end()) - l.begin()) / (samples - 1);
  }
  return sum / lines - 0.5;
}

TEST(ContourExtractor, FixedLengthWhateverTheDistanceAndParams) {
  const Camera cam = synth::camera();
  for (int samples : {2, 17, 64})
    for (const std::vector<double>& lines :
         {std::vector<double>{0.5}, std::vector<double>{0.45, 0.75, 0.95},
          std::vector<double>{0.1, 0.3, 0.45, 0.75, 0.95}})
      for (bool widths : {false, true}) {
        ContourExtractorParams p;
        p.samples_per_line = samples;
        p.line_heights_rel = lines;
        p.append_widths_m = widths;
        const auto ex = ContourExtractor::create(p);
        const int expected = static_cast<int>(lines.size()) * (samples + (widths ? 1 : 0));
        EXPECT_EQ(ex->feature_size(), expected);
        for (double y : {1.5, 3.5}) {
          const auto f = extract_or_fail(*ex, person_at(0.0, y, 20.0, cam), cam);
          EXPECT_EQ(static_cast<int>(f.size()), expected) << y;
        }
      }
}

TEST(ContourExtractor, NormalisedToTheBodysNearestPointAndSquared) {
  const Camera cam = synth::camera();
  const auto ex = ContourExtractor::create({});
  for (double y : {1.5, 2.5, 3.5}) {
    const auto f = extract_or_fail(*ex, person_at(0.0, y, 0.0, cam), cam);
    // The nearest point may fall between two samples: within 1 cm.
    EXPECT_LT(*std::min_element(f.begin(), f.end()), kCm2) << y;
    for (float v : f) EXPECT_GE(v, 0.0f);
    // A frontal body's relief (torso ~0.11 m deep, arms beside it) stays under (0.25 m)^2 in
    // centimetres squared, and its edges recede: the ends of the chest line are above the middle.
    EXPECT_LT(*std::max_element(f.begin(), f.end()), 625.0f * kCm2) << y;
    const auto chest = line_of(f, 0, 32);
    EXPECT_GT(chest.front(), chest[16]) << y;
    EXPECT_GT(chest.back(), chest[16]) << y;
  }
  // The unit only scales the squares: centimetres give 100 times the square decimetres.
  ContourExtractorParams cm;
  cm.value_unit_m = 0.01;
  const synth::Rendered r = person_at(0.3, 2.0, 40.0, cam);
  const auto dm2 = extract_or_fail(*ex, r, cam);
  const auto cm2 = extract_or_fail(*ContourExtractor::create(cm), r, cam);
  for (std::size_t i = 0; i < dm2.size(); ++i)
    EXPECT_NEAR(cm2[i], 100.0f * dm2[i], 1e-3f * (1.0f + cm2[i]));
}

TEST(ContourExtractor, AnObliqueBodyRecedesToOneSideAndMirrors) {
  const Camera cam = synth::camera();
  const auto ex = ContourExtractor::create({});
  // alpha > 0 faces image right: the shoulder on the image right is the farther one.
  for (double alpha : {30.0, 45.0, 60.0}) {
    const auto right = extract_or_fail(*ex, person_at(0.0, 2.0, alpha, cam), cam);
    const auto left = extract_or_fail(*ex, person_at(0.0, 2.0, -alpha, cam), cam);
    for (int line = 0; line < 3; ++line) {
      auto r = line_of(right, line, 32);
      auto l = line_of(left, line, 32);
      EXPECT_GT(rise_to_right(r), 20.0 * kCm2) << alpha << " line " << line;  // > ~(4.5 cm)^2
      EXPECT_LT(rise_to_right(l), -20.0 * kCm2) << alpha << " line " << line;
      // The scene is mirror-symmetric about the optical axis: so are the profiles.
      std::reverse(l.begin(), l.end());
      EXPECT_LT(max_abs_diff(r, l), 0.1 * *std::max_element(r.begin(), r.end()))
          << alpha << " line " << line;
    }
  }
  // Facing the camera (or away), neither side recedes more than the other.
  for (double alpha : {0.0, 180.0}) {
    const auto f = extract_or_fail(*ex, person_at(0.0, 2.0, alpha, cam), cam);
    EXPECT_LT(std::abs(rise_to_right(line_of(f, 0, 32))), 5.0 * kCm2) << alpha;
  }
}

TEST(ContourExtractor, TheWrapAt180IsOneOrientation) {
  const Camera cam = synth::camera();
  const auto ex = ContourExtractor::create({});
  const auto a = extract_or_fail(*ex, person_at(0.2, 2.0, 180.0, cam), cam);
  const auto b = extract_or_fail(*ex, person_at(0.2, 2.0, -180.0, cam), cam);
  EXPECT_LT(max_abs_diff(a, b), 1e-3);
  // 179 and -179 are 2 degrees apart, not 358: their profiles nearly agree, and they agree
  // better than 179 and 150 do.
  const auto p = extract_or_fail(*ex, person_at(0.2, 2.0, 179.0, cam), cam);
  const auto m = extract_or_fail(*ex, person_at(0.2, 2.0, -179.0, cam), cam);
  const auto far = extract_or_fail(*ex, person_at(0.2, 2.0, 150.0, cam), cam);
  EXPECT_LT(max_abs_diff(p, m), 0.5 * max_abs_diff(p, far));
}

TEST(ContourExtractor, BackgroundIsExcludedAndABroadBoxChangesNothing) {
  const Camera cam = synth::camera();
  ContourExtractorParams params;
  params.append_widths_m = true;
  const auto ex = ContourExtractor::create(params);
  const synth::Rendered alone = person_at(0.3, 2.0, 30.0, cam);
  const synth::Rendered walled = person_at(0.3, 2.0, 30.0, cam, {}, 2.7);
  const auto a = extract_or_fail(*ex, alone, cam);
  const auto w = extract_or_fail(*ex, walled, cam);
  EXPECT_LT(max_abs_diff(a, w), 1e-6);  // the wall 0.7 m behind is not the person
  // A box widened by half on each side sees more wall, not more person.
  Box wide = walled.persons[0];
  wide.x -= 0.5 * wide.w;
  wide.w *= 2.0;
  const auto broad = ex->extract(walled.frame, cam, wide);
  ASSERT_TRUE(broad);
  EXPECT_LT(max_abs_diff(a, *broad), 1e-6);
}

TEST(ContourExtractor, WidthsInMetresTellSideOnFromFrontal) {
  const Camera cam = synth::camera(640, 480);
  ContourExtractorParams params;
  params.append_widths_m = true;
  const auto ex = ContourExtractor::create(params);
  const int n = ex->feature_size();
  for (double y : {1.5, 3.0}) {
    const auto front = extract_or_fail(*ex, person_at(0.0, y, 0.0, cam), cam);
    const auto side = extract_or_fail(*ex, person_at(0.0, y, 90.0, cam), cam);
    // Upper chest: upper arm to upper arm 2 x 0.26 m facing; ~2 x 0.11 m side-on.
    EXPECT_NEAR(front[static_cast<std::size_t>(n - 3)], 0.52, 0.04) << y;
    EXPECT_NEAR(side[static_cast<std::size_t>(n - 3)], 0.24, 0.06) << y;
  }
}

TEST(ContourExtractor, HolesAreBridgedNotCounted) {
  const Camera cam = synth::camera(640, 480);
  const auto ex = ContourExtractor::create({});
  const auto clean = extract_or_fail(*ex, person_at(0.0, 2.0, 45.0, cam), cam);
  synth::Noise noise;
  noise.hole_fraction = 0.3;
  noise.seed = 5;
  const auto holed = extract_or_fail(*ex, person_at(0.0, 2.0, 45.0, cam, noise), cam);
  // Only where a hole takes a line's end pixel does the run shrink and its steep silhouette
  // edge shift by a sample.
  const double top = *std::max_element(clean.begin(), clean.end());
  EXPECT_LT(mean_abs_diff(clean, holed), 0.02 * top);
  // Lines with no valid depth at all give no features.
  synth::Rendered r = person_at(0.0, 2.0, 45.0, cam);
  const Box b = r.persons[0];
  r.frame.depth.row(static_cast<int>(std::floor(b.y + 0.95 * b.h))).setTo(0);
  EXPECT_FALSE(ex->extract(r.frame, cam, b));
}

TEST(ContourExtractor, APitchedCameraDoesNotTiltTheProfiles) {
  const Camera level = synth::camera(320, 240, 1.2, 0.0);
  const Camera pitched = synth::camera(320, 240, 1.6, 15.0);
  const auto ex = ContourExtractor::create({});
  const auto a = extract_or_fail(*ex, person_at(0.0, 2.5, 0.0, level), level);
  const auto b = extract_or_fail(*ex, person_at(0.0, 2.5, 0.0, pitched), pitched);
  // Each line's nearest point is the body's nearest point to within a few cm, as for the level
  // camera (the depths along the optical axis of the three lines differ by ~0.3 m).
  for (int line = 0; line < 3; ++line) {
    const auto l = line_of(b, line, 32);
    EXPECT_LT(*std::min_element(l.begin(), l.end()), 9.0f * kCm2) << line;  // (3 cm)^2
  }
  EXPECT_LT(mean_abs_diff(a, b), 0.1 * *std::max_element(a.begin(), a.end()));
}

TEST(ContourExtractor, BoxesAtAndBeyondTheImageBorder) {
  const Camera cam = synth::camera();
  const auto ex = ContourExtractor::create({});
  // A person half out of view on the right: the box reaches beyond the image, the visible half
  // still gives profiles.
  const synth::Rendered r = person_at(1.05, 2.0, 0.0, cam);
  Box b = r.persons[0];
  ASSERT_GE(b.right(), cam.pinhole.width - 1.0);
  b.w += 40.0;  // the full body's box, partly outside
  const auto f = ex->extract(r.frame, cam, b);
  ASSERT_TRUE(f);
  EXPECT_EQ(static_cast<int>(f->size()), ex->feature_size());
  // Entirely outside, lines above the image, empty boxes: nothing, never a throw.
  const Box outside{cam.pinhole.width + 10.0, b.y, b.w, b.h};
  EXPECT_FALSE(ex->extract(r.frame, cam, outside));
  const Box above{b.x, -b.h, b.w, b.h * 0.9};
  EXPECT_FALSE(ex->extract(r.frame, cam, above));
  EXPECT_FALSE(ex->extract(r.frame, cam, Box{b.x, b.y, 0.0, b.h}));
  // A box on an empty stretch of floor has no torso surface.
  const synth::Rendered empty = person_at(-10.0, 2.0, 0.0, cam);
  EXPECT_FALSE(ex->extract(empty.frame, cam, Box{100, 60, 40, 80}));
}

TEST(ContourExtractor, ASimulatedSubjectsNearerShoulderIsTheWayTheyTurn) {
  sim::ScenarioParams sp;
  sp.name = "static";
  sp.seed = 1;
  const auto scenario = sim::Scenario::create(sp);
  const auto ex = ContourExtractor::create({});
  // Frames 0-11: the first subject at 1.5 m, at the 12 classes -150 .. 180 in turn.
  for (int i = 0; i < 12; ++i) {
    const sim::SimFrame s = scenario->render(i);
    ASSERT_EQ(s.label.persons.size(), 1u);
    const PersonLabel& person = s.label.persons[0];
    const auto f = ex->extract(s.frame, scenario->camera(), *person.bbox);
    ASSERT_TRUE(f) << i;
    const double alpha = *person.orientation_deg;
    // Turned 30 or 60 degrees toward image right, the shoulder on the image left is nearer.
    if (std::abs(std::abs(alpha) - 45.0) < 16.0) {
      EXPECT_LT(nearest_side(*f, 32) * alpha, 0.0) << alpha;
    }
  }
}

TEST(ContourExtractor, InvalidParamsAndFramesAreRefusedByName) {
  const auto refused = [](ContourExtractorParams p, const std::string& field) {
    try {
      ContourExtractor::create(p);
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidParams& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ContourExtractorParams p;
  p.line_heights_rel = {};
  refused(p, "line_heights_rel");
  p.line_heights_rel = {0.45, 1.0};
  refused(p, "line_heights_rel");
  p = {};
  p.samples_per_line = 1;
  refused(p, "samples_per_line");
  p = {};
  p.min_line_pixels = 1;
  refused(p, "min_line_pixels");
  p = {};
  p.band_behind_m = 0.0;
  refused(p, "band_behind_m");
  p = {};
  p.band_front_m = -0.1;
  refused(p, "band_front_m");
  p = {};
  p.value_unit_m = 0.0;
  refused(p, "value_unit_m");
  p = {};
  p.position.front_quantile = 2.0;
  refused(p, "front_quantile");

  const Camera cam = synth::camera();
  const auto ex = ContourExtractor::create({});
  const synth::Rendered r = person_at(0.0, 2.0, 0.0, synth::camera(640, 480));
  EXPECT_THROW(ex->extract(r.frame, cam, r.persons[0]), BadInput);  // 640x480 vs 320x240
  EXPECT_THROW(ex->extract(DepthFrame{}, cam, r.persons[0]), BadInput);
}

}  // namespace
}  // namespace orient
