// DetectorModel: w and b of a linear SVM, the model file (orient header + libsvm payload), and
// the libsvm trainer behind it.
#include "svm_model.hpp"

#include <svm.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>

#include "orient/detector.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

constexpr const char* kMagic = "orient-detector";
constexpr int kFormatVersion = 1;

// libsvm writes support-vector values with "%.8g"; rounding to the same digits up front makes a
// model in memory and its saved copy score bit-identically. to_chars is locale-independent.
double round_to_file_precision(double v) {
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 8).ptr;
  double out = 0.0;
  std::from_chars(buf, end, out);
  return out;
}

std::string exact(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// svm_save_model/svm_load_model only take file names, so the payload passes through a private
// temporary file (mkstemp: unique, owner-only), removed when this goes out of scope.
class TempFile {
 public:
  explicit TempFile(const std::string& for_path) {
    std::string name;
    try {
      name = (std::filesystem::temp_directory_path() / "orient-svm-XXXXXX").string();
    } catch (const std::filesystem::filesystem_error& e) {
      throw BadInput(for_path, std::string("no temporary directory: ") + e.what());
    }
    const int fd = ::mkstemp(name.data());
    if (fd < 0) throw BadInput(for_path, "cannot create a temporary file in " + name);
    ::close(fd);
    path_ = name;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string read_all(const std::string& path, const std::string& for_path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(for_path, "cannot open for reading");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw BadInput(for_path, "read error");
  return s;
}

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};
using ModelPtr = std::unique_ptr<svm_model, ModelDeleter>;

// w and b of a two-class linear libsvm model, oriented so that w.x + b > 0 means label +1.
std::pair<std::vector<double>, double> collapse(const svm_model& m, int dimension,
                                                const std::string& source) {
  std::vector<double> w(static_cast<std::size_t>(dimension), 0.0);
  for (int i = 0; i < m.l; ++i)
    for (const svm_node* p = m.SV[i]; p->index != -1; ++p) {
      if (p->index < 1 || p->index > dimension)
        throw BadInput(source, "libsvm payload has feature index " + std::to_string(p->index) +
                                   " outside 1.." + std::to_string(dimension));
      w[static_cast<std::size_t>(p->index - 1)] += m.sv_coef[0][i] * p->value;
    }
  double b = -m.rho[0];
  if (m.label[0] != 1) {  // libsvm's first label is the first class it saw in training
    for (double& v : w) v = -v;
    b = -b;
  }
  return {std::move(w), b};
}

// One "key values..." header line, parsed strictly (classic locale, every token consumed).
class HeaderReader {
 public:
  HeaderReader(const std::string& content, const std::string& path)
      : content_(content), path_(path) {}

  std::string line() {
    const std::size_t end = content_.find('\n', pos_);
    if (end == std::string::npos)
      throw BadInput(path_,
                     "truncated: header line " + std::to_string(line_no_ + 1) + " is incomplete");
    std::string s = content_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    return s;
  }

  template <typename... T>
  void values(const char* key, T&... out) {
    std::istringstream in(line());
    in.imbue(std::locale::classic());
    std::string k;
    in >> k;
    bool ok = k == key;
    ((ok = ok && static_cast<bool>(in >> out)), ...);
    std::string extra;
    if (!ok || (in >> extra))
      throw BadInput(path_, "header line " + std::to_string(line_no_) + ": expected '" + key +
                                "' with " + std::to_string(sizeof...(T)) + " value(s)");
  }

  std::size_t position() const { return pos_; }

 private:
  const std::string& content_;
  const std::string& path_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
};

}  // namespace

DetectorModel::DetectorModel(const HogDepthLayout& layout, std::vector<double> weights, double bias)
    : layout_(layout), weights_(std::move(weights)), bias_(bias) {
  layout_.validate();
  if (static_cast<int>(weights_.size()) != layout_.feature_size())
    throw InvalidParams("DetectorModel: " + std::to_string(weights_.size()) +
                        " weights for a layout of " + std::to_string(layout_.feature_size()) +
                        " features");
  if (!std::isfinite(bias_)) throw InvalidParams("DetectorModel: bias is not finite");
  for (double& w : weights_) {
    if (!std::isfinite(w)) throw InvalidParams("DetectorModel: a weight is not finite");
    w = round_to_file_precision(w);
  }
}

double DetectorModel::score(const std::vector<float>& features) const {
  if (features.size() != weights_.size())
    throw InvalidParams("DetectorModel::score: " + std::to_string(features.size()) +
                        " features for a model of " + std::to_string(weights_.size()));
  double s = bias_;
  for (std::size_t i = 0; i < weights_.size(); ++i) s += weights_[i] * features[i];
  return s;
}

void DetectorModel::save(const std::string& path) const {
  // The collapsed model as libsvm sees it: one support vector w (its non-zero entries,
  // 1-based indices), coefficient 1, rho = -b; labels +1 then -1.
  std::vector<svm_node> sv;
  for (std::size_t i = 0; i < weights_.size(); ++i)
    if (weights_[i] != 0.0) sv.push_back({static_cast<int>(i + 1), weights_[i]});
  sv.push_back({-1, 0.0});
  svm_node* sv_rows[] = {sv.data()};
  double coef[] = {1.0};
  double* coef_rows[] = {coef};
  double rho[] = {-bias_};
  int labels[] = {1, -1};
  int counts[] = {1, 0};
  svm_model m{};
  m.param.svm_type = C_SVC;
  m.param.kernel_type = LINEAR;
  m.nr_class = 2;
  m.l = 1;
  m.SV = sv_rows;
  m.sv_coef = coef_rows;
  m.rho = rho;
  m.label = labels;
  m.nSV = counts;

  const TempFile tmp(path);
  if (svm_save_model(tmp.path().c_str(), &m) != 0)
    throw BadInput(path, "libsvm could not write its model to " + tmp.path());
  const std::string payload = read_all(tmp.path(), path);

  std::ostringstream h;
  h.imbue(std::locale::classic());
  h << kMagic << "\nversion " << kFormatVersion << "\nwindow " << layout_.window_width_px << ' '
    << layout_.window_height_px << "\ncell " << layout_.cell_px << "\nblock " << layout_.block_px
    << "\nstride " << layout_.block_stride_px << "\nbins " << layout_.bins << "\ndepth_gain_per_m "
    << exact(layout_.depth_gain_per_m) << "\nbackground_margin_m "
    << exact(layout_.background_margin_m) << "\nreference_region "
    << exact(layout_.reference_left_rel) << ' ' << exact(layout_.reference_right_rel) << ' '
    << exact(layout_.reference_top_rel) << ' ' << exact(layout_.reference_bottom_rel)
    << "\npayload_bytes " << payload.size() << "\npayload_fnv1a64 " << hex64(fnv1a64(payload))
    << "\nlibsvm\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw BadInput(path, "cannot open for writing");
  out << h.str() << payload;
  out.flush();
  if (!out) throw BadInput(path, "write error");
}

DetectorModel DetectorModel::load(const std::string& path) {
  const std::string content = read_all(path, path);
  HeaderReader r(content, path);
  if (content.compare(0, std::string(kMagic).size() + 1, std::string(kMagic) + "\n") != 0)
    throw BadInput(
        path, std::string("not an orient detector model (first line must be '") + kMagic + "')");
  r.line();
  int version = 0;
  r.values("version", version);
  if (version != kFormatVersion)
    throw BadInput(path, "unsupported model format version " + std::to_string(version) +
                             " (this build reads version " + std::to_string(kFormatVersion) + ")");
  HogDepthLayout layout;
  r.values("window", layout.window_width_px, layout.window_height_px);
  r.values("cell", layout.cell_px);
  r.values("block", layout.block_px);
  r.values("stride", layout.block_stride_px);
  r.values("bins", layout.bins);
  r.values("depth_gain_per_m", layout.depth_gain_per_m);
  r.values("background_margin_m", layout.background_margin_m);
  r.values("reference_region", layout.reference_left_rel, layout.reference_right_rel,
           layout.reference_top_rel, layout.reference_bottom_rel);
  try {
    layout.validate();
  } catch (const InvalidParams& e) {
    throw BadInput(path, std::string("feature layout: ") + e.what());
  }
  std::size_t bytes = 0;
  std::string hash;
  r.values("payload_bytes", bytes);
  r.values("payload_fnv1a64", hash);
  if (r.line() != "libsvm") throw BadInput(path, "expected the line 'libsvm' before the payload");

  const std::string_view payload = std::string_view(content).substr(r.position());
  if (payload.size() < bytes)
    throw BadInput(path, "truncated: the libsvm payload has " + std::to_string(payload.size()) +
                             " of " + std::to_string(bytes) + " bytes");
  if (payload.size() > bytes)
    throw BadInput(path,
                   "trailing data after the " + std::to_string(bytes) + "-byte libsvm payload");
  if (hex64(fnv1a64(payload)) != hash)
    throw BadInput(path, "payload checksum mismatch (corrupt file)");

  ModelPtr m;
  {
    const TempFile tmp(path);
    {
      std::ofstream out(tmp.path(), std::ios::binary);
      out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
      if (!out) throw BadInput(path, "cannot write the payload to " + tmp.path());
    }
    m.reset(svm_load_model(tmp.path().c_str()));
  }
  if (!m) throw BadInput(path, "libsvm cannot read the payload");
  if (svm_get_svm_type(m.get()) != C_SVC || m->param.kernel_type != LINEAR ||
      svm_get_nr_class(m.get()) != 2 || !m->label)
    throw BadInput(path, "the payload is not a two-class linear C-SVC");
  if (!((m->label[0] == 1 && m->label[1] == -1) || (m->label[0] == -1 && m->label[1] == 1)))
    throw BadInput(path, "the payload's labels must be +1 (person) and -1");
  auto [w, b] = collapse(*m, layout.feature_size(), path);
  return DetectorModel(layout, std::move(w), b);
}

namespace detail {

LinearSvm train_linear_svm(const std::vector<std::vector<float>>& features,
                           const std::vector<int>& labels, const SvmOptions& options) {
  if (features.size() != labels.size() || features.empty())
    throw InvalidParams("train_linear_svm: features and labels must be non-empty and match");
  const std::size_t dim = features.front().size();
  bool has_pos = false, has_neg = false;
  std::vector<std::size_t> start;
  std::vector<svm_node> nodes;
  std::vector<double> y;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (features[i].size() != dim)
      throw InvalidParams("train_linear_svm: feature vectors differ in size");
    if (labels[i] != 1 && labels[i] != -1)
      throw InvalidParams("train_linear_svm: labels must be +1 or -1");
    has_pos |= labels[i] == 1;
    has_neg |= labels[i] == -1;
    start.push_back(nodes.size());
    // Sparse rows: flat depth regions give many exactly-zero HOG cells.
    for (std::size_t j = 0; j < dim; ++j)
      if (features[i][j] != 0.0f) nodes.push_back({static_cast<int>(j + 1), features[i][j]});
    nodes.push_back({-1, 0.0});
    y.push_back(labels[i]);
  }
  if (!has_pos || !has_neg)
    throw InvalidParams("train_linear_svm: training needs both positives and negatives");
  std::vector<svm_node*> rows;
  for (std::size_t s : start) rows.push_back(&nodes[s]);

  svm_problem prob{static_cast<int>(rows.size()), y.data(), rows.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = LINEAR;
  param.cache_size = options.cache_mb;
  param.eps = options.eps;
  param.C = options.c;
  param.shrinking = 1;
  if (const char* err = svm_check_parameter(&prob, &param))
    throw InvalidParams(std::string("train_linear_svm: libsvm rejects the options: ") + err);
  svm_set_print_string_function([](const char*) {});
  const ModelPtr m(svm_train(&prob, &param));
  if (!m) throw InvalidParams("train_linear_svm: libsvm returned no model");
  LinearSvm out;
  std::tie(out.weights, out.bias) = collapse(*m, static_cast<int>(dim), "svm_train");
  out.support_vectors = m->l;
  return out;
}

}  // namespace detail
}  // namespace orient
