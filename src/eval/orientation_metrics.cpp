#include <algorithm>
#include <cmath>
#include <numeric>

#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/evaluation.hpp"

namespace orient {

void OrientationEvaluator::add(double truth_deg, std::optional<double> estimate_deg) {
  if (!std::isfinite(truth_deg) || (estimate_deg && !std::isfinite(*estimate_deg)))
    throw InvalidParams("OrientationEvaluator::add: angles must be finite");
  ++m_.truths;
  if (!estimate_deg) return;
  const double e = abs_diff_deg(*estimate_deg, truth_deg);
  errors_.push_back(e);
  within_20_ += e <= 20.0;
  within_45_ += e <= 45.0;
  flips_ += e > 135.0;
  const int t = orientation_class(truth_deg), c = orientation_class(*estimate_deg);
  same_class_ += t == c;
  ++m_.confusion[static_cast<std::size_t>(t)][static_cast<std::size_t>(c)];
}

OrientationMetrics OrientationEvaluator::metrics() const {
  OrientationMetrics m = m_;
  m.matched = errors_.size();
  if (m.truths) {
    m.accuracy_20 = static_cast<double>(within_20_) / static_cast<double>(m.truths);
    m.accuracy_45 = static_cast<double>(within_45_) / static_cast<double>(m.truths);
  }
  if (m.matched) {
    const double n = static_cast<double>(m.matched);
    m.maae_deg = std::accumulate(errors_.begin(), errors_.end(), 0.0) / n;
    std::vector<double> sorted = errors_;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    m.median_error_deg = sorted[sorted.size() / 2];
    m.class_accuracy = static_cast<double>(same_class_) / n;
    m.flip_rate = static_cast<double>(flips_) / n;
  }
  return m;
}

}  // namespace orient
