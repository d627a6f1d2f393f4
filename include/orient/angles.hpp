#pragma once
// Every angle in orient goes through these helpers: degrees, wrapped to (-180, 180].
// Wrap-around at +-180 is the classic bug; nothing else in the code base subtracts angles.

#include <optional>
#include <vector>

namespace orient {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr int kNumOrientationClasses = 12;   ///< the 000 document's 30-degree classes
inline constexpr double kClassStepDeg = 30.0;

constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps to (-180, 180]. NaN stays NaN.
double wrap_deg(double a);

/// Signed smallest difference a - b, in (-180, 180]: diff_deg(-170, 170) == 20.
double diff_deg(double a, double b);

/// Unsigned angular error |wrap(a - b)|, in [0, 180].
double abs_diff_deg(double a, double b);

/// Circular mean of angles (optionally weighted, weights >= 0). Empty when undefined:
/// no angles, zero total weight, or a resultant of (almost) zero length, e.g. {0, 180}.
std::optional<double> circular_mean_deg(const std::vector<double>& angles,
                                        const std::vector<double>& weights = {});

/// Index 0..11 of the nearest 30-degree class; class i is the angle -150 + 30 i (index 11 = 180).
int orientation_class(double a);

/// The angle of class index i (0..11): -150, -120, ..., 150, 180.
double class_angle_deg(int index);

}  // namespace orient
