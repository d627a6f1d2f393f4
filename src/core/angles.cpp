#include "orient/angles.hpp"

#include <cmath>

#include "orient/error.hpp"

namespace orient {

double wrap_deg(double a) {
  if (!std::isfinite(a)) return std::nan("");
  double r = std::fmod(a, 360.0);  // (-360, 360)
  if (r <= -180.0) r += 360.0;
  if (r > 180.0) r -= 360.0;
  return r;
}

double diff_deg(double a, double b) { return wrap_deg(a - b); }

double abs_diff_deg(double a, double b) { return std::abs(diff_deg(a, b)); }

std::optional<double> circular_mean_deg(const std::vector<double>& angles,
                                        const std::vector<double>& weights) {
  if (!weights.empty() && weights.size() != angles.size())
    throw InvalidParams("circular_mean_deg: weights.size() must equal angles.size()");
  double s = 0.0, c = 0.0, total = 0.0;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0)) throw InvalidParams("circular_mean_deg: weights must be >= 0");
    s += w * std::sin(deg2rad(angles[i]));
    c += w * std::cos(deg2rad(angles[i]));
    total += w;
  }
  if (total <= 0.0 || std::hypot(s, c) < 1e-9 * total) return std::nullopt;
  return wrap_deg(rad2deg(std::atan2(s, c)));
}

int orientation_class(double a) {
  if (!std::isfinite(a)) throw InvalidParams("orientation_class: angle is not finite");
  // Class k (k = 0 at 0 degrees) counted from 0; index = k + 5 maps 0 deg to index 5.
  const long k = std::lround(wrap_deg(a) / kClassStepDeg);  // -6..6; -6 and 6 are both 180
  const long idx = ((k + 5) % kNumOrientationClasses + kNumOrientationClasses) %
                   kNumOrientationClasses;
  return static_cast<int>(idx);
}

double class_angle_deg(int index) {
  if (index < 0 || index >= kNumOrientationClasses)
    throw InvalidParams("class_angle_deg: index must be in 0..11");
  return wrap_deg(-150.0 + kClassStepDeg * index);
}

}  // namespace orient
