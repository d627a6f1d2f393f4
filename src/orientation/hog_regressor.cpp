// HogRegressor: HOG + coarse range features of the box's crop, projected on principal components,
// two RBF epsilon-SVRs (or kernel ridge regressions on a k-means basis) on the sine and cosine of
// the ray-relative angle, evaluated densely over their merged support vectors, stored one byte
// per component.
#include "orient/hog_regressor.hpp"

#include <svm.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "../core/kernel_svm.hpp"
#include "../core/model_file.hpp"
#include "../detector/depth_window.hpp"
#include "../detector/hog_features.hpp"
#include "../detector/svm_model.hpp"
#include "orient/angles.hpp"
#include "orient/error.hpp"
#include "orient/virtual_camera.hpp"

namespace orient {
namespace {

using detail::BinaryReader;
using detail::fit_projection;
using detail::make_problem;
using detail::ModelFileReader;
using detail::ModelFileWriter;
using detail::Projection;
using detail::put_f32;
using detail::RowMatrix;

constexpr const char* kMagic = "orient-orientation-hog";
constexpr int kFormatVersion = 2;
constexpr std::size_t kMinTrainingBoxes = 10;
// The model file's target line also records the crop source (HogRegressorParams::virtual_camera).
constexpr const char* kRangeTarget = "sin_cos_of_ray_relative_angle";
constexpr const char* kVirtualTarget = "sin_cos_of_virtual_axis_relative_angle";

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParams(std::string("HogRegressorParams.") + field + " " + why);
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// The fixed-aspect crop window of a box: as tall as the box, centred on it.
Box crop_window(const Box& box, const HogDepthLayout& layout) {
  const double w = box.h * layout.window_width_px / layout.window_height_px;
  return {box.cx() - 0.5 * w, box.y, w, box.h};
}

// Bearing of the box's torso centre ray in G, degrees (+ = image right): the person's angle off
// the camera's forward axis, seen from above. The ray's horizontal direction does not depend on
// the depth along it.
double bearing_deg(const Box& box, const Camera& camera) {
  constexpr double kTorsoCentreRel = 0.67;  // PositionParams::torso_centre_rel
  const PinholeCamera& k = camera.pinhole;
  const Eigen::Vector3d ray_c((box.cx() - k.cx) / k.fx,
                              (box.y + kTorsoCentreRel * box.h - k.cy) / k.fy, 1.0);
  const Eigen::Vector3d ray_g = camera.ground.ground_from_camera().linear() * ray_c;
  return rad2deg(std::atan2(ray_g.x(), ray_g.y()));
}

// The virtual camera of HogRegressorParams::virtual_camera (docs/virtual-camera.md): a square crop
// as tall as the layout window; the edge-midpoint fit gives the same person the same size wherever
// they stand, and the 5 % margin keeps the off-axis box's corners in the crop.
VirtualCameraParams virtual_camera_params(const HogDepthLayout& layout) {
  VirtualCameraParams v;
  v.crop_px = layout.window_height_px;
  v.fit = VirtualFit::edge_midpoints;
  v.margin = 1.05;
  return v;
}

// Crop pixels whose source pixel lies outside the image become kOutsideImage, as the range crop's
// samples beyond the image are (the virtual crop has 0 there, which would read as holes).
void mark_outside_source(const VirtualCamera& vc, cv::Mat& depth) {
  const Eigen::Matrix3d h = vc.homography();
  const double u1 = vc.source.width - 0.5, v1 = vc.source.height - 0.5;
  for (int j = 0; j < depth.rows; ++j) {
    float* row = depth.ptr<float>(j);
    for (int i = 0; i < depth.cols; ++i) {
      const Eigen::Vector3d q = h * Eigen::Vector3d(i, j, 1.0);
      const double u = q.x() / q.z(), v = q.y() / q.z();
      if (!(q.z() > 0.0 && u >= -0.5 && u <= u1 && v >= -0.5 && v <= v1))
        row[i] = detail::kOutsideImage;
    }
  }
}

// The depth (or range) image the features are sampled from, the layout window in it, the box's
// extent in it (pixels, with the focal lengths that make them metres at 1 m) and the bearing of
// the ray the SVRs' angle is relative to.
struct Crop {
  detail::DepthAccess depth;
  Box window;
  double width_px = 0.0, height_px = 0.0, fx = 1.0, fy = 1.0;
  double bearing_deg = 0.0;
};

// HOG, coarse range cells, the box's width and height in metres.
std::size_t raw_feature_count(const HogRegressorParams& p) {
  return static_cast<std::size_t>(p.layout.feature_size() + p.coarse_cols * p.coarse_rows + 2);
}

// Raw (unstandardised) features of one crop, and of its mirror image.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(const HogRegressorParams& p)
      : p_(p), hog_(p.layout), virtual_(virtual_camera_params(p.layout)) {}

  std::size_t size() const { return raw_feature_count(p_); }

  // The bearing (degrees) of the ray the crop's angle is relative to, or nothing when the crop
  // has no valid reference depth. `view` is the frame's sensor_region; `mirrored` may be null.
  std::optional<double> extract(const DepthFrame& frame, const Camera& camera, const cv::Rect& view,
                                const Box& box, std::vector<float>& out,
                                std::vector<float>* mirrored) const {
    const std::optional<Crop> c = p_.virtual_camera ? virtual_crop_of(frame, camera, box)
                                                    : range_crop_of(frame, camera, view, box);
    if (!c) return std::nullopt;
    detail::WindowSample s;
    if (!detail::sample_depth_window(c->depth, c->window, p_.layout, s)) return std::nullopt;
    const std::vector<float> coarse = coarse_range(s);
    // The box's metric size at the torso's depth: side-on people are narrow.
    const float size_m[2] = {static_cast<float>(c->width_px * s.reference_depth_m / c->fx),
                             static_cast<float>(c->height_px * s.reference_depth_m / c->fy)};
    assemble(s.image, coarse, size_m, out);
    if (mirrored) {
      cv::Mat flipped;
      cv::flip(s.image, flipped, 1);
      std::vector<float> coarse_m(coarse.size());
      const int cols = p_.coarse_cols;
      for (std::size_t k = 0; k < coarse.size(); ++k) {
        const int row = static_cast<int>(k) / cols, col = static_cast<int>(k) % cols;
        coarse_m[k] = coarse[static_cast<std::size_t>(row * cols + cols - 1 - col)];
      }
      assemble(flipped, coarse_m, size_m, *mirrored);
    }
    return c->bearing_deg;
  }

 private:
  // The fixed-aspect window of the source image in range, relative to the torso centre's ray.
  std::optional<Crop> range_crop_of(const DepthFrame& frame, const Camera& camera,
                                    const cv::Rect& view, const Box& box) const {
    const Box window = crop_window(box, p_.layout);
    const cv::Rect rect = window.to_rect(frame.width(), frame.height());
    if (rect.empty()) return std::nullopt;
    return Crop{range_crop(frame, camera.pinhole, rect, view),
                {window.x - rect.x, window.y - rect.y, window.w, window.h},
                box.w,
                box.h,
                camera.pinhole.fx,
                camera.pinhole.fy,
                bearing_deg(box, camera)};
  }

  // The box's virtual camera crop in depth along the virtual axis, its central window, relative
  // to the virtual axis (docs/virtual-camera.md, "Plugging it into HogRegressor").
  std::optional<Crop> virtual_crop_of(const DepthFrame& frame, const Camera& camera,
                                      const Box& box) const {
    const VirtualCamera vc = make_virtual_camera(camera, box, virtual_);
    DepthFrame crop;
    crop.depth = virtual_crop_depth(frame, vc, virtual_);
    mark_outside_source(vc, crop.depth);
    Crop c{detail::DepthAccess(crop), {}};
    const double centre = 0.5 * (vc.size_px() - 1);
    c.window =
        Box::from_center(centre, centre, p_.layout.window_width_px, p_.layout.window_height_px);
    // The box's extent through its centre in the crop (what the edge-midpoint fit fits).
    const auto crop_of = [&](double u, double v) { return vc.to_crop(Eigen::Vector2d(u, v)); };
    c.width_px = (crop_of(box.x + box.w, box.cy()) - crop_of(box.x, box.cy())).norm();
    c.height_px = (crop_of(box.cx(), box.y + box.h) - crop_of(box.cx(), box.y)).norm();
    c.fx = c.fy = vc.focal_px();
    const Eigen::Vector3d axis_g =
        camera.ground.ground_from_camera().linear() * vc.camera_from_virtual.col(2);
    c.bearing_deg = rad2deg(std::atan2(axis_g.x(), axis_g.y()));
    return c;
  }

  void assemble(const cv::Mat& image, const std::vector<float>& coarse, const float* size_m,
                std::vector<float>& out) const {
    hog_.compute(image, out);
    out.insert(out.end(), coarse.begin(), coarse.end());
    out.insert(out.end(), size_m, size_m + 2);
  }

  // The image's pixels in `rect` as range (distance from the optical centre, metres) instead of
  // depth along the optical axis: a surface facing the ray through it is flat in range wherever
  // it is in the image, while in depth it tilts by the ray's angle. So the crop of an off-axis
  // person looks like that of a person on the axis with the same ray-relative angle.
  static detail::DepthAccess range_crop(const DepthFrame& frame, const PinholeCamera& k,
                                        const cv::Rect& rect, const cv::Rect& view) {
    const auto slopes2 = [](int first, int n, double c, double f) {
      std::vector<float> out(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) out[i] = static_cast<float>(std::pow((first + i - c) / f, 2));
      return out;
    };
    return detail::DepthAccess(frame, rect, view, slopes2(rect.y, rect.height, k.cy, k.fy),
                               slopes2(rect.x, rect.width, k.cx, k.fx));
  }

  // The crop's range samples (WindowSample::depth_m holds range here) averaged per coarse cell,
  // relative to the reference range.
  std::vector<float> coarse_range(const detail::WindowSample& s) const {
    const int nw = p_.layout.window_width_px, nh = p_.layout.window_height_px;
    const float limit = static_cast<float>(p_.coarse_range_m);
    const float z_ref = static_cast<float>(s.reference_depth_m);
    std::vector<float> out;
    out.reserve(static_cast<std::size_t>(p_.coarse_cols * p_.coarse_rows));
    for (int r = 0; r < p_.coarse_rows; ++r) {
      for (int c = 0; c < p_.coarse_cols; ++c) {
        double sum = 0.0;
        int n = 0;
        for (int j = r * nh / p_.coarse_rows; j < (r + 1) * nh / p_.coarse_rows; ++j)
          for (int i = c * nw / p_.coarse_cols; i < (c + 1) * nw / p_.coarse_cols; ++i) {
            const float d = s.depth_m[static_cast<std::size_t>(j * nw + i)];
            if (d == 0.0f) continue;  // a hole says nothing
            sum += d == detail::kOutsideImage ? limit : std::clamp(d - z_ref, -limit, limit);
            ++n;
          }
        out.push_back(n > 0 ? static_cast<float>(sum / n) : limit);
      }
    }
    return out;
  }

  HogRegressorParams p_;
  detail::HogComputer hog_;
  VirtualCameraParams virtual_;
};

// The two SVRs' merged support vectors (they share most of theirs), one byte per component:
// v = lo + code * step, with lo and step per component spanning the vectors' range. It is what
// keeps the shipped model small (a quarter of binary32) and costs nothing measurable
// (docs/orientation-regressor.md, "Model size").
struct SupportVectors {
  Eigen::VectorXf lo, step;         ///< per component
  std::vector<std::uint8_t> codes;  ///< row-major, one row per support vector

  std::size_t rows() const { return codes.size() / static_cast<std::size_t>(lo.size()); }

  static SupportVectors quantise(const RowMatrix& sv) {
    SupportVectors q;
    q.lo = sv.colwise().minCoeff().transpose();
    q.step = (sv.colwise().maxCoeff().transpose() - q.lo) / 255.0f;
    q.codes.reserve(static_cast<std::size_t>(sv.size()));
    for (Eigen::Index r = 0; r < sv.rows(); ++r)
      for (Eigen::Index c = 0; c < sv.cols(); ++c)
        q.codes.push_back(q.step[c] > 0.0f
                              ? static_cast<std::uint8_t>(std::clamp(
                                    std::lround((sv(r, c) - q.lo[c]) / q.step[c]), 0L, 255L))
                              : 0);
    return q;
  }

  RowMatrix decoded() const {
    const auto n = lo.size();
    RowMatrix sv(static_cast<Eigen::Index>(rows()), n);
    for (Eigen::Index r = 0; r < sv.rows(); ++r)
      for (Eigen::Index c = 0; c < n; ++c)
        sv(r, c) = lo[c] + static_cast<float>(codes[static_cast<std::size_t>(r * n + c)]) * step[c];
    return sv;
  }

  // The section: binary32 lo and step per component, then the codes row by row.
  std::string bytes() const {
    std::string out;
    for (Eigen::Index c = 0; c < lo.size(); ++c) put_f32(out, lo[c]);
    for (Eigen::Index c = 0; c < step.size(); ++c) put_f32(out, step[c]);
    out.append(codes.begin(), codes.end());
    return out;
  }

  static SupportVectors parse(std::string_view bytes, std::size_t count, std::size_t components,
                              const ModelFileReader& rd) {
    BinaryReader in(bytes, "support-vectors", rd);
    if (count > bytes.size() / components)
      rd.fail("section support-vectors is too short for " + std::to_string(count) +
              " support vectors");
    in.expect_size(8 * components + count * components,
                   std::to_string(count) + " support vectors of " + std::to_string(components) +
                       " components");
    SupportVectors q;
    const auto n = static_cast<Eigen::Index>(components);
    q.lo.resize(n);
    q.step.resize(n);
    for (Eigen::Index c = 0; c < n; ++c) q.lo[c] = in.f32();
    for (Eigen::Index c = 0; c < n; ++c) q.step[c] = in.f32();
    if (!(q.step.array() >= 0.0f).all()) rd.fail("section support-vectors has a negative step");
    q.codes.resize(count * components);
    for (std::uint8_t& b : q.codes) b = in.u8();
    return q;
  }
};

// The two regressions (epsilon-SVRs, or kernel ridge on a basis) over shared support vectors:
// f_k(v) = sum_i coef(i, k) K(sv_i, v) - rho_k with K = exp(-gamma |sv_i - v|^2); k = 0 the sine,
// 1 the cosine.
struct DenseSvrs {
  SupportVectors sv;
  Eigen::Matrix<float, Eigen::Dynamic, 2> coef;
  Eigen::Vector2d rho;
  double gamma = 0.0;
};

// The dense form of two trained libsvm RBF epsilon-SVRs over the same inputs.
DenseSvrs merge(const svm_model& sin_model, const svm_model& cos_model, std::size_t components) {
  const svm_model* models[2] = {&sin_model, &cos_model};
  std::unordered_map<std::string, int> row_of;
  std::vector<std::vector<float>> rows;
  std::vector<std::pair<int, int>> entries[2];  // (row, index into sv_coef)
  for (int k = 0; k < 2; ++k) {
    const svm_model& m = *models[k];
    for (int i = 0; i < m.l; ++i) {
      std::vector<float> v(components, 0.0f);
      for (const svm_node* p = m.SV[i]; p->index != -1; ++p)
        v[static_cast<std::size_t>(p->index - 1)] = static_cast<float>(p->value);
      const std::string key(reinterpret_cast<const char*>(v.data()), components * sizeof(float));
      const auto [it, added] = row_of.emplace(key, static_cast<int>(rows.size()));
      if (added) rows.push_back(std::move(v));
      entries[k].push_back({it->second, i});
    }
  }
  RowMatrix sv(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(components));
  for (std::size_t r = 0; r < rows.size(); ++r)
    sv.row(static_cast<Eigen::Index>(r)) =
        Eigen::Map<const Eigen::RowVectorXf>(rows[r].data(), static_cast<Eigen::Index>(components));
  DenseSvrs d;
  d.sv = SupportVectors::quantise(sv);
  d.coef = Eigen::Matrix<float, Eigen::Dynamic, 2>::Zero(sv.rows(), 2);
  for (int k = 0; k < 2; ++k) {
    for (const auto& [row, i] : entries[k])
      d.coef(row, k) += static_cast<float>(models[k]->sv_coef[0][i]);
    d.rho[k] = models[k]->rho[0];
  }
  d.gamma = sin_model.param.gamma;
  return d;
}

class HogRegressorImpl final : public HogRegressor {
 public:
  HogRegressorImpl(const HogRegressorParams& params, Projection projection, DenseSvrs svrs)
      : params_(params),
        extractor_(params),
        projection_(std::move(projection)),
        svrs_(std::move(svrs)),
        sv_(svrs_.sv.decoded()),
        sv_sq_(sv_.rowwise().squaredNorm()) {}

  std::optional<OrientationEstimate> estimate(const DepthFrame& frame, const Camera& camera,
                                              const Box& box) const override {
    frame.validate("depth frame");
    if (frame.width() != camera.pinhole.width || frame.height() != camera.pinhole.height)
      throw BadInput("depth frame", "size " + std::to_string(frame.width()) + "x" +
                                        std::to_string(frame.height()) + " is not the camera's " +
                                        std::to_string(camera.pinhole.width) + "x" +
                                        std::to_string(camera.pinhole.height));
    if (box.empty()) return std::nullopt;
    const cv::Rect view = sensor_region(frame.depth);
    std::vector<float> x, xm;
    const std::optional<double> bearing =
        extractor_.extract(frame, camera, view, box, x, params_.mirror_average ? &xm : nullptr);
    if (!bearing) return std::nullopt;
    auto [s, c] = predict(x);
    if (params_.mirror_average) {
      const auto [sm, cm] = predict(xm);  // the mirror's angle is -r
      s = 0.5 * (s - sm);
      c = 0.5 * (c + cm);
    }
    OrientationEstimate e;
    const double ray_relative = rad2deg(std::atan2(s, c));
    e.orientation_deg = wrap_deg(ray_relative - *bearing);
    const double r = std::min(1.0, std::hypot(s, c));
    e.std_deg = std::min(180.0, params_.std_at_unit_length_deg *
                                    std::pow(std::max(r, 1e-6), -params_.std_length_exponent));
    e.truncated = truncated_view(view, frame.height(), box, params_.border_margin_px);
    if (e.truncated)
      e.std_deg = std::min(
          180.0, std::max(params_.truncated_min_std_deg, e.std_deg * params_.truncated_std_factor));
    return e;
  }

  std::string name() const override { return "hog-svr"; }

  void save(const std::string& path) const override {
    ModelFileWriter w(kMagic, kFormatVersion);
    detail::write_layout(w, params_.layout);
    const auto bits = [](const Eigen::Matrix<float, Eigen::Dynamic, 2>& coef) {
      std::string out;
      for (Eigen::Index i = 0; i < coef.rows(); ++i) {
        put_f32(out, coef(i, 0));
        put_f32(out, coef(i, 1));
      }
      return out;
    };
    w.header("coarse", params_.coarse_cols, params_.coarse_rows)
        .header("coarse_range_m", params_.coarse_range_m)
        .header("features", extractor_.size())
        .header("components", params_.components)
        .header("target", params_.virtual_camera ? kVirtualTarget : kRangeTarget)
        .header("support_vectors", svrs_.sv.rows())
        .header("gamma", svrs_.gamma)
        .header("rho", svrs_.rho[0], svrs_.rho[1])
        .section("projection", projection_.bytes())
        .section("support-vectors", svrs_.sv.bytes())
        .section("coefficients", bits(svrs_.coef))
        .save(path);
  }

  const HogRegressorParams& params() const override { return params_; }
  std::size_t support_vectors() const override { return svrs_.sv.rows(); }
  std::size_t feature_count() const override { return extractor_.size(); }

 private:
  // (sin, cos) of the ray-relative angle for raw features x.
  std::pair<double, double> predict(const std::vector<float>& x) const {
    const Eigen::VectorXf v = projection_.apply(x);
    const Eigen::VectorXf d2 =
        ((sv_sq_.array() + v.squaredNorm()) - 2.0f * (sv_ * v).array()).max(0.0f).matrix();
    const Eigen::VectorXf k = (d2.array() * static_cast<float>(-svrs_.gamma)).exp().matrix();
    const Eigen::Vector2f f = svrs_.coef.transpose() * k;
    return {static_cast<double>(f[0]) - svrs_.rho[0], static_cast<double>(f[1]) - svrs_.rho[1]};
  }

  HogRegressorParams params_;
  FeatureExtractor extractor_;
  Projection projection_;
  DenseSvrs svrs_;
  RowMatrix sv_;  ///< svrs_.sv decoded
  Eigen::VectorXf sv_sq_;
};

// The targets of the two regressions: sin and cos of the ray-relative angles, degrees.
Eigen::Matrix<double, Eigen::Dynamic, 2> sin_cos(const std::vector<double>& r_deg) {
  Eigen::Matrix<double, Eigen::Dynamic, 2> y(static_cast<Eigen::Index>(r_deg.size()), 2);
  for (std::size_t i = 0; i < r_deg.size(); ++i) {
    y(static_cast<Eigen::Index>(i), 0) = std::sin(deg2rad(r_deg[i]));
    y(static_cast<Eigen::Index>(i), 1) = std::cos(deg2rad(r_deg[i]));
  }
  return y;
}

// libsvm's RBF epsilon-SVRs on every sample; nearly all become support vectors.
DenseSvrs fit_svrs(const std::vector<std::vector<float>>& zs, const std::vector<double>& rs,
                   double gamma, const HogRegressorParams& params) {
  svm_parameter param = detail::rbf_parameters(EPSILON_SVR, gamma, params.svm_c);
  param.p = params.svr_epsilon;
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  std::vector<double> y(zs.size());
  const svm_problem problem = make_problem(zs, nodes, rows, y);
  const auto targets = sin_cos(rs);
  detail::SvmModelPtr models[2];
  for (int k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < zs.size(); ++i) y[i] = targets(static_cast<Eigen::Index>(i), k);
    models[k] = detail::svm_train_checked(problem, param);
  }
  return merge(*models[0], *models[1], static_cast<std::size_t>(params.components));
}

// |a_i - b_j|^2 for the rows of a and b.
Eigen::MatrixXf squared_distances(const RowMatrix& a, const RowMatrix& b) {
  Eigen::MatrixXf d = -2.0f * (a * b.transpose());
  d.colwise() += a.rowwise().squaredNorm();
  d.rowwise() += b.rowwise().squaredNorm().transpose();
  return d.cwiseMax(0.0f);
}

// exp(-gamma |a_i - b_j|^2) for the rows of a and b.
Eigen::MatrixXd rbf(const RowMatrix& a, const RowMatrix& b, double gamma) {
  return (squared_distances(a, b).cast<double>() * -gamma).array().exp().matrix();
}

// Kernel ridge regression on a Nystroem basis (Williams and Seeger, NIPS 2001): the basis is
// basis_size k-means centres c_j of the samples z_i (cv::kmeans, started from evenly spaced
// samples), f(z) = sum_j beta_j K(c_j, z) + mean(y), and beta minimises
// |K_nm beta - (y - mean(y))|^2 + ridge beta' K_mm beta:
// beta = (K_nm' K_nm + ridge K_mm)^-1 K_nm' (y - mean(y)). A few thousand centres do the work
// of every sample as a support vector (docs/orientation-regressor.md, "Model size").
DenseSvrs fit_nystroem(const std::vector<std::vector<float>>& zs, const std::vector<double>& rs,
                       double gamma, const HogRegressorParams& params) {
  const auto n = static_cast<int>(zs.size()), d = static_cast<int>(zs.front().size());
  const int m = std::min(n, static_cast<int>(params.basis_size));
  RowMatrix z(n, d);
  for (int i = 0; i < n; ++i)
    z.row(i) = Eigen::Map<const Eigen::RowVectorXf>(zs[static_cast<std::size_t>(i)].data(), d);
  RowMatrix seeds(m, d);
  for (int j = 0; j < m; ++j)
    seeds.row(j) = z.row(static_cast<int>(static_cast<long long>(j) * n / m));
  cv::Mat labels(n, 1, CV_32S);
  {
    const Eigen::MatrixXf near = squared_distances(z, seeds);
    for (int i = 0; i < n; ++i) near.row(i).minCoeff(&labels.at<int>(i));
  }
  cv::Mat data(n, d, CV_32F, z.data()), centres;
  cv::kmeans(data, m, labels, cv::TermCriteria(cv::TermCriteria::COUNT, 10, 0.0), 1,
             cv::KMEANS_USE_INITIAL_LABELS, centres);
  RowMatrix c = Eigen::Map<const RowMatrix>(centres.ptr<float>(), m, d);

  const Eigen::Matrix<double, Eigen::Dynamic, 2> y = sin_cos(rs);
  const Eigen::RowVector2d mean = y.colwise().mean();
  const Eigen::MatrixXd k_nm = rbf(z, c, gamma);
  Eigen::MatrixXd a = params.ridge * rbf(c, c, gamma);
  a.selfadjointView<Eigen::Lower>().rankUpdate(k_nm.transpose());
  const Eigen::MatrixXd beta =
      a.selfadjointView<Eigen::Lower>().ldlt().solve(k_nm.transpose() * (y.rowwise() - mean));
  if (!beta.allFinite())
    throw InvalidParams("HogRegressor::train: the kernel ridge system is singular; raise ridge");
  DenseSvrs out;
  out.sv = SupportVectors::quantise(c);
  out.coef = beta.cast<float>();
  out.rho = -mean.transpose();
  out.gamma = gamma;
  return out;
}

}  // namespace

HogDepthLayout HogRegressorParams::default_layout() {
  HogDepthLayout l;
  l.window_width_px = 40;
  l.window_height_px = 56;
  l.depth_gain_per_m = 300.0;
  // Off: crops trained with it were no better (docs/results.md, orientation, stop 13).
  l.occluder_margin_m = 0.0;
  return l;
}

void HogRegressorParams::validate() const {
  layout.validate();
  require(coarse_cols > 0 && coarse_cols <= layout.window_width_px, "coarse_cols",
          "must be in 1..layout.window_width_px, got " + std::to_string(coarse_cols));
  require(coarse_rows > 0 && coarse_rows <= layout.window_height_px, "coarse_rows",
          "must be in 1..layout.window_height_px, got " + std::to_string(coarse_rows));
  require(positive(coarse_range_m), "coarse_range_m", "must be positive");
  require(!virtual_camera || layout.window_width_px <= layout.window_height_px, "virtual_camera",
          "needs layout.window_width_px <= layout.window_height_px (the square crop's side)");
  const int features = static_cast<int>(raw_feature_count(*this));
  require(components > 0 && components <= features, "components",
          "must be in 1.." + std::to_string(features) + ", got " + std::to_string(components));
  require(max_samples >= 2 * kMinTrainingBoxes, "max_samples",
          "must be at least " + std::to_string(2 * kMinTrainingBoxes));
  require(positive(gamma_scale), "gamma_scale", "must be positive");
  require(positive(ridge), "ridge", "must be positive");
  require(positive(svm_c), "svm_c", "must be positive");
  require(std::isfinite(svr_epsilon) && svr_epsilon >= 0.0, "svr_epsilon", "must be >= 0");
  require(positive(std_at_unit_length_deg) && std_at_unit_length_deg <= 180.0,
          "std_at_unit_length_deg", "must be in (0, 180]");
  require(std::isfinite(std_length_exponent) && std_length_exponent >= 0.0, "std_length_exponent",
          "must be >= 0");
  require(std::isfinite(border_margin_px) && border_margin_px >= 0.0, "border_margin_px",
          "must be >= 0");
  require(std::isfinite(truncated_std_factor) && truncated_std_factor >= 1.0,
          "truncated_std_factor", "must be >= 1");
  require(std::isfinite(truncated_min_std_deg) && truncated_min_std_deg >= 0.0,
          "truncated_min_std_deg", "must be >= 0");
}

std::unique_ptr<HogRegressor> HogRegressor::train(const HogRegressorParams& params,
                                                  std::size_t frame_count,
                                                  const OrientationFrameLoader& load,
                                                  const OrientationTrainingProgress& progress) {
  params.validate();
  const FeatureExtractor extractor(params);
  // Per usable box: its features and target r, then its mirror's (r -> -r).
  std::vector<std::vector<float>> x;
  std::vector<double> r;
  for (std::size_t i = 0; i < frame_count; ++i) {
    const OrientationTrainingFrame t = load(i);
    const std::string source = "training frame " + std::to_string(i);
    t.frame.validate(source);
    if (t.boxes.size() != t.orientations_deg.size())
      throw BadInput(source, std::to_string(t.boxes.size()) + " boxes but " +
                                 std::to_string(t.orientations_deg.size()) + " orientations");
    const cv::Rect view = sensor_region(t.frame.depth);
    for (std::size_t k = 0; k < t.boxes.size(); ++k) {
      if (t.boxes[k].empty()) continue;
      std::vector<float> f, m;
      const std::optional<double> bearing =
          extractor.extract(t.frame, t.camera, view, t.boxes[k], f, params.mirror ? &m : nullptr);
      if (!bearing) continue;
      const double rel = wrap_deg(t.orientations_deg[k] + *bearing);
      x.push_back(std::move(f));
      r.push_back(rel);
      if (params.mirror) {
        x.push_back(std::move(m));
        r.push_back(wrap_deg(-rel));
      }
    }
    if (progress) progress(i + 1, frame_count);
  }
  const std::size_t group = params.mirror ? 2 : 1;
  if (x.size() / group < kMinTrainingBoxes)
    throw InvalidParams("HogRegressor::train: " + std::to_string(x.size() / group) +
                        " usable boxes, at least " + std::to_string(kMinTrainingBoxes) + " needed");
  // Evenly spread boxes (with their mirrors) up to max_samples.
  const std::size_t boxes = x.size() / group, keep = std::min(boxes, params.max_samples / group);
  std::vector<std::vector<float>> xs;
  std::vector<double> rs;
  for (std::size_t b = 0; b < keep; ++b) {
    const std::size_t at = (b * boxes / keep) * group;
    for (std::size_t g = 0; g < group; ++g) {
      xs.push_back(std::move(x[at + g]));
      rs.push_back(r[at + g]);
    }
  }
  x.clear();

  if (progress) progress(frame_count, frame_count);
  const Projection projection = fit_projection(xs, params.components);
  std::vector<std::vector<float>> zs;
  for (const auto& v : xs) {
    const Eigen::VectorXf z = projection.apply(v);
    zs.emplace_back(z.data(), z.data() + z.size());
  }
  xs.clear();

  const double gamma = params.gamma_scale / static_cast<double>(extractor.size());
  return std::make_unique<HogRegressorImpl>(params, projection,
                                            params.basis_size == 0
                                                ? fit_svrs(zs, rs, gamma, params)
                                                : fit_nystroem(zs, rs, gamma, params));
}

std::unique_ptr<HogRegressor> HogRegressor::load(const std::string& path,
                                                 const HogRegressorParams& runtime) {
  ModelFileReader rd(path, kMagic, "an orient HOG orientation model", kFormatVersion);
  HogRegressorParams p = runtime;
  detail::read_layout(rd, p.layout);
  rd.values("coarse", p.coarse_cols, p.coarse_rows);
  rd.values("coarse_range_m", p.coarse_range_m);
  std::size_t features = 0;
  rd.values("features", features);
  rd.values("components", p.components);
  std::string target;
  rd.values("target", target);
  if (target != kRangeTarget && target != kVirtualTarget)
    rd.fail("unknown target '" + target + "'");
  p.virtual_camera = target == kVirtualTarget;
  try {
    p.validate();
  } catch (const InvalidParams& e) {
    rd.fail(std::string("feature layout: ") + e.what());
  }
  if (features != raw_feature_count(p))
    rd.fail("header says " + std::to_string(features) + " features, the layout gives " +
            std::to_string(raw_feature_count(p)));
  const auto components = static_cast<std::size_t>(p.components);
  DenseSvrs svrs;
  std::size_t count = 0;
  rd.values("support_vectors", count);
  rd.values("gamma", svrs.gamma);
  rd.values("rho", svrs.rho[0], svrs.rho[1]);
  if (count < 1) rd.fail("the model has no support vectors");
  if (!(std::isfinite(svrs.gamma) && svrs.gamma > 0.0)) rd.fail("gamma must be positive");
  if (!svrs.rho.allFinite()) rd.fail("rho is not finite");
  Projection projection = Projection::parse(rd.section("projection"), features, components, rd);
  svrs.sv = SupportVectors::parse(rd.section("support-vectors"), count, components, rd);
  BinaryReader coef(rd.section("coefficients"), "coefficients", rd);
  coef.expect_size(8 * count, std::to_string(count) + " support vectors' two coefficients");
  svrs.coef.resize(static_cast<Eigen::Index>(count), 2);
  for (Eigen::Index i = 0; i < svrs.coef.rows(); ++i) {
    svrs.coef(i, 0) = coef.f32();
    svrs.coef(i, 1) = coef.f32();
  }
  rd.finish();
  return std::make_unique<HogRegressorImpl>(p, std::move(projection), std::move(svrs));
}

}  // namespace orient
