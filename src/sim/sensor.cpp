#include "orient/sim/sensor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

constexpr std::array<const char*, 4> kKindNames = {"ideal", "kinect1", "tof", "stereo"};
constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();
// The window effect reaches at most this far; more would need a different model of the matcher.
constexpr int kMaxFattenPx = 4;

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(fmt::format("SensorParams.{} {}", field, why));
}
bool finite_nonneg(double x) { return std::isfinite(x) && x >= 0.0; }
bool unit_interval(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

// ---------------------------------------------------------------------------------------------
// Randomness. One cv::RNG per apply() call, seeded from (seed, kind) through splitmix64 so that
// nearby seeds give unrelated streams and cv::RNG never sees its degenerate state 0.

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27U)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31U);
}

cv::RNG make_rng(std::uint64_t seed, SensorKind kind) {
  const std::uint64_t s = splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(kind) + 1U));
  return cv::RNG(s == 0 ? 1 : s);
}

/// Scratch images and rows reused from one apply() to the next. Allocating the dozen full-size
/// intermediates afresh every frame costs more than the models' arithmetic (new pages fault in),
/// so each model keeps one workspace; every buffer is fully rewritten before it is read, so what
/// a previous frame left there never shows.
struct Workspace {
  cv::Mat hidden, borrowed, edges;  // CV_8UC1
  cv::Mat inv_z;                    // CV_32FC1 1 / depth, 0 = no hit
  cv::Mat disp;                     // CV_32FC1 disparity, pixels
  std::array<cv::Mat, kMaxFattenPx + 1> grown;
  cv::Mat rough, noise, lowfreq, field;  // storage of the random fields
  cv::Mat white, noise_full, lowfreq_full;
  std::vector<float> col, sv, reach, row, field_row;
  cv::Mat excess, excess_fine, gain;
  cv::Mat keep_raw, keep;  // material_keep(): CV_32FC1
};

/// A model's workspace for one apply() call: the shared one when it is free, else (a concurrent
/// call holds it) a private one, so apply() stays thread-safe.
class Lease {
 public:
  Lease(std::mutex& mu, Workspace& shared)
      : lock_(mu, std::try_to_lock), ws_(lock_.owns_lock() ? &shared : &local_) {}
  Workspace& operator*() const { return *ws_; }

 private:
  std::unique_lock<std::mutex> lock_;
  Workspace local_;
  Workspace* ws_;
};

/// Phi(g), the standard normal CDF, by table: turns a Gaussian field into uniform numbers so that a
/// smooth field can decide losses with a given probability while keeping its blobby shape.
class NormalCdf {
 public:
  NormalCdf() {
    for (std::size_t i = 0; i < table_.size(); ++i) {
      const double g = -kRange + 2.0 * kRange * static_cast<double>(i) / (table_.size() - 1);
      table_[i] = static_cast<float>(0.5 * std::erfc(-g / std::sqrt(2.0)));
    }
  }
  float operator()(float g) const {
    const float x = (g + kRange) * kScale;
    if (!(x > 0.f)) return 0.f;
    const auto i = static_cast<std::size_t>(x + 0.5f);
    return i < table_.size() ? table_[i] : 1.f;
  }

 private:
  static constexpr float kRange = 5.f;
  std::array<float, 4097> table_{};
  static constexpr float kScale = 4096.f / (2.f * kRange);
};

/// A zero-mean, unit-std Gaussian random field over the image: full-resolution values, a coarse
/// grid read bilinearly (pixel centres map as in cv::resize) where it varies slowly, or white
/// noise drawn on demand where only a few pixels ask for it (no correlation to keep).
class Field {
 public:
  Field() = default;  // white
  Field(cv::Mat values, int step) : values_(std::move(values)), step_(step) {}

  /// Reads one image row of the field: a coarse field blends its two grid rows once, so that
  /// each read is one linear interpolation.
  class Row {
   public:
    Row(const Field& f, int v, std::vector<float>& buffer) {
      if (f.step_ == 1) {
        direct_ = f.values_.ptr<float>(v);
      } else if (f.step_ > 1) {
        inv_ = 1.f / static_cast<float>(f.step_);
        const float y = (static_cast<float>(v) + 0.5f) * inv_ - 0.5f;
        // Truncation floors y >= 0; the first half cell clamps to node 0.
        const int y0 = y > 0.f ? static_cast<int>(y) : 0;
        const float fy = y > 0.f ? y - static_cast<float>(y0) : 0.f;
        const float* r0 = f.values_.ptr<float>(y0);
        const float* r1 = f.values_.ptr<float>(y0 + 1);
        buffer.resize(static_cast<std::size_t>(f.values_.cols));
        for (int i = 0; i < f.values_.cols; ++i) buffer[i] = r0[i] + fy * (r1[i] - r0[i]);
        blended_ = buffer.data();
      }
    }
    /// The field's value at column u; a white field draws it from rng.
    float normal(int u, cv::RNG& rng) const {
      if (direct_) return direct_[u];
      if (!blended_) return static_cast<float>(rng.gaussian(1.0));
      const float x = (static_cast<float>(u) + 0.5f) * inv_ - 0.5f;
      const int x0 = x > 0.f ? static_cast<int>(x) : 0;
      const float fx = x > 0.f ? x - static_cast<float>(x0) : 0.f;
      return blended_[x0] + fx * (blended_[x0 + 1] - blended_[x0]);
    }
    /// Phi of the field's value, uniform on [0, 1).
    float uniform(int u, cv::RNG& rng, const NormalCdf& cdf) const {
      return direct_ || blended_ ? cdf(normal(u, rng)) : rng.uniform(0.f, 1.f);
    }

   private:
    const float* direct_ = nullptr;
    const float* blended_ = nullptr;
    float inv_ = 1.f;
  };
  /// The field at full resolution, `size` pixels: the values themselves or a view of `storage`.
  /// Not for a white field.
  cv::Mat full(cv::Size size, cv::Mat& storage) const {
    if (step_ == 1) return values_;
    storage.create(values_.rows * step_, values_.cols * step_, CV_32FC1);
    cv::resize(values_, storage, storage.size(), 0, 0, cv::INTER_LINEAR);
    return storage(cv::Rect(0, 0, size.width, size.height));
  }

 private:
  cv::Mat values_;
  int step_ = 0;
};

/// A Field of `size` whose correlation length (Gaussian sigma) is corr_px, its values kept in
/// `storage`. Short lengths blur white noise at full resolution (normalised exactly by the
/// kernel's energy); from 2.5 px on it is drawn on a grid of cells a fraction of that length,
/// which costs a fraction of a full-size draw and keeps the std between nodes within ~8 % of 1.
/// What gets blurred is unit-variance uniform noise: the blur sums a dozen or more samples, so
/// the result is Gaussian anyway, and uniforms cost half as much.
Field correlated_normal(cv::Size size, double corr_px, cv::RNG& rng, Workspace& ws,
                        cv::Mat& storage) {
  if (corr_px < 0.3) {
    storage.create(size, CV_32FC1);
    rng.fill(storage, cv::RNG::NORMAL, 0.0, 1.0);
    return {storage, 1};
  }
  constexpr double kCoarseSigmaCells = 1.25;
  const int step = corr_px < 2.5 ? 1 : static_cast<int>(std::lround(corr_px / kCoarseSigmaCells));
  const double sigma = corr_px / step;
  const int ksize = 2 * static_cast<int>(std::ceil(2.0 * sigma)) + 1;  // +-2 sigma
  cv::Mat k = cv::getGaussianKernel(ksize, sigma, CV_32F);
  // Blurring unit white noise with k (x) k leaves a std of k.k; scaling k by 1/sqrt(k.k) for
  // each of the two passes brings it back to 1.
  k *= 1.0 / std::sqrt(k.dot(k));
  const double half_width = std::sqrt(3.0);  // U(-a, a) has variance a^2 / 3
  // The coarse grid covers the image plus one node of margin for the bilinear reads.
  const cv::Size grid =
      step == 1 ? size
                : cv::Size((size.width + step - 1) / step + 1, (size.height + step - 1) / step + 1);
  ws.white.create(grid, CV_32FC1);
  rng.fill(ws.white, cv::RNG::UNIFORM, -half_width, half_width);
  storage.create(grid, CV_32FC1);
  cv::sepFilter2D(ws.white, storage, CV_32F, k, k, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  return {storage, step};
}

/// As correlated_normal(), for a field read at a few pixels only: below 0.3 px of correlation
/// it is white noise drawn on demand instead of a full image.
Field sparse_field(cv::Size size, double corr_px, cv::RNG& rng, Workspace& ws, cv::Mat& storage) {
  return corr_px < 0.3 ? Field() : correlated_normal(size, corr_px, rng, ws, storage);
}

// ---------------------------------------------------------------------------------------------
// Geometry shared by the models.

void check_image(const cv::Mat& m, const char* name, const PinholeCamera& cam) {
  const std::string what = std::string("RenderedFrame.") + name;
  if (m.empty()) throw BadInput(what, "is empty");
  if (m.type() != CV_32FC1) throw BadInput(what, "must be CV_32FC1");
  if (m.cols != cam.width || m.rows != cam.height) {
    throw BadInput(what, fmt::format("is {}x{} but the camera is {}x{}", m.cols, m.rows, cam.width,
                                     cam.height));
  }
}

/// What apply() promises to check: the camera, the depth and, for the physical models, the
/// material images.
void check_frame(const RenderedFrame& in, const PinholeCamera& cam, bool material) {
  cam.validate();
  check_image(in.depth_m, "depth_m", cam);
  if (!material) return;
  check_image(in.ir_albedo, "ir_albedo", cam);
  check_image(in.cos_incidence, "cos_incidence", cam);
}

/// ws.inv_z = 1 / depth: 0 for no hit (OpenCV's divide gives 0 for 0 and for infinity), NaN
/// included.
void inverse_depth(const cv::Mat& depth, Workspace& ws) {
  cv::divide(1.0, depth, ws.inv_z);
  cv::patchNaNs(ws.inv_z, 0.0);
}

/// Whether two neighbouring depths (or disparities; the test is symmetric in z and 1/z to first
/// order) lie on two sides of a depth edge: they differ by more than rel of the larger. A reading
/// next to no reading (0) is an edge too, two empty pixels are not. keep = 1 - rel. Written as
/// min < keep * max, one comparison without branches, so that loops over it vectorise.
inline bool across_edge(float a, float b, float keep) {
  return std::min(a, b) < keep * std::max(a, b);
}

/// Sets `edges` (CV_8UC1) to 1 on both sides of every edge (4-neighbourhood) that
/// across(a, b) finds between neighbouring values, 0 elsewhere.
template <class Across>
void edge_pixels(const cv::Mat& img, Across across, cv::Mat& edges) {
  edges.create(img.size(), CV_8UC1);
  const int w = img.cols;
  for (int v = 0; v < img.rows; ++v) {
    const float* r = img.ptr<float>(v);
    // Outside the image the neighbour is the pixel itself, which is never across an edge.
    const float* above = v > 0 ? img.ptr<float>(v - 1) : r;
    const float* below = v + 1 < img.rows ? img.ptr<float>(v + 1) : r;
    std::uint8_t* e = edges.ptr<std::uint8_t>(v);
    const auto at = [&](int u, int ul, int ur) {
      return static_cast<std::uint8_t>(across(r[u], r[ul]) | across(r[u], r[ur]) |
                                       across(r[u], above[u]) | across(r[u], below[u]));
    };
    e[0] = at(0, 0, std::min(1, w - 1));
    for (int u = 1; u + 1 < w; ++u) e[u] = at(u, u - 1, u + 1);
    if (w > 1) e[w - 1] = at(w - 1, w - 2, w - 1);
  }
}

/// Depth edges by relative jump (see across_edge).
void depth_edges(const cv::Mat& depth, float rel, cv::Mat& edges) {
  const float keep = 1.f - rel;
  edge_pixels(
      depth, [keep](float a, float b) { return across_edge(a, b, keep); }, edges);
}

/// Disparity edges: a jump of more than jump_px, or a reading next to none. A matcher's window
/// follows smaller steps (an arm in front of the chest) without trouble.
void disparity_edges(const cv::Mat& disp, float jump_px, cv::Mat& edges) {
  edge_pixels(
      disp,
      [jump_px](float a, float b) {
        return ((a > 0.f) != (b > 0.f)) | (std::abs(a - b) > jump_px);
      },
      edges);
}

constexpr std::uint8_t kOccluded = 1;   // something nearer is in the way of the other centre
constexpr std::uint8_t kOutOfView = 2;  // outside the other centre's image: no match can exist

/// Marks the pixels whose surface point a centre displaced by offset_m along the camera's x axis
/// cannot see: unlit by a projector there, or unmatched by a second imager there. The rig is
/// rectified, so a point at depth z in column u lies in the centre's column u - fx*offset_m/z of
/// the same row, and whatever hides it from the centre lies on the centre's side of it in the
/// row. A pixel is kOccluded when a surface at least rel*z nearer covers its (rounded) column in
/// the centre's view, surfaces spanning the columns between connected neighbours (thin or
/// slanted surfaces leave no gaps). With inside_view, points outside the centre's image (taken to
/// be as wide as the camera's) are kOutOfView.
/// A running extreme of the centre's columns, swept from the centre's side, finds the few pixels
/// that anything can cover; only those search their row for the cover.
void mark_hidden_from(const cv::Mat& z, const cv::Mat& inv_z, double fx, double offset_m,
                      bool inside_view, float rel, Workspace& ws, cv::Mat& hidden) {
  const int w = z.cols;
  const auto k = static_cast<float>(fx * offset_m);
  const float keep = 1.f - rel;
  // Walking away from the pixel towards the centre's side is +dir; s = sgn * column grows
  // along that walk on a surface the centre sees, and an occluder has s <= the pixel's s.
  const int dir = offset_m > 0.0 ? 1 : -1;
  const float sgn = static_cast<float>(dir);
  std::vector<float>& col = ws.col;
  // s, beyond every reach without a reading (kFar, not infinity, so that arithmetic selects).
  constexpr float kFar = 1e30f;
  std::vector<float>& sv = ws.sv;
  std::vector<float>& reach = ws.reach;  // min s over the pixel and everything beyond it
  col.resize(static_cast<std::size_t>(w));
  sv.resize(static_cast<std::size_t>(w));
  reach.resize(static_cast<std::size_t>(w));
  for (int v = 0; v < z.rows; ++v) {
    const float* zr = z.ptr<float>(v);
    const float* iz = inv_z.ptr<float>(v);
    std::uint8_t* h = hidden.ptr<std::uint8_t>(v);
    // Branch-free (inv_z >= 0; 0 = no reading, whose s is pushed out of reach) so it vectorises.
    for (int u = 0; u < w; ++u) {
      col[u] = static_cast<float>(u) - k * iz[u];
      sv[u] = sgn * col[u] + kFar * static_cast<float>(iz[u] <= 0.f);
    }
    if (inside_view) {
      const float right_end = static_cast<float>(w) - 0.5f;
      for (int u = 0; u < w; ++u) {
        const bool out = (iz[u] > 0.f) & ((col[u] < -0.5f) | (col[u] > right_end));
        h[u] = out ? kOutOfView : h[u];
      }
    }
    float m = 2.f * kFar;
    if (dir > 0) {
      for (int u = w - 1; u >= 0; --u) reach[u] = m = std::min(m, sv[u]);
    } else {
      for (int u = 0; u < w; ++u) reach[u] = m = std::min(m, sv[u]);
    }
    const auto valid = [&](int u) { return u >= 0 && u < w && iz[u] > 0.f; };
    const int first = dir > 0 ? 0 : 1, stop = dir > 0 ? w - 1 : w;
    for (int u = first; u < stop; ++u) {
      const float su = sv[u];
      // Nothing beyond projects onto this column (the common case; also no reading: su ~ kFar).
      if (!(reach[u + dir] <= su + 0.5f) || su > 0.5f * kFar || h[u] != 0) continue;
      const float c = std::floor(col[u] + 0.5f);
      const float limit = zr[u] * keep;
      for (int q = u + dir; q >= 0 && q < w && reach[q] <= su + 0.5f; q += dir) {
        if (!valid(q)) continue;
        const int q2 = q + dir;
        bool covered = false;
        float zc = 0.f;
        if (valid(q2) && !across_edge(zr[q], zr[q2], keep)) {
          const float a = std::min(col[q], col[q2]), b = std::max(col[q], col[q2]);
          if (c >= a && c <= b) {
            const float t = col[q2] != col[q] ? (c - col[q]) / (col[q2] - col[q]) : 0.f;
            zc = zr[q] + t * (zr[q2] - zr[q]);
            covered = true;
          }
        } else if (!valid(q - dir) || across_edge(zr[q - dir], zr[q], keep)) {
          // An isolated pixel covers its own rounded column; a run's last pixel is covered by
          // the segment that reaches it.
          covered = std::floor(col[q] + 0.5f) == c;
          zc = zr[q];
        }
        if (covered && zc < limit) {
          h[u] = kOccluded;
          break;
        }
      }
    }
  }
}

/// Block matching's correlation window (structured light and stereo alike). A window straddling
/// a depth edge holds both surfaces and the match locks onto the nearer one, so the foreground
/// grows by about half a window into its surroundings -- over the background and into the
/// invalid band beside it alike -- while the band's far end stays put (the real Kinect frames
/// say so: their bands are the geometric width less the foreground's growth on both sides of a
/// person). The reach r is drawn per pixel from `rough` (unit Gaussian field) so contours come
/// out rough and blobby. ws.disp (pixels, 0 = none) is updated in place and ws.borrowed set to 1
/// where a pixel took a neighbour's value, whose own material then no longer decides whether it
/// is lost. A pixel's own disparity is fb * ws.inv_z. kOutOfView pixels of ws.hidden stay empty:
/// their match would lie outside the other image.
void apply_window(float fb, double fatten_px, double jitter_px, float rel, const Field& rough,
                  cv::RNG& rng, Workspace& ws) {
  const int reach = std::min(kMaxFattenPx, static_cast<int>(std::ceil(fatten_px + 2 * jitter_px)));
  if (reach == 0) return;
  // Alternating cross and square steps grow an octagon, close to a disk.
  const cv::Mat cross = cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3));
  ws.grown[0] = ws.disp;
  for (int k = 1; k <= reach; ++k) {
    cv::dilate(ws.grown[k - 1], ws.grown[k], k % 2 == 1 ? cross : cv::Mat());
  }
  // In place: each pixel reads only its own old value and the grown images.
  const auto f = static_cast<float>(fatten_px) + 0.5f, j = static_cast<float>(jitter_px);
  const int w = ws.disp.cols;
  ws.row.resize(static_cast<std::size_t>(w));
  for (int v = 0; v < ws.disp.rows; ++v) {
    const float* d = ws.disp.ptr<float>(v);
    const float* iz = ws.inv_z.ptr<float>(v);
    const float* far = ws.grown[static_cast<std::size_t>(reach)].ptr<float>(v);
    const std::uint8_t* h = ws.hidden.ptr<std::uint8_t>(v);
    float* o = ws.disp.ptr<float>(v);
    std::uint8_t* b = ws.borrowed.ptr<std::uint8_t>(v);
    // The widest reach bounds every narrower one: most pixels have nothing nearer in it, which a
    // branch-free (vectorised) pass finds first.
    float* nearer = ws.row.data();
    const Field::Row rough_row(rough, v, ws.field_row);
    for (int u = 0; u < w; ++u) {
      nearer[u] = far[u] > std::max(d[u], fb * iz[u]) * (1.f + rel) ? 1.f : 0.f;
    }
    for (int u = 0; u < w; ++u) {
      if (nearer[u] == 0.f || h[u] == kOutOfView) continue;
      // Truncating r + 0.5 rounds r >= 0; negative r clamps to 0 either way.
      const int k = std::clamp(static_cast<int>(f + j * rough_row.normal(u, rng)), 0, reach);
      if (k == 0) continue;
      const float near = ws.grown[static_cast<std::size_t>(k)].ptr<float>(v)[u];
      // Only a surface nearer than the pixel's own (or than nothing) takes it over.
      if (near <= std::max(d[u], fb * iz[u]) * (1.f + rel)) continue;
      o[u] = near;
      b[u] = 1;
    }
  }
}

/// Readings outside [min_range_m, max_range_m] (and NaN) go; branch-free so it vectorises.
void cut_range(cv::Mat& z, const SensorParams& p) {
  const auto lo = static_cast<float>(p.min_range_m), hi = static_cast<float>(p.max_range_m);
  for (int v = 0; v < z.rows; ++v) {
    float* r = z.ptr<float>(v);
    for (int u = 0; u < z.cols; ++u) r[u] = r[u] >= lo && r[u] <= hi ? r[u] : 0.f;
  }
}

/// The invalid margins of the output image.
void clear_borders(cv::Mat& z, const SensorParams& p) {
  const auto clear = [&z](int x, int y, int w, int h) {
    const cv::Rect r = cv::Rect(x, y, w, h) & cv::Rect(0, 0, z.cols, z.rows);
    if (!r.empty()) z(r).setTo(0.f);
  };
  clear(0, 0, p.border_left_px, z.rows);
  clear(z.cols - p.border_right_px, 0, p.border_right_px, z.rows);
  clear(0, 0, z.cols, p.border_top_px);
  clear(0, z.rows - p.border_bottom_px, z.cols, p.border_bottom_px);
}

inline float clamp01(float x) { return std::min(1.f, std::max(0.f, x)); }

/// How likely the sensor's own light comes back strong enough, ws.keep (CV_32FC1, 0..1): the
/// product of the loss ramps of the signal albedo * |cos| / (z / 1 m)^2 and of |cos incidence|
/// (0 without a hit; z from ws.inv_z). A matcher correlates a window and succeeds when enough of
/// it sees the pattern, so a triangulating sensor takes the mean over window_px (a one-pixel
/// crease at the limb of a surface does not stop it); window_px 1 = per pixel.
void material_keep(const RenderedFrame& in, const SensorParams& p, int window_px, Workspace& ws) {
  const auto s_lo = static_cast<float>(p.signal_low), s_hi = static_cast<float>(p.signal_high);
  const auto c_lo = static_cast<float>(p.grazing_cos_low);
  const auto c_hi = static_cast<float>(p.grazing_cos_high);
  // A ramp of zero width is a step at its end.
  const float inv_s = s_hi > s_lo ? 1.f / (s_hi - s_lo) : 1e30f;
  const float inv_c = c_hi > c_lo ? 1.f / (c_hi - c_lo) : 1e30f;
  cv::Mat& keep = window_px > 1 ? ws.keep_raw : ws.keep;
  keep.create(in.depth_m.size(), CV_32FC1);
  const int w = keep.cols;
  for (int v = 0; v < keep.rows; ++v) {
    const float* iz = ws.inv_z.ptr<float>(v);
    const float* alb = in.ir_albedo.ptr<float>(v);
    const float* cs = in.cos_incidence.ptr<float>(v);
    float* k = keep.ptr<float>(v);
    // Two simple loops: GCC vectorises each, not their fusion.
    for (int u = 0; u < w; ++u) {
      k[u] = clamp01((alb[u] * std::abs(cs[u]) * iz[u] * iz[u] - s_lo) * inv_s);
    }
    for (int u = 0; u < w; ++u) k[u] *= clamp01((std::abs(cs[u]) - c_lo) * inv_c);
  }
  if (window_px > 1) {
    // The window mean as a separable filter: OpenCV's float boxFilter is ~4x slower.
    const cv::Mat box(window_px, 1, CV_32F, cv::Scalar(1.0 / window_px));
    cv::sepFilter2D(ws.keep_raw, ws.keep, CV_32F, box, box, cv::Point(-1, -1), 0.0,
                    cv::BORDER_REPLICATE);
  }
}

/// The last step of every physical model. Readings outside the range go; the material's keep
/// probability (ws.keep), depth edges and the far range ramp multiply into one, and a pixel is
/// dropped when Phi(field) >= it, so losses come in blobs the size of the field's correlation;
/// then the margins go. `borrowed` (may be empty) marks pixels whose value came from a
/// neighbour: their own material is not what was measured.
void drop_readings(cv::Mat& z, const cv::Mat& edges, const cv::Mat& borrowed, const SensorParams& p,
                   const Field& field, cv::RNG& rng, const NormalCdf& cdf, Workspace& ws) {
  const auto keep_edge = static_cast<float>(1.0 - p.edge_hole_prob);
  const auto lo = static_cast<float>(p.min_range_m), hi = static_cast<float>(p.max_range_m);
  const auto ramp = static_cast<float>(p.range_ramp_m);
  const float ramp_start = ramp > 0.f ? hi - ramp : kInf;
  const float inv_ramp = ramp > 0.f ? 1.f / ramp : 0.f;
  for (int v = 0; v < z.rows; ++v) {
    float* zo = z.ptr<float>(v);
    const float* km = ws.keep.ptr<float>(v);
    const std::uint8_t* e = edges.ptr<std::uint8_t>(v);
    const std::uint8_t* b = borrowed.empty() ? nullptr : borrowed.ptr<std::uint8_t>(v);
    const Field::Row field_row(field, v, ws.field_row);
    for (int u = 0; u < z.cols; ++u) {
      const float r = zo[u];
      if (!(r >= lo && r <= hi)) {
        zo[u] = 0.f;
        continue;
      }
      if (r == 0.f) continue;  // min_range_m may be 0
      float keep = (b && b[u]) ? 1.f : km[u];
      if (e[u]) keep *= keep_edge;
      if (r > ramp_start) keep *= std::max(0.f, 1.f - (r - ramp_start) * inv_ramp);
      if (keep >= 1.f) continue;
      if (keep <= 0.f || field_row.uniform(u, rng, cdf) >= keep) zo[u] = 0.f;
    }
  }
  clear_borders(z, p);
}

// ---------------------------------------------------------------------------------------------
// The models.

class IdealSensor final : public SensorModel {
 public:
  explicit IdealSensor(const SensorParams& p) : SensorModel(p) {}
  cv::Mat apply(const RenderedFrame& in, const PinholeCamera& cam,
                std::uint64_t /*seed*/) const override {
    check_frame(in, cam, false);
    cv::Mat z = in.depth_m.clone();
    cut_range(z, params());
    clear_borders(z, params());
    return z;
  }
};

/// Triangulation from a disparity: structured light (the projector is the second view) and active
/// stereo (the right imager is). Both see depth as d = f*b/z, match with a correlation window and
/// quantise d; they differ in which second centre hides what and in their numbers.
class DisparitySensor final : public SensorModel {
 public:
  explicit DisparitySensor(const SensorParams& p) : SensorModel(p) {}

  cv::Mat apply(const RenderedFrame& in, const PinholeCamera& cam,
                std::uint64_t seed) const override {
    check_frame(in, cam, true);
    const SensorParams& p = params();
    const auto rel = static_cast<float>(p.edge_jump_rel);
    const cv::Size size = in.depth_m.size();
    cv::RNG rng = make_rng(seed, p.kind);
    const Lease lease(mu_, ws_);
    Workspace& ws = *lease;

    inverse_depth(in.depth_m, ws);
    ws.hidden.create(size, CV_8UC1);
    ws.hidden.setTo(0);
    if (p.kind == SensorKind::kinect1) {
      // The pattern must reach the point (projector) and its image must reach the IR camera;
      // the output camera sits registration_offset_m from the latter.
      mark_hidden_from(in.depth_m, ws.inv_z, cam.fx, p.baseline_m - p.registration_offset_m, false,
                       rel, ws, ws.hidden);
      if (p.registration_offset_m != 0.0) {
        mark_hidden_from(in.depth_m, ws.inv_z, cam.fx, -p.registration_offset_m, false, rel, ws,
                         ws.hidden);
      }
    } else {
      mark_hidden_from(in.depth_m, ws.inv_z, cam.fx, p.baseline_m, true, rel, ws, ws.hidden);
    }

    // Disparity in the pixels of the camera that measures it (its noise and steps are there);
    // the shadows above are geometry in the output camera's pixels.
    const double f_disp = p.disparity_focal_px > 0.0 ? p.disparity_focal_px : cam.fx;
    const auto fb = static_cast<float>(f_disp * std::abs(p.baseline_m));
    ws.inv_z.convertTo(ws.disp, CV_32F, fb);
    ws.disp.setTo(0.f, ws.hidden);

    ws.borrowed.create(size, CV_8UC1);
    ws.borrowed.setTo(0);
    const Field rough = sparse_field(size, p.blob_px, rng, ws, ws.rough);
    apply_window(fb, p.fatten_px, p.fatten_jitter_px, rel, rough, rng, ws);
    disparity_edges(ws.disp, static_cast<float>(p.edge_disparity_px), ws.edges);

    const cv::Mat noise =
        correlated_normal(size, p.noise_corr_px, rng, ws, ws.noise).full(size, ws.noise_full);
    const cv::Mat lowfreq = p.lowfreq_noise_px > 0.0
                                ? correlated_normal(size, p.lowfreq_cell_px, rng, ws, ws.lowfreq)
                                      .full(size, ws.lowfreq_full)
                                : cv::Mat();
    const auto sn = static_cast<float>(p.disparity_noise_px);
    const float sl = lowfreq.empty() ? 0.f : static_cast<float>(p.lowfreq_noise_px);
    const auto step = static_cast<float>(p.disparity_step_px);
    const float inv_step = step > 0.f ? 1.f / step : 0.f;
    cv::Mat z(size, CV_32FC1);
    for (int v = 0; v < size.height; ++v) {
      const float* d = ws.disp.ptr<float>(v);
      const float* n = noise.ptr<float>(v);
      const float* l = lowfreq.empty() ? n : lowfreq.ptr<float>(v);  // sl = 0 without it
      float* zo = z.ptr<float>(v);
      // Branch-free bodies (two loops rather than a test per pixel) so that both vectorise.
      const auto to_depth = [&](int u, float dm) {
        const float q = fb / (dm > 1e-6f ? dm : 1e-6f);
        zo[u] = q * static_cast<float>((d[u] > 0.f) & (dm > 0.f));
      };
      if (step > 0.f) {
        for (int u = 0; u < size.width; ++u) {
          const float dm = d[u] + sn * n[u] + sl * l[u];
          // Truncating dm / step + 0.5 rounds positive values to the nearest step.
          to_depth(u, static_cast<float>(static_cast<int>(dm * inv_step + 0.5f)) * step);
        }
      } else {
        for (int u = 0; u < size.width; ++u) to_depth(u, d[u] + sn * n[u] + sl * l[u]);
      }
    }

    const Field field = sparse_field(size, p.blob_px, rng, ws, ws.field);
    material_keep(in, p, 2 * static_cast<int>(std::ceil(p.fatten_px)) + 1, ws);
    drop_readings(z, ws.edges, ws.borrowed, p, field, rng, cdf_, ws);
    return z;
  }

 private:
  NormalCdf cdf_;
  mutable std::mutex mu_;
  mutable Workspace ws_;
};

/// Continuous-wave time of flight: depth from the phase of the returned modulated light, so a
/// pixel sees the amplitude-weighted mixture of every path that reaches it.
class TofSensor final : public SensorModel {
 public:
  explicit TofSensor(const SensorParams& p) : SensorModel(p) {}

  cv::Mat apply(const RenderedFrame& in, const PinholeCamera& cam,
                std::uint64_t seed) const override {
    check_frame(in, cam, true);
    const SensorParams& p = params();
    const auto rel = static_cast<float>(p.edge_jump_rel);
    const cv::Size size = in.depth_m.size();
    cv::RNG rng = make_rng(seed, p.kind);
    const Lease lease(mu_, ws_);
    Workspace& ws = *lease;

    const cv::Mat& z_true = in.depth_m;
    cv::Mat z = z_true.clone();
    depth_edges(z_true, rel, ws.edges);
    mix_edge_pixels(z_true, in, ws.edges, rel, rng, z);
    if (p.multipath_gain > 0.0) add_multipath(z_true, in, cam, rel, ws, z);

    // Shot noise: the std grows as 1 / sqrt(signal); the per-pixel gain comes from OpenCV's
    // vectorised arithmetic (std::sqrt in a loop keeps its errno branch and does not vectorise).
    const auto ref = static_cast<double>(p.tof_reference_signal);
    constexpr double kMaxNoiseGain = 10.0;  // beyond this the amplitude test drops the pixel anyway
    cv::multiply(in.ir_albedo, in.cos_incidence, ws.gain);
    cv::max(ws.gain, ref / (kMaxNoiseGain * kMaxNoiseGain), ws.gain);
    cv::divide(ref, ws.gain, ws.gain);
    cv::sqrt(ws.gain, ws.gain);
    ws.noise.create(size, CV_32FC1);
    rng.fill(ws.noise, cv::RNG::NORMAL, 0.0, 1.0);
    const auto s0 = static_cast<float>(p.tof_sigma0_m), s1 = static_cast<float>(p.tof_sigma1_m);
    const auto s2 = static_cast<float>(p.tof_sigma2_m);
    for (int v = 0; v < size.height; ++v) {
      const float* zt = z_true.ptr<float>(v);
      const float* gain = ws.gain.ptr<float>(v);
      const float* n = ws.noise.ptr<float>(v);
      float* zo = z.ptr<float>(v);
      for (int u = 0; u < size.width; ++u) {
        const float sigma = s0 + zt[u] * (s1 + zt[u] * s2);
        const bool hit = (zo[u] > 0.f) & (zo[u] < kInf);  // NaN and infinity: no hit
        const float base = hit ? zo[u] : 0.f;
        zo[u] = base + sigma * gain[u] * n[u] * static_cast<float>(hit);
      }
    }

    const Field field = sparse_field(size, p.blob_px, rng, ws, ws.field);
    inverse_depth(z_true, ws);
    material_keep(in, p, 1, ws);
    drop_readings(z, ws.edges, cv::Mat(), p, field, rng, cdf_, ws);
    return z;
  }

 private:
  /// Flying pixels: a pixel whose footprint straddles a depth edge returns both surfaces, and the
  /// phase it reports lies between theirs, weighted by each surface's share of the footprint
  /// (uniform, the minority side at most half) times its signal.
  void mix_edge_pixels(const cv::Mat& z_true, const RenderedFrame& in, const cv::Mat& edges,
                       float rel, cv::RNG& rng, cv::Mat& z) const {
    const auto prob = static_cast<float>(params().flying_pixel_prob);
    const int w = z_true.cols, h = z_true.rows;
    const auto signal = [&](int u, int v) {
      const float zz = z_true.ptr<float>(v)[u];
      return in.ir_albedo.ptr<float>(v)[u] * std::abs(in.cos_incidence.ptr<float>(v)[u]) /
             (zz * zz);
    };
    constexpr std::array<std::array<int, 2>, 4> kNeighbours{{{-1, 0}, {1, 0}, {0, -1}, {0, 1}}};
    for (int v = 0; v < h; ++v) {
      const float* zt = z_true.ptr<float>(v);
      const std::uint8_t* e = edges.ptr<std::uint8_t>(v);
      float* zo = z.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        if (!e[u] || !(zt[u] > 0.f)) continue;
        int bu = -1, bv = -1;
        float best = 0.f;
        for (const auto& [du, dv] : kNeighbours) {
          const int nu = u + du, nv = v + dv;
          if (nu < 0 || nu >= w || nv < 0 || nv >= h) continue;
          const float zn = z_true.ptr<float>(nv)[nu];
          if (zn > 0.f && across_edge(zt[u], zn, 1.f - rel) && std::abs(zn - zt[u]) > best) {
            best = std::abs(zn - zt[u]);
            bu = nu;
            bv = nv;
          }
        }
        if (bu < 0 || rng.uniform(0.f, 1.f) >= prob) continue;
        const float share = rng.uniform(0.f, 0.5f);
        const float own = (1.f - share) * signal(u, v), other = share * signal(bu, bv);
        if (own + other <= 0.f) continue;
        zo[u] = zt[u] + other / (own + other) * (z_true.ptr<float>(bv)[bu] - zt[u]);
      }
    }
  }

  /// Multipath: light reaching a pixel's surface point via one diffuse bounce off another
  /// surface arrives late, so the phase, and the depth, comes out too far. One bounce is
  /// estimated on a coarse grid of surface patches from the depth image itself: patch q lit by
  /// the emitter (beside the camera) sends albedo_q/pi of its irradiance towards patch p with the
  /// form factor cos_p*cos_q*A_q/(pi*r^2); relative to p's direct irradiance this is the indirect
  /// share R, whose path is longer by |Q| + r - |P|. The phase of the mixture moves by
  /// R/(1+R) of the mean extra path, half of which is distance. Concave corners (floor-wall, a
  /// person's feet on the floor) collect the most; convex and single surfaces none.
  void add_multipath(const cv::Mat& z_true, const RenderedFrame& in, const PinholeCamera& cam,
                     float rel, Workspace& ws, cv::Mat& z) const {
    // The effect varies slowly: 16 px cells keep the pair loop small, 6 cells (~100 px, 0.4 to
    // 0.8 m at room distances) of reach cover most of a corner's form factor.
    constexpr int kCell = 16, kReach = 6;
    // Patch statistics from every second pixel of every second row: means and the mean gradient
    // of a 16 px cell hardly change, at a quarter of the cost.
    constexpr int kStride = 2;
    const float keep = 1.f - rel;
    const int w = z_true.cols, h = z_true.rows;
    const int gw = (w + kCell - 1) / kCell, gh = (h + kCell - 1) / kCell;
    struct Patch {
      float n = 0, su = 0, sv = 0, sz = 0, salb = 0, scos = 0, gu = 0, gv = 0, nu = 0, nv = 0;
      cv::Vec3f p, normal;
      float dist = 0, albedo = 0, cos_emitter = 0, area = 0, ray3 = 0;
      bool valid = false;
    };
    std::vector<Patch> cells(static_cast<std::size_t>(gw * gh));
    for (int v = 0; v < h; v += kStride) {
      const float* zt = z_true.ptr<float>(v);
      const float* below = v + kStride < h ? z_true.ptr<float>(v + kStride) : nullptr;
      const float* alb = in.ir_albedo.ptr<float>(v);
      const float* cs = in.cos_incidence.ptr<float>(v);
      Patch* row = &cells[static_cast<std::size_t>((v / kCell) * gw)];
      for (int u = 0; u < w; u += kStride) {
        const float zz = zt[u];
        if (!(zz > 0.f)) continue;
        Patch& c = row[u / kCell];
        c.n += 1.f;
        c.su += static_cast<float>(u);
        c.sv += static_cast<float>(v);
        c.sz += zz;
        c.salb += alb[u];
        c.scos += std::abs(cs[u]);
        if (u + kStride < w && !across_edge(zz, zt[u + kStride], keep)) {
          c.gu += zt[u + kStride] - zz;
          c.nu += static_cast<float>(kStride);
        }
        if (below && !across_edge(zz, below[u], keep)) {
          c.gv += below[u] - zz;
          c.nv += static_cast<float>(kStride);
        }
      }
    }
    const auto fx = static_cast<float>(cam.fx), fy = static_cast<float>(cam.fy);
    const auto cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
    for (Patch& c : cells) {
      if (c.n < kCell * kCell / (4 * kStride * kStride) || c.nu == 0.f || c.nv == 0.f) continue;
      const float u = c.su / c.n, v = c.sv / c.n, zz = c.sz / c.n;
      const float zu = c.gu / c.nu, zv = c.gv / c.nv;
      c.p = cv::Vec3f((u - cx) * zz / fx, (v - cy) * zz / fy, zz);
      // The normal of z(u, v) seen through the pinhole, from the mean depth gradient.
      cv::Vec3f n(fx * zu, fy * zv, -(zz + (u - cx) * zu + (v - cy) * zv));
      if (n.dot(c.p) > 0.f) n = -n;
      const float len = static_cast<float>(cv::norm(n));
      if (!(len > 0.f)) continue;
      c.normal = n / len;
      c.dist = static_cast<float>(cv::norm(c.p));
      c.albedo = c.salb / c.n;
      c.cos_emitter = std::max(0.05f, c.scos / c.n);
      c.area = c.n * kStride * kStride;
      c.ray3 = std::pow(zz / c.dist, 3.f);
      c.valid = true;
    }
    cv::Mat& excess = ws.excess;
    excess.create(gh, gw, CV_32FC1);
    excess.setTo(0.f);
    const auto norm = static_cast<float>(1.0 / (kPi * cam.fx * cam.fy));
    const auto gain = static_cast<float>(params().multipath_gain);
    const auto cap = static_cast<float>(params().multipath_max_m);
    constexpr float kMinGap2 = 1e-4f;  // (1 cm)^2: patches closer than this are the same patch
    // Each pair once: what b sends a and what a sends b share the geometry. The facing tests
    // come before the square root; most pairs (coplanar, or turned away) stop there.
    std::vector<float> sum(cells.size(), 0.f), sum_path(cells.size(), 0.f);
    for (int i = 0; i < gh; ++i) {
      for (int j = 0; j < gw; ++j) {
        const std::size_t ia = static_cast<std::size_t>(i * gw + j);
        const Patch& a = cells[ia];
        if (!a.valid) continue;
        for (int qi = i; qi <= std::min(gh - 1, i + kReach); ++qi) {
          const int qj0 = qi == i ? j + 1 : std::max(0, j - kReach);
          for (int qj = qj0; qj <= std::min(gw - 1, j + kReach); ++qj) {
            const std::size_t ib = static_cast<std::size_t>(qi * gw + qj);
            const Patch& b = cells[ib];
            if (!b.valid) continue;
            const cv::Vec3f d = b.p - a.p;
            const float da = a.normal.dot(d), db = -b.normal.dot(d);
            if (da <= 0.f || db <= 0.f) continue;
            const float r2 = d.dot(d);
            if (r2 < kMinGap2) continue;
            const float r = std::sqrt(r2);
            const float shape = da * db / (r2 * r2);  // cos_a * cos_b / r^2
            const float to_a = b.albedo * b.area * b.ray3 * shape;
            const float to_b = a.albedo * a.area * a.ray3 * shape;
            sum[ia] += to_a;
            sum_path[ia] += to_a * (b.dist + r - a.dist);
            sum[ib] += to_b;
            sum_path[ib] += to_b * (a.dist + r - b.dist);
          }
        }
      }
    }
    for (int i = 0; i < gh; ++i) {
      for (int j = 0; j < gw; ++j) {
        const std::size_t ia = static_cast<std::size_t>(i * gw + j);
        const Patch& a = cells[ia];
        if (!a.valid || !(sum[ia] > 0.f)) continue;
        const float ratio = sum[ia] * norm * a.dist * a.dist / a.cos_emitter;
        const float extra =
            ratio / (1.f + ratio) * (sum_path[ia] / sum[ia]) * 0.5f * a.p[2] / a.dist;
        excess.at<float>(i, j) = std::min(cap, gain * extra);
      }
    }
    cv::Mat& fine = ws.excess_fine;
    cv::resize(excess, fine, cv::Size(gw * kCell, gh * kCell), 0, 0, cv::INTER_LINEAR);
    for (int v = 0; v < h; ++v) {
      const float* e = fine.ptr<float>(v);
      const float* zt = z_true.ptr<float>(v);
      float* zo = z.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        if (zt[u] > 0.f && zo[u] > 0.f) zo[u] += e[u];
      }
    }
  }

  NormalCdf cdf_;
  mutable std::mutex mu_;
  mutable Workspace ws_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

SensorKind parse_sensor_kind(const std::string& name) {
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (name == kKindNames[i]) return static_cast<SensorKind>(i);
  }
  throw InvalidParams(
      fmt::format("unknown sensor kind '{}': valid names are ideal, kinect1, "
                  "tof, stereo",
                  name));
}

std::string to_string(SensorKind kind) {
  const auto i = static_cast<std::size_t>(kind);
  return i < kKindNames.size() ? kKindNames[i] : "unknown";
}

SensorParams SensorParams::ideal() {
  SensorParams p;
  p.kind = SensorKind::ideal;
  p.min_range_m = 0.0;
  p.max_range_m = std::numeric_limits<double>::infinity();
  p.range_ramp_m = 0.0;
  p.border_left_px = p.border_right_px = p.border_top_px = p.border_bottom_px = 0;
  return p;
}

SensorParams SensorParams::kinect1() { return SensorParams{}; }

SensorParams SensorParams::tof() {
  SensorParams p;
  p.kind = SensorKind::tof;
  p.min_range_m = 0.5;  // libfreenect2's default MinDepth / MaxDepth
  p.max_range_m = 4.5;
  p.range_ramp_m = 0.0;
  p.border_left_px = p.border_right_px = p.border_top_px = p.border_bottom_px = 0;
  p.signal_low = 0.0015;  // ToF integrates its own light: it keeps dark surfaces longer
  p.signal_high = 0.005;
  p.grazing_cos_low = 0.08;
  p.grazing_cos_high = 0.2;
  p.edge_hole_prob = 0.25;  // what the edge-aware filter leaves of the mixed pixels
  p.blob_px = 0.0;          // the amplitude test is per pixel: single-pixel holes
  return p;
}

SensorParams SensorParams::stereo() {
  SensorParams p;
  p.kind = SensorKind::stereo;
  p.min_range_m = 0.3;  // D435 min-Z at 848x480
  p.max_range_m = 6.0;
  p.range_ramp_m = 1.5;
  p.border_left_px = p.border_right_px = p.border_top_px = p.border_bottom_px = 0;
  p.baseline_m = 0.050;
  p.registration_offset_m = 0.0;
  p.disparity_focal_px = 0.0;        // the output camera is the left imager
  p.disparity_noise_px = 0.08;       // Intel's RMS subpixel for a well-textured scene
  p.disparity_step_px = 1.0 / 32.0;  // 5 fractional disparity bits
  p.noise_corr_px = 2.5;             // census window + on-chip smoothing
  p.lowfreq_noise_px = 0.02;
  p.fatten_px = 1.8;
  p.fatten_jitter_px = 0.6;
  p.signal_low = 0.005;  // texture comes from the emitter's dots: dark and far surfaces fail
  p.signal_high = 0.015;
  p.edge_hole_prob = 0.35;
  p.blob_px = 2.5;
  return p;
}

void SensorParams::validate() const {
  require(static_cast<std::size_t>(kind) < kKindNames.size(), "kind", "is not a SensorKind");
  require(finite_nonneg(min_range_m), "min_range_m", "must be >= 0 metres");
  require(!std::isnan(max_range_m) && max_range_m > min_range_m, "max_range_m",
          "must be greater than min_range_m");
  require(finite_nonneg(range_ramp_m) && range_ramp_m <= max_range_m - min_range_m, "range_ramp_m",
          "must be >= 0 and at most max_range_m - min_range_m");
  require(border_left_px >= 0, "border_left_px", "must be >= 0");
  require(border_right_px >= 0, "border_right_px", "must be >= 0");
  require(border_top_px >= 0, "border_top_px", "must be >= 0");
  require(border_bottom_px >= 0, "border_bottom_px", "must be >= 0");
  require(std::isfinite(baseline_m) && std::abs(baseline_m) > 1e-4 && std::abs(baseline_m) < 1.0,
          "baseline_m", "must be non-zero and shorter than 1 m");
  require(std::isfinite(registration_offset_m) &&
              std::abs(registration_offset_m) < std::abs(baseline_m),
          "registration_offset_m", "must be shorter than baseline_m");
  require(finite_nonneg(disparity_focal_px), "disparity_focal_px", "must be >= 0 pixels");
  require(finite_nonneg(disparity_noise_px), "disparity_noise_px", "must be >= 0 pixels");
  require(std::isfinite(edge_disparity_px) && edge_disparity_px > 0.0, "edge_disparity_px",
          "must be > 0 pixels");
  require(finite_nonneg(disparity_step_px) && disparity_step_px < 1.0, "disparity_step_px",
          "must be in [0, 1) pixels");
  require(finite_nonneg(noise_corr_px) && noise_corr_px <= 10.0, "noise_corr_px",
          "must be in [0, 10] pixels");
  require(finite_nonneg(lowfreq_noise_px), "lowfreq_noise_px", "must be >= 0 pixels");
  require(std::isfinite(lowfreq_cell_px) && lowfreq_cell_px >= 3.0, "lowfreq_cell_px",
          "must be >= 3 pixels");
  require(finite_nonneg(fatten_px), "fatten_px", "must be >= 0 pixels");
  require(finite_nonneg(fatten_jitter_px) && fatten_px + 2.0 * fatten_jitter_px <= kMaxFattenPx,
          "fatten_jitter_px", "must be >= 0 with fatten_px + 2 * fatten_jitter_px <= 4");
  // The quadratic's least value over the range: at an end or at its vertex.
  const auto sigma = [this](double z) {
    return tof_sigma0_m + z * (tof_sigma1_m + z * tof_sigma2_m);
  };
  const double far = std::isfinite(max_range_m) ? max_range_m : 100.0;
  double least = std::min(sigma(min_range_m), sigma(far));
  if (tof_sigma2_m > 0.0) {
    least =
        std::min(least, sigma(std::clamp(-tof_sigma1_m / (2.0 * tof_sigma2_m), min_range_m, far)));
  }
  require(std::isfinite(tof_sigma0_m) && std::isfinite(tof_sigma1_m) &&
              std::isfinite(tof_sigma2_m) && tof_sigma2_m >= 0.0 && least >= 0.0,
          "tof_sigma0_m/tof_sigma1_m/tof_sigma2_m",
          "must give a non-negative noise std over [min_range_m, max_range_m] (tof_sigma2_m >= 0)");
  require(std::isfinite(tof_reference_signal) && tof_reference_signal > 0.0, "tof_reference_signal",
          "must be > 0");
  require(unit_interval(flying_pixel_prob), "flying_pixel_prob", "must be in [0, 1]");
  require(finite_nonneg(multipath_gain), "multipath_gain", "must be >= 0");
  require(finite_nonneg(multipath_max_m), "multipath_max_m", "must be >= 0 metres");
  require(finite_nonneg(signal_low), "signal_low", "must be >= 0");
  require(finite_nonneg(signal_high) && signal_high >= signal_low, "signal_high",
          "must be >= signal_low");
  require(unit_interval(grazing_cos_low), "grazing_cos_low", "must be in [0, 1]");
  require(unit_interval(grazing_cos_high) && grazing_cos_high >= grazing_cos_low,
          "grazing_cos_high", "must be in [grazing_cos_low, 1]");
  require(unit_interval(edge_hole_prob), "edge_hole_prob", "must be in [0, 1]");
  require(finite_nonneg(blob_px) && blob_px <= 20.0, "blob_px", "must be in [0, 20] pixels");
  require(std::isfinite(edge_jump_rel) && edge_jump_rel > 0.0 && edge_jump_rel < 1.0,
          "edge_jump_rel", "must be in (0, 1)");
}

std::unique_ptr<SensorModel> SensorModel::create(const SensorParams& params) {
  params.validate();
  switch (params.kind) {
    case SensorKind::ideal:
      return std::unique_ptr<SensorModel>(new IdealSensor(params));
    case SensorKind::kinect1:
    case SensorKind::stereo:
      return std::unique_ptr<SensorModel>(new DisparitySensor(params));
    case SensorKind::tof:
      return std::unique_ptr<SensorModel>(new TofSensor(params));
  }
  throw InvalidParams("SensorParams.kind is not a SensorKind");
}

}  // namespace orient::sim
