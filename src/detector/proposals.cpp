// Candidate windows. Depth-guided: a person's metric size fixes the window's pixel size at their
// distance, so windows come from person-like blobs of the depth frame instead of a blind
// pyramid. The frame is sampled on a coarse grid, samples at torso and head heights above the
// floor are binned into a floor-plane occupancy grid, and each connected blob of cells proposes
// a few windows placed from its highest point (the head top) downward.
#include "proposals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "orient/error.hpp"

namespace orient::detail {
namespace {

// Occupancy of one floor cell, aggregated from the grid samples that fall in it.
struct Cell {
  int ix = 0, iy = 0;
  int count = 0;
  double sum_u = 0.0, sum_z = 0.0, sum_xg = 0.0, sum_yg = 0.0;
  float max_h = -std::numeric_limits<float>::infinity();
  int top_u = 0, top_v = std::numeric_limits<int>::max();
  float top_z = 0.0f, top_h = 0.0f;
  bool cut_top = false, cut_left = false, cut_right = false;
};

// A candidate person: the aggregate of some cells.
struct Blob {
  Cell sum;
  void add(const Cell& c) {
    Cell& s = sum;
    s.count += c.count;
    s.sum_u += c.sum_u;
    s.sum_z += c.sum_z;
    s.sum_xg += c.sum_xg;
    s.sum_yg += c.sum_yg;
    s.max_h = std::max(s.max_h, c.max_h);
    if (c.top_v < s.top_v || (c.top_v == s.top_v && c.top_h > s.top_h)) {
      s.top_v = c.top_v;
      s.top_u = c.top_u;
      s.top_z = c.top_z;
      s.top_h = c.top_h;
    }
    s.cut_top |= c.cut_top;
    s.cut_left |= c.cut_left;
    s.cut_right |= c.cut_right;
  }
  double depth() const { return sum.sum_z / sum.count; }
};

class Grid {
 public:
  Grid(double x_half_m, double y_max_m, double cell_m)
      : cell_(cell_m),
        x0_(-x_half_m),
        nx_(static_cast<int>(std::ceil(2.0 * x_half_m / cell_m))),
        ny_(static_cast<int>(std::ceil(y_max_m / cell_m))),
        index_(static_cast<std::size_t>(nx_) * ny_, -1) {}

  Cell* cell_at(double xg, double yg) {
    const int ix = static_cast<int>(std::floor((xg - x0_) / cell_));
    const int iy = static_cast<int>(std::floor(yg / cell_));
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return nullptr;
    int& slot = index_[static_cast<std::size_t>(iy) * nx_ + ix];
    if (slot < 0) {
      slot = static_cast<int>(cells_.size());
      cells_.push_back(Cell{});
      cells_.back().ix = ix;
      cells_.back().iy = iy;
    }
    return &cells_[static_cast<std::size_t>(slot)];
  }

  /// Connected components (8-neighbourhood) as lists of cell indices.
  std::vector<std::vector<int>> components() const {
    std::vector<int> label(cells_.size(), -1);
    std::vector<std::vector<int>> out;
    std::vector<int> stack;
    for (std::size_t seed = 0; seed < cells_.size(); ++seed) {
      if (label[seed] >= 0) continue;
      out.emplace_back();
      label[seed] = static_cast<int>(out.size() - 1);
      stack.assign(1, static_cast<int>(seed));
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        out.back().push_back(c);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cells_[c].ix + dx, y = cells_[c].iy + dy;
            if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
            const int n = index_[static_cast<std::size_t>(y) * nx_ + x];
            if (n >= 0 && label[n] < 0) {
              label[n] = label[seed];
              stack.push_back(n);
            }
          }
      }
    }
    return out;
  }

  const std::vector<Cell>& cells() const { return cells_; }
  /// Index into cells() of the cell at (ix, iy), -1 when it is empty or off the grid.
  int index(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return -1;
    return index_[static_cast<std::size_t>(iy) * nx_ + ix];
  }

 private:
  double cell_, x0_;
  int nx_, ny_;
  std::vector<int> index_;  // dense grid -> index into cells_, -1 = empty
  std::vector<Cell> cells_;
};

// A component wider than one person (a wall, people side by side) is cut at the peaks of its
// height profile along its longer floor axis: a head rises above the shoulders on both sides,
// a wall's top is flat. A side that ends within the peak radius counts as falling away.
std::vector<Blob> split_component(const std::vector<int>& members, const std::vector<Cell>& cells,
                                  const HogDepthDetectorParams& p) {
  int x0 = std::numeric_limits<int>::max(), x1 = std::numeric_limits<int>::min();
  int y0 = x0, y1 = x1;
  for (int m : members) {
    x0 = std::min(x0, cells[m].ix);
    x1 = std::max(x1, cells[m].ix);
    y0 = std::min(y0, cells[m].iy);
    y1 = std::max(y1, cells[m].iy);
  }
  const bool along_x = (x1 - x0) >= (y1 - y0);
  const int k0 = along_x ? x0 : y0, k1 = along_x ? x1 : y1;
  if ((k1 - k0 + 1) * p.cell_m <= p.max_single_blob_extent_m) {
    Blob b;
    for (int m : members) b.add(cells[m]);
    return {b};
  }
  const auto key = [&](const Cell& c) { return (along_x ? c.ix : c.iy) - k0; };
  const int n = k1 - k0 + 1;
  std::vector<float> profile(static_cast<std::size_t>(n), -std::numeric_limits<float>::infinity());
  for (int m : members) profile[key(cells[m])] = std::max(profile[key(cells[m])], cells[m].max_h);

  const int radius = std::max(1, static_cast<int>(std::lround(p.person_half_width_m / p.cell_m)));
  std::vector<Blob> out;
  for (int k = 0; k < n; ++k) {
    const float h = profile[k];
    if (!std::isfinite(h)) continue;
    bool peak = true;
    std::array<bool, 2> falls{k - radius < 0, k + radius >= n};
    for (int j = std::max(0, k - radius); j <= std::min(n - 1, k + radius) && peak; ++j) {
      if (j == k) continue;
      // Strict on the left, so that a flat head top yields one peak.
      peak = j < k ? profile[j] < h : profile[j] <= h;
      if (profile[j] <= h - p.peak_prominence_m) falls[j < k ? 0 : 1] = true;
    }
    if (!peak || !falls[0] || !falls[1]) continue;
    Blob b;
    for (int m : members)
      if (std::abs(key(cells[m]) - k) * p.cell_m <= p.person_half_width_m) b.add(cells[m]);
    out.push_back(b);
  }
  return out;
}

// Per head top of a component (HogDepthDetectorParams::split_at_heads), the cells within
// person_half_width_m of it that are nearer to it than to another; nothing with fewer than two.
// `component[i]` is cell i's component, so that a neighbouring blob's cells do not count.
std::vector<Blob> head_blobs(const std::vector<int>& members, const std::vector<int>& component,
                             const Grid& grid, const HogDepthDetectorParams& p) {
  // A cell reaching the top of the height band is cut there: a wall, a door or a tall cupboard.
  constexpr float kBandTopMarginM = 0.05f;
  const std::vector<Cell>& cells = grid.cells();
  const int reach = static_cast<int>(std::ceil(p.person_half_width_m / p.cell_m));
  const double head_r2 = std::pow(p.head_radius_m / p.cell_m, 2);
  const double half_w2 = std::pow(p.person_half_width_m / p.cell_m, 2);
  const auto centre = [&](const Cell& c) {
    return Eigen::Vector2d(c.sum_xg / c.count, c.sum_yg / c.count);
  };
  std::vector<int> heads;
  for (int a : members) {
    const Cell& c = cells[a];
    if (c.max_h < p.min_top_height_m || c.max_h > p.max_point_height_m - kBandTopMarginM) continue;
    // Across the line of sight from the camera (G's origin) to the cell: left and right.
    const Eigen::Vector2d at = centre(c);
    const Eigen::Vector2d ray = at.normalized();
    bool highest = true;
    std::array<bool, 2> falls{false, false};
    for (int dy = -reach; dy <= reach && highest; ++dy)
      for (int dx = -reach; dx <= reach && highest; ++dx) {
        const int b = grid.index(c.ix + dx, c.iy + dy);
        const double d2 = dx * dx + dy * dy;
        if (b < 0 || b == a || component[b] != component[a] || d2 > half_w2) continue;
        const float h = cells[b].max_h;
        if (d2 <= head_r2 && (h > c.max_h || (h == c.max_h && b < a))) highest = false;
        const Eigen::Vector2d off = centre(cells[b]) - at;
        const double across = ray.x() * off.y() - ray.y() * off.x();
        if (std::abs(across) >= 0.5 * p.cell_m && h <= c.max_h - p.peak_prominence_m)
          falls[across > 0.0] = true;
      }
    if (highest && falls[0] && falls[1]) heads.push_back(a);
  }
  if (heads.size() < 2) return {};
  std::vector<Blob> out(heads.size());
  for (int m : members) {
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < heads.size(); ++k) {
      const double d2 = std::pow(cells[m].ix - cells[heads[k]].ix, 2) +
                        std::pow(cells[m].iy - cells[heads[k]].iy, 2);
      if (d2 < best) {
        best = d2;
        nearest = k;
      }
    }
    if (best <= half_w2) out[nearest].add(cells[m]);
  }
  return out;
}

// Row where the head really ends: the grid found a sample up to grid_step_px below it.
int refine_top_row(const DepthAccess& depth, const Cell& top, int step) {
  int v = top.top_v;
  for (int r = top.top_v - 1; r >= std::max(0, top.top_v - step + 1); --r) {
    const float d = depth.at(top.top_u, r);
    if (!(d > 0.0f && std::abs(d - top.top_z) < 0.2f)) break;
    v = r;
  }
  return v;
}

}  // namespace

void check_frame(const DepthFrame& frame, const Camera& camera) {
  camera.validate();
  frame.validate("depth frame");
  if (frame.width() != camera.pinhole.width || frame.height() != camera.pinhole.height)
    throw BadInput("depth frame", "the frame is " + std::to_string(frame.width()) + "x" +
                                      std::to_string(frame.height()) + " but the camera is " +
                                      std::to_string(camera.pinhole.width) + "x" +
                                      std::to_string(camera.pinhole.height));
}

std::vector<WindowGroup> depth_guided_windows(const DepthAccess& depth, const Camera& camera,
                                              const HogDepthDetectorParams& p) {
  const PinholeCamera& cam = camera.pinhole;
  const Eigen::Isometry3d g_from_c = camera.ground.ground_from_camera();
  const Eigen::Matrix3d r = g_from_c.linear();
  const Eigen::Vector3d t = g_from_c.translation();
  // Pitch can carry points a little beyond max_range horizontally; 1.3 leaves room for it.
  const double reach = 1.3 * p.max_range_m;
  const double tan_half = std::max(cam.cx + 0.5, cam.width - cam.cx - 0.5) / cam.fx;
  Grid grid(reach * tan_half + p.cell_m, reach, p.cell_m);

  const int step = p.grid_step_px;
  const int first = step / 2;
  // A blob reaching a side of what the sensor sees is cut, as by the image's border. At the top,
  // a Kinect's band without depth only takes a near person's head top: the seen top still
  // places the window better than an assumed head height (position-grid at 1 m).
  const cv::Rect& view = depth.view();
  std::vector<int> cols;
  for (int u = first; u < depth.width(); u += step) cols.push_back(u);
  std::vector<float> row(cols.size());
  for (int v = first; v < depth.height(); v += step) {
    const double b = (v - cam.cy) / cam.fy;
    depth.sample_row(v, cols.data(), static_cast<int>(cols.size()), row.data());
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const int u = cols[i];
      const float z = row[i];
      if (!(z >= p.min_range_m && z <= p.max_range_m)) continue;
      const Eigen::Vector3d pc((u - cam.cx) / cam.fx * z, b * z, z);
      const Eigen::Vector3d pg = r * pc + t;
      if (pg.z() < p.min_point_height_m || pg.z() > p.max_point_height_m) continue;
      Cell* c = grid.cell_at(pg.x(), pg.y());
      if (!c) continue;
      ++c->count;
      c->sum_u += u;
      c->sum_z += z;
      c->sum_xg += pg.x();
      c->sum_yg += pg.y();
      c->max_h = std::max(c->max_h, static_cast<float>(pg.z()));
      if (v < c->top_v) {
        c->top_v = v;
        c->top_u = u;
        c->top_z = z;
        c->top_h = static_cast<float>(pg.z());
      }
      c->cut_top |= v == first;
      c->cut_left |= u - step < view.x;
      c->cut_right |= u + step >= view.x + view.width;
    }
  }

  const std::vector<std::vector<int>> components = grid.components();
  std::vector<int> component;  // each cell's, for the head blobs
  if (p.split_at_heads) {
    component.resize(grid.cells().size());
    for (std::size_t k = 0; k < components.size(); ++k)
      for (int m : components[k]) component[static_cast<std::size_t>(m)] = static_cast<int>(k);
  }
  std::vector<Blob> blobs;
  for (const std::vector<int>& comp : components) {
    std::vector<Blob> found = split_component(comp, grid.cells(), p);
    // Beside the split's slices: a slice spans the blob's whole depth, so it also holds the
    // people in front of and behind its head, and its windows sit between them.
    if (p.split_at_heads)
      for (const Blob& h : head_blobs(comp, component, grid, p)) found.push_back(h);
    for (const Blob& b : found)
      if (b.sum.count >= p.min_blob_points && (b.sum.max_h >= p.min_top_height_m || b.sum.cut_top))
        blobs.push_back(b);
  }
  std::sort(blobs.begin(), blobs.end(),
            [](const Blob& a, const Blob& b) { return a.depth() < b.depth(); });

  std::vector<WindowGroup> groups;
  int proposed = 0;
  for (const Blob& b : blobs) {
    if (proposed >= p.max_candidates) break;
    const Cell& s = b.sum;
    const double xg = s.sum_xg / s.count, yg = s.sum_yg / s.count;
    const double head_top_m = s.cut_top ? p.cut_head_top_m : s.top_h;
    const double centre = s.sum_u / s.count + 0.5;  // box coordinates: pixel u spans [u, u+1)
    const int middle = p.body_height_steps / 2;
    WindowGroup g;
    bool have_middle = false;
    for (int k = 0; k < p.body_height_steps; ++k) {
      const double body_m =
          p.body_height_steps == 1
              ? 0.5 * (p.min_body_height_m + p.max_body_height_m)
              : p.min_body_height_m +
                    k * (p.max_body_height_m - p.min_body_height_m) / (p.body_height_steps - 1);
      Box window = window_at(camera, xg, yg, head_top_m, body_m, centre, p.layout);
      if (!(window.h > 1.0)) continue;
      if (!s.cut_top) window.y = refine_top_row(depth, s, step);  // the seen head top
      if (k < middle) {
        g.smaller.insert(g.smaller.begin(), window);
      } else if (k > middle) {
        g.larger.push_back(window);
      } else {
        g.first = window;
        have_middle = true;
        // Cut by a side border, the visible centroid lies inside of the body's centre.
        if (s.cut_left)
          g.shifted.push_back({window.x - 0.25 * window.w, window.y, window.w, window.h});
        if (s.cut_right)
          g.shifted.push_back({window.x + 0.25 * window.w, window.y, window.w, window.h});
      }
    }
    if (!have_middle) continue;
    // Within max_candidates, a blob's last windows in flatten's order go first.
    std::size_t budget = static_cast<std::size_t>(p.max_candidates - proposed - 1);
    for (std::vector<Box>* v : {&g.shifted, &g.smaller, &g.larger}) {
      v->resize(std::min(v->size(), budget));
      budget -= v->size();
    }
    proposed += static_cast<int>(1 + g.shifted.size() + g.smaller.size() + g.larger.size());
    groups.push_back(std::move(g));
  }
  return groups;
}

Box window_at(const Camera& camera, double xg, double yg, double head_top_m, double body_m,
              double centre_x, const HogDepthLayout& layout) {
  const Eigen::Isometry3d c_from_g = camera.ground.ground_from_camera().inverse();
  const auto row_of = [&](double zg) {
    return camera.pinhole.project(c_from_g * Eigen::Vector3d(xg, yg, zg)).y();
  };
  const double top = row_of(head_top_m);
  const double h = row_of(head_top_m - body_m) - top;
  const double w = h * layout.window_width_px / layout.window_height_px;
  // The camera puts pixel v's centre at v; box edges lie on pixel borders.
  return {centre_x - 0.5 * w, top + 0.5, w, h};
}

std::vector<Box> flatten(const std::vector<WindowGroup>& groups) {
  std::vector<Box> out;
  for (const WindowGroup& g : groups) {
    out.push_back(g.first);
    for (const std::vector<Box>* v : {&g.shifted, &g.smaller, &g.larger})
      out.insert(out.end(), v->begin(), v->end());
  }
  return out;
}

std::vector<Box> multiscale_windows(int width, int height, const Camera& camera,
                                    const HogDepthDetectorParams& p) {
  const double f = camera.pinhole.fy;
  const double aspect = static_cast<double>(p.layout.window_width_px) / p.layout.window_height_px;
  const double h_max =
      std::min(f * p.max_body_height_m / p.min_range_m, std::min<double>(height, width / aspect));
  std::vector<Box> windows;
  for (double h = f * p.min_body_height_m / p.max_range_m; h <= h_max; h *= p.scale_step) {
    const double w = aspect * h;
    const double stride =
        h * p.multiscale_stride_cells * p.layout.cell_px / p.layout.window_height_px;
    for (double y = 0.0; y + h <= height; y += stride)
      for (double x = 0.0; x + w <= width; x += stride) windows.push_back({x, y, w, h});
  }
  return windows;
}

}  // namespace orient::detail
