#include "orient/face_cue.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <string>
#include <vector>

#include "orient/error.hpp"

namespace orient {

namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok)
    throw InvalidParams(std::string("FaceCueParams.") + field + " = " + std::to_string(value) +
                        ": " + rule);
}

constexpr const char* kCascadeName = "haarcascade_frontalface_alt2.xml";
const char* const kCascadeDirs[] = {"/usr/share/opencv4/haarcascades",
                                    "/usr/local/share/opencv4/haarcascades",
                                    "/usr/share/opencv/haarcascades"};

bool readable(const std::string& path) { return std::ifstream(path).good(); }

std::string find_cascade(const std::string& path) {
  if (!path.empty()) {
    if (!readable(path)) throw BadInput(path, "no such Haar cascade file (package opencv-data)");
    return path;
  }
  std::string searched;
  for (const char* dir : kCascadeDirs) {
    const std::string candidate = std::string(dir) + "/" + kCascadeName;
    if (readable(candidate)) return candidate;
    searched += (searched.empty() ? "" : ", ") + std::string(dir);
  }
  throw BadInput(searched, std::string("no ") + kCascadeName +
                               " in any of these folders (install opencv-data or set "
                               "FaceCueParams.cascade_path)");
}

class HaarFaceCue final : public FaceCue {
 public:
  explicit HaarFaceCue(const FaceCueParams& p) : p_(p), path_(find_cascade(p.cascade_path)) {
    bool loaded = false;
    try {
      loaded = cascade_.load(path_);
    } catch (const cv::Exception&) {  // OpenCV throws for files that are not XML/YAML at all
    }
    if (!loaded) throw BadInput(path_, "not an OpenCV cascade classifier");
  }

  std::optional<FaceCueResult> detect(const DepthFrame& frame, const Box& box) const override {
    if (!(std::isfinite(box.x) && std::isfinite(box.y) && std::isfinite(box.w) &&
          std::isfinite(box.h)))
      throw BadInput("face cue", "the box is not finite");
    if (frame.colour.empty()) return std::nullopt;
    if (frame.colour.type() != CV_8UC3 || frame.colour.size() != frame.depth.size())
      throw BadInput("face cue", "the colour image must be CV_8UC3 of the depth frame's size");
    const Box head{box.x, box.y + p_.head_top_rel * box.h, box.w,
                   (p_.head_bottom_rel - p_.head_top_rel) * box.h};
    const cv::Rect roi = head.to_rect(frame.colour.cols, frame.colour.rows);
    if (roi.empty()) return std::nullopt;

    // Scale so the smallest face looked for is min_face_px (never up: no detail to gain).
    const double min_face = p_.min_face_rel * box.h;
    const double scale = std::min(1.0, p_.min_face_px / min_face);
    cv::Mat grey;
    cv::cvtColor(frame.colour(roi), grey, cv::COLOR_BGR2GRAY);
    if (scale < 1.0) cv::resize(grey, grey, cv::Size(), scale, scale, cv::INTER_AREA);
    if (p_.equalize_histogram) cv::equalizeHist(grey, grey);
    const auto px = [&](double size) { return static_cast<int>(std::lround(size * scale)); };
    const cv::Size min_size(px(min_face), px(min_face));
    const cv::Size max_size(px(p_.max_face_rel * box.h), px(p_.max_face_rel * box.h));

    std::vector<cv::Rect> faces;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      cascade_.detectMultiScale(grey, faces, p_.scale_factor, p_.min_neighbours, 0, min_size,
                                max_size);
    }
    FaceCueResult result;
    if (faces.empty()) return result;
    const cv::Rect& f =
        *std::max_element(faces.begin(), faces.end(),
                          [](const auto& a, const auto& b) { return a.area() < b.area(); });
    result.face_found = true;
    result.face = {roi.x + f.x / scale, roi.y + f.y / scale, f.width / scale, f.height / scale};
    return result;
  }

  const std::string& cascade_path() const override { return path_; }

 private:
  FaceCueParams p_;
  std::string path_;
  mutable std::mutex mutex_;
  mutable cv::CascadeClassifier cascade_;
};

}  // namespace

void FaceCueParams::validate() const {
  require(std::isfinite(head_top_rel) && head_top_rel >= 0.0 && head_top_rel < 1.0, "head_top_rel",
          head_top_rel, "must be in [0, 1)");
  require(
      std::isfinite(head_bottom_rel) && head_bottom_rel > head_top_rel && head_bottom_rel <= 1.0,
      "head_bottom_rel", head_bottom_rel, "must be in (head_top_rel, 1]");
  require(std::isfinite(min_face_rel) && min_face_rel > 0.0, "min_face_rel", min_face_rel,
          "must be > 0");
  require(std::isfinite(max_face_rel) && max_face_rel > min_face_rel, "max_face_rel", max_face_rel,
          "must be > min_face_rel");
  require(std::isfinite(min_face_px) && min_face_px >= 1.0, "min_face_px", min_face_px,
          "must be >= 1");
  require(std::isfinite(scale_factor) && scale_factor > 1.0, "scale_factor", scale_factor,
          "must be > 1");
  require(min_neighbours >= 0, "min_neighbours", min_neighbours, "must be >= 0");
}

std::unique_ptr<FaceCue> FaceCue::create(const FaceCueParams& params) {
  params.validate();
  return std::make_unique<HaarFaceCue>(params);
}

std::optional<bool> FaceCue::facing_camera(const DepthFrame& frame, const Box& box) const {
  const std::optional<FaceCueResult> r = detect(frame, box);
  if (!r) return std::nullopt;
  return r->face_found;
}

}  // namespace orient
