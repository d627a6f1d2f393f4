#include "orient/draw.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "orient/angles.hpp"
#include "orient/error.hpp"

namespace orient {

cv::Mat colourize_depth(const cv::Mat& depth, double depth_scale, double near_m, double far_m) {
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    throw BadInput("colourize_depth", "depth must be CV_16UC1 or CV_32FC1");
  if (!(far_m > near_m)) throw InvalidParams("colourize_depth: far_m must be > near_m");
  cv::Mat metres;
  depth.convertTo(metres, CV_32F, depth.type() == CV_16UC1 ? depth_scale : 1.0);
  cv::Mat grey;
  // 255 = near, 0 = far, so the reversed TURBO map runs red (near) to blue (far).
  metres.convertTo(grey, CV_8U, -255.0 / (far_m - near_m), 255.0 * far_m / (far_m - near_m));
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar::all(0), metres <= 0.0f);
  return bgr;
}

namespace {
void arrow(cv::Mat& img, cv::Point c, int r, double deg, const cv::Scalar& colour, int thickness) {
  const double a = deg2rad(deg);
  const cv::Point tip(c.x + static_cast<int>(std::lround(r * std::sin(a))),
                      c.y + static_cast<int>(std::lround(r * std::cos(a))));
  cv::arrowedLine(img, c, tip, colour, thickness, cv::LINE_AA, 0, 0.35);
}
}  // namespace

void draw_person(cv::Mat& bgr, const Box& box, const std::string& text,
                 std::optional<double> orientation_deg, const cv::Scalar& colour,
                 std::optional<double> second_deg, const cv::Scalar& second_colour) {
  const cv::Rect r = box.to_rect(bgr.cols, bgr.rows);
  if (r.empty()) return;
  cv::rectangle(bgr, r, colour, 2);
  if (!text.empty()) {
    const cv::Point org(r.x, std::max(12, r.y - 4));
    cv::putText(bgr, text, org, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar::all(0), 3, cv::LINE_AA);
    cv::putText(bgr, text, org, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
  }
  if (!orientation_deg && !second_deg) return;
  const int radius = std::clamp(r.width / 4, 10, 40);
  const cv::Point c(r.x + radius + 3, r.y + radius + 3);
  cv::circle(bgr, c, radius, cv::Scalar::all(0), -1, cv::LINE_AA);
  cv::circle(bgr, c, radius, colour, 1, cv::LINE_AA);
  if (second_deg) arrow(bgr, c, radius - 2, *second_deg, second_colour, 1);
  if (orientation_deg) arrow(bgr, c, radius - 2, *orientation_deg, colour, 2);
}

cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, int columns, int tile_width,
                      const std::vector<std::string>& captions) {
  if (columns < 1) throw InvalidParams("contact_sheet: columns must be >= 1");
  if (tile_width < 16) throw InvalidParams("contact_sheet: tile_width must be >= 16");
  if (tiles.empty()) return {};
  int tile_height = 0;
  for (const cv::Mat& t : tiles)
    tile_height = std::max(tile_height, t.cols > 0 ? t.rows * tile_width / t.cols : 0);
  const int n = static_cast<int>(tiles.size());
  const int rows = (n + columns - 1) / columns;
  cv::Mat sheet(rows * (tile_height + 2), std::min(n, columns) * (tile_width + 2), CV_8UC3,
                cv::Scalar::all(32));
  for (int i = 0; i < n; ++i) {
    if (tiles[i].empty()) continue;
    cv::Mat bgr = tiles[i];
    if (bgr.type() == CV_8UC1) cv::cvtColor(bgr, bgr, cv::COLOR_GRAY2BGR);
    cv::Mat scaled;
    cv::resize(bgr, scaled, {tile_width, bgr.rows * tile_width / bgr.cols}, 0, 0, cv::INTER_AREA);
    const cv::Rect dst((i % columns) * (tile_width + 2) + 1, (i / columns) * (tile_height + 2) + 1,
                       scaled.cols, scaled.rows);
    scaled.copyTo(sheet(dst));
    if (i < static_cast<int>(captions.size()) && !captions[i].empty()) {
      const cv::Point org(dst.x + 4, dst.y + 14);
      cv::putText(sheet, captions[i], org, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(0), 3,
                  cv::LINE_AA);
      cv::putText(sheet, captions[i], org, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(255), 1,
                  cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace orient
