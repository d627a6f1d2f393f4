#pragma once
// An axis-aligned image box in pixels: (x, y) is the top-left corner, w and h the size.

#include <opencv2/core/types.hpp>

namespace orient {

struct Box {
  double x = 0.0;  ///< left, pixels
  double y = 0.0;  ///< top, pixels
  double w = 0.0;  ///< width, pixels
  double h = 0.0;  ///< height, pixels

  double area() const { return w > 0.0 && h > 0.0 ? w * h : 0.0; }
  bool empty() const { return !(w > 0.0 && h > 0.0); }
  double cx() const { return x + 0.5 * w; }
  double cy() const { return y + 0.5 * h; }
  double right() const { return x + w; }
  double bottom() const { return y + h; }
  bool contains(double px, double py) const {
    return px >= x && px < x + w && py >= y && py < y + h;
  }
  static Box from_center(double cx, double cy, double w, double h) {
    return {cx - 0.5 * w, cy - 0.5 * h, w, h};
  }
  /// The integer pixel rectangle covering the box, clipped to a width x height image (may be empty).
  cv::Rect to_rect(int width, int height) const;
  bool operator==(const Box& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
  bool operator!=(const Box& o) const { return !(*this == o); }
};

/// Intersection of two boxes (empty box when they do not overlap).
Box intersect(const Box& a, const Box& b);

/// Intersection over union in [0, 1]; 0 when either box is empty.
double iou(const Box& a, const Box& b);

/// The share of a's area that lies inside b, in [0, 1]; 0 when a is empty.
double inside_share(const Box& a, const Box& b);

/// True when the box touches or crosses the border of a width x height image (within margin_px).
bool touches_border(const Box& b, int width, int height, double margin_px = 1.0);
/// True when the box touches or crosses the border of `region` (within margin_px), e.g. the
/// part of the image a depth sensor sees (sensor_region, depth_frame.hpp).
bool touches_border(const Box& b, const cv::Rect& region, double margin_px = 1.0);

}  // namespace orient
