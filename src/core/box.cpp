#include "orient/box.hpp"

#include <algorithm>
#include <cmath>

namespace orient {

cv::Rect Box::to_rect(int width, int height) const {
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, std::max(width, 0));
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, std::max(height, 0));
  const int x1 = std::clamp(static_cast<int>(std::ceil(x + w)), 0, std::max(width, 0));
  const int y1 = std::clamp(static_cast<int>(std::ceil(y + h)), 0, std::max(height, 0));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

Box intersect(const Box& a, const Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.right(), b.right()), y1 = std::min(a.bottom(), b.bottom());
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

double iou(const Box& a, const Box& b) {
  const double inter = intersect(a, b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

double inside_share(const Box& a, const Box& b) {
  const double area = a.area();
  return area > 0.0 ? intersect(a, b).area() / area : 0.0;
}

bool touches_border(const Box& b, int width, int height, double margin_px) {
  return touches_border(b, cv::Rect(0, 0, width, height), margin_px);
}

bool touches_border(const Box& b, const cv::Rect& region, double margin_px) {
  return b.x <= region.x + margin_px || b.y <= region.y + margin_px ||
         b.right() >= region.x + region.width - margin_px ||
         b.bottom() >= region.y + region.height - margin_px;
}

}  // namespace orient
