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

namespace {

void label(cv::Mat& img, const std::string& text, cv::Point org, double scale = 0.45,
           const cv::Scalar& colour = cv::Scalar::all(230)) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat draw_confusion_matrix(const std::vector<std::vector<std::size_t>>& counts,
                              const std::vector<std::string>& labels, const std::string& title) {
  const int n = static_cast<int>(counts.size());
  for (const auto& row : counts)
    if (static_cast<int>(row.size()) != n)
      throw InvalidParams("draw_confusion_matrix: the matrix must be square");
  if (static_cast<int>(labels.size()) != n)
    throw InvalidParams("draw_confusion_matrix: one label per row is needed");
  constexpr int kCell = 40, kMargin = 60;
  cv::Mat img(kMargin + n * kCell + 30, kMargin + n * kCell + 10, CV_8UC3, cv::Scalar::all(24));
  label(img, title, {8, 20}, 0.5);
  label(img, "estimate ->", {kMargin, 40}, 0.4);
  label(img, "truth", {4, 52}, 0.4);
  for (int r = 0; r < n; ++r) {
    std::size_t row_total = 0;
    for (std::size_t c : counts[static_cast<std::size_t>(r)]) row_total += c;
    label(img, labels[static_cast<std::size_t>(r)], {4, kMargin + r * kCell + 25}, 0.38);
    label(img, labels[static_cast<std::size_t>(r)], {kMargin + r * kCell + 4, kMargin + n * kCell + 18},
          0.38);
    for (int c = 0; c < n; ++c) {
      const std::size_t v = counts[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      const double share = row_total ? static_cast<double>(v) / static_cast<double>(row_total) : 0.0;
      const cv::Rect cell(kMargin + c * kCell, kMargin + r * kCell, kCell - 1, kCell - 1);
      // Green on the diagonal, red off it, brighter for a larger share of the row.
      const cv::Scalar colour = r == c ? cv::Scalar(40, 40 + 200 * share, 40)
                                       : cv::Scalar(40, 40, 40 + 215 * share);
      cv::rectangle(img, cell, colour, cv::FILLED);
      if (v) label(img, std::to_string(v), {cell.x + 4, cell.y + 25}, 0.4);
    }
  }
  return img;
}

cv::Mat plot_angles(const std::vector<AngleSeries>& series, const std::string& title,
                    const std::string& x_label, int width, int height) {
  if (width < 200 || height < 100) throw InvalidParams("plot_angles: at least 200 x 100 pixels");
  cv::Mat img(height, width, CV_8UC3, cv::Scalar::all(24));
  const int left = 50, right = width - 10, top = 30, bottom = height - 30;
  double x0 = 0.0, x1 = 1.0;
  bool any = false;
  for (const AngleSeries& s : series)
    for (const auto& p : s.points) {
      x0 = any ? std::min(x0, p.first) : p.first;
      x1 = any ? std::max(x1, p.first) : p.first;
      any = true;
    }
  if (x1 <= x0) x1 = x0 + 1.0;
  const auto at = [&](double x, double a) {
    return cv::Point(left + static_cast<int>((x - x0) / (x1 - x0) * (right - left)),
                     top + static_cast<int>((180.0 - wrap_deg(a)) / 360.0 * (bottom - top)));
  };
  for (int a = -180; a <= 180; a += 90) {
    const int y = at(x0, a == -180 ? -179.999 : a).y;
    cv::line(img, {left, y}, {right, y}, cv::Scalar::all(a == 0 ? 90 : 55), 1);
    label(img, std::to_string(a), {4, y + 4}, 0.38);
  }
  label(img, title, {left, 20}, 0.5);
  label(img, x_label, {right - 120, height - 8}, 0.4);
  int legend_x = left + 300;
  for (const AngleSeries& s : series) {
    // A line is broken where the series has a gap (3x its median step) or wraps at +-180.
    std::vector<double> steps;
    for (std::size_t i = 1; i < s.points.size(); ++i)
      steps.push_back(s.points[i].first - s.points[i - 1].first);
    double max_step = 0.0;
    if (!steps.empty()) {
      std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2),
                       steps.end());
      max_step = 3.0 * steps[steps.size() / 2];
    }
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto& [x, a] = s.points[i];
      const cv::Point p = at(x, a);
      if (s.dots) {
        cv::circle(img, p, 2, s.colour, cv::FILLED, cv::LINE_AA);
        continue;
      }
      if (i == 0) continue;
      const auto& [px, pa] = s.points[i - 1];
      if (x - px <= max_step && std::abs(wrap_deg(a) - wrap_deg(pa)) <= 180.0)
        cv::line(img, at(px, pa), p, s.colour, 2, cv::LINE_AA);
    }
    cv::rectangle(img, {legend_x, 12, 12, 8}, s.colour, cv::FILLED);
    label(img, s.name, {legend_x + 16, 20}, 0.4);
    legend_x += 40 + 8 * static_cast<int>(s.name.size());
  }
  return img;
}

}  // namespace orient
