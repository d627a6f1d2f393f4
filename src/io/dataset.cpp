#include "orient/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <utility>
#include <zlib.h>

#include "orient/error.hpp"

namespace orient {
namespace fs = std::filesystem;
namespace {

// ---- small helpers ----------------------------------------------------------------------------

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

/// Shortest text that reads back as the same double.
std::string number_text(double v) { return fmt::format("{}", v); }

/// As number_text, but always with a decimal point or exponent, so YAML readers see a real.
std::string real_text(double v) {
  std::string s = number_text(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::optional<double> parse_double(const std::string& text) {
  const std::string t = trim(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(const std::string& text) {
  const std::string t = trim(text);
  if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '-')) return {};
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (end != t.c_str() + t.size() || errno == ERANGE) return std::nullopt;
  return static_cast<std::int64_t>(v);
}

/// The whole file, or BadInput(path, why not).
std::string read_text_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw BadInput(path, "no such file");
  if (fs::is_directory(st)) throw BadInput(path, "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path, std::string("cannot open file: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw BadInput(path, "read error");
  return ss.str();
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw BadInput(path, std::string("cannot create file: ") + std::strerror(errno));
  out << text;
  out.flush();
  if (!out) throw BadInput(path, "write failed");
}

// ---- a YAML subset ----------------------------------------------------------------------------
// OpenCV's FileStorage cannot read ROS files (no %YAML header, "---" document markers, block
// sequences at the key's indentation), so those are parsed here: block mappings and sequences by
// indentation, flow [..] and {..} collections, plain and quoted scalars, comments, tags ignored.
// Both parsers produce this tree so that one function extracts the camera from either.

struct Yaml {
  enum class Kind { kNull, kScalar, kSeq, kMap };
  Kind kind = Kind::kNull;
  std::string scalar;
  std::vector<Yaml> items;
  std::vector<std::pair<std::string, Yaml>> members;

  const Yaml* find(const std::string& key) const {
    for (const auto& [k, v] : members)
      if (k == key) return &v;
    return nullptr;
  }
};

class YamlParser {
 public:
  YamlParser(const std::string& text, const std::string& path) : path_(path) { split(text); }

  Yaml parse() {
    if (lines_.empty()) fail(1, "the file holds no YAML keys");
    std::size_t i = 0;
    Yaml root = block(i, lines_[0].indent);
    if (i < lines_.size()) fail(lines_[i].number, "unexpected indentation");
    return root;
  }

 private:
  struct Line {
    int number;
    int indent;
    std::string text;
  };

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw BadInput(path_, "YAML line " + std::to_string(line) + ": " + what);
  }

  static std::string strip_comment(const std::string& s) {
    char quote = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) {
        return s.substr(0, i);
      }
    }
    return s;
  }

  void split(const std::string& text) {
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
      ++number;
      const std::string s = strip_comment(raw);
      const std::string t = trim(s);
      if (t.empty()) continue;
      if (t[0] == '%') continue;  // directive
      if (t == "---" || t == "...") {
        if (lines_.empty()) continue;
        break;  // the first document only (a topic echo repeats messages)
      }
      const std::size_t indent = s.find_first_not_of(' ');
      if (s[indent] == '\t') fail(number, "tab in indentation");
      lines_.push_back({number, static_cast<int>(indent), t});
    }
  }

  static bool is_item(const Line& l) {
    return l.text == "-" || (l.text.size() > 1 && l.text[0] == '-' && l.text[1] == ' ');
  }

  /// Position of the ':' that ends a key (followed by a space or the end), outside quotes.
  static std::size_t key_colon(const std::string& s) {
    char quote = 0;
    int depth = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++depth;
      } else if (c == ']' || c == '}') {
        --depth;
      } else if (c == ':' && depth == 0 && (i + 1 == s.size() || s[i + 1] == ' ')) {
        return i;
      }
    }
    return std::string::npos;
  }

  static std::string unquote(const std::string& s) {
    if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front())
      return s.substr(1, s.size() - 2);
    return s;
  }

  static std::string drop_tag(const std::string& s) {
    if (s.empty() || s[0] != '!') return s;
    const std::size_t sp = s.find(' ');
    return sp == std::string::npos ? std::string() : trim(s.substr(sp + 1));
  }

  Yaml block(std::size_t& i, int indent) {
    return is_item(lines_[i]) ? sequence(i, indent) : mapping(i, indent);
  }

  Yaml mapping(std::size_t& i, int indent) {
    Yaml node;
    node.kind = Yaml::Kind::kMap;
    while (i < lines_.size() && lines_[i].indent == indent && !is_item(lines_[i])) {
      const Line& l = lines_[i];
      const std::size_t colon = key_colon(l.text);
      if (colon == std::string::npos) fail(l.number, "expected 'key: value', got '" + l.text + "'");
      const std::string key = unquote(trim(l.text.substr(0, colon)));
      const std::string rest = drop_tag(trim(l.text.substr(colon + 1)));
      const int number = l.number;
      ++i;
      Yaml value;
      if (!rest.empty()) {
        value = inline_value(rest, i, number);
      } else if (i < lines_.size() && lines_[i].indent > indent) {
        value = block(i, lines_[i].indent);
      } else if (i < lines_.size() && lines_[i].indent == indent && is_item(lines_[i])) {
        value = sequence(i, indent);  // "k:\n- 1\n- 2", as ros2 topic echo writes lists
      }
      node.members.emplace_back(key, std::move(value));
    }
    if (i < lines_.size() && lines_[i].indent > indent)
      fail(lines_[i].number, "unexpected indentation");
    return node;
  }

  Yaml sequence(std::size_t& i, int indent) {
    Yaml node;
    node.kind = Yaml::Kind::kSeq;
    while (i < lines_.size() && lines_[i].indent == indent && is_item(lines_[i])) {
      const std::string rest = trim(lines_[i].text.substr(1));
      const int number = lines_[i].number;
      ++i;
      if (rest.empty()) {
        node.items.push_back(
            i < lines_.size() && lines_[i].indent > indent ? block(i, lines_[i].indent) : Yaml{});
      } else if (rest[0] != '[' && rest[0] != '{' && key_colon(rest) != std::string::npos) {
        fail(number, "a sequence of mappings is not supported here");
      } else {
        node.items.push_back(inline_value(rest, i, number));
      }
    }
    return node;
  }

  /// A value on the key's line; a flow collection may continue on the following lines.
  Yaml inline_value(std::string text, std::size_t& i, int number) {
    if (text[0] == '[' || text[0] == '{') {
      while (!balanced(text) && i < lines_.size()) text += " " + lines_[i++].text;
      std::size_t pos = 0;
      Yaml v = flow(text, pos, number);
      skip_spaces(text, pos);
      if (pos != text.size()) fail(number, "unexpected text after a flow collection");
      return v;
    }
    Yaml v;
    v.kind = Yaml::Kind::kScalar;
    v.scalar = unquote(text);
    return v;
  }

  static bool balanced(const std::string& s) {
    int depth = 0;
    char quote = 0;
    for (const char c : s) {
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++depth;
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
    return depth <= 0;
  }

  static void skip_spaces(const std::string& s, std::size_t& pos) {
    while (pos < s.size() && (s[pos] == ' ' || s[pos] == '\t')) ++pos;
  }

  Yaml flow(const std::string& s, std::size_t& pos, int number) {
    skip_spaces(s, pos);
    if (pos >= s.size()) fail(number, "unterminated flow collection");
    const char open = s[pos];
    if (open == '[' || open == '{') {
      const char close = open == '[' ? ']' : '}';
      Yaml node;
      node.kind = open == '[' ? Yaml::Kind::kSeq : Yaml::Kind::kMap;
      ++pos;
      skip_spaces(s, pos);
      if (pos < s.size() && s[pos] == close) {
        ++pos;
        return node;
      }
      while (true) {
        if (node.kind == Yaml::Kind::kSeq) {
          node.items.push_back(flow(s, pos, number));
        } else {
          const std::string key = unquote(trim(flow_scalar(s, pos, ":")));
          if (pos >= s.size() || s[pos] != ':') fail(number, "expected ':' in a flow mapping");
          ++pos;
          node.members.emplace_back(key, flow(s, pos, number));
        }
        skip_spaces(s, pos);
        if (pos >= s.size()) fail(number, "unterminated flow collection");
        if (s[pos] == close) {
          ++pos;
          return node;
        }
        if (s[pos] != ',') fail(number, std::string("expected ',' or '") + close + "'");
        ++pos;
      }
    }
    Yaml v;
    v.kind = Yaml::Kind::kScalar;
    v.scalar = unquote(trim(flow_scalar(s, pos, ",]}")));
    return v;
  }

  static std::string flow_scalar(const std::string& s, std::size_t& pos, const char* stops) {
    skip_spaces(s, pos);
    const std::size_t begin = pos;
    if (pos < s.size() && (s[pos] == '"' || s[pos] == '\'')) {
      const char q = s[pos];
      const std::size_t end = s.find(q, pos + 1);
      pos = end == std::string::npos ? s.size() : end + 1;
      return s.substr(begin, pos - begin);
    }
    while (pos < s.size() && !std::strchr(stops, s[pos])) ++pos;
    return s.substr(begin, pos - begin);
  }

  std::string path_;
  std::vector<Line> lines_;
};

Yaml from_file_node(const cv::FileNode& n) {
  Yaml y;
  if (n.isMap()) {
    y.kind = Yaml::Kind::kMap;
    for (const std::string& key : n.keys()) y.members.emplace_back(key, from_file_node(n[key]));
  } else if (n.isSeq()) {
    y.kind = Yaml::Kind::kSeq;
    for (auto it = n.begin(); it != n.end(); ++it) y.items.push_back(from_file_node(*it));
  } else if (n.isInt()) {
    y.kind = Yaml::Kind::kScalar;
    y.scalar = std::to_string(static_cast<int>(n));
  } else if (n.isReal()) {
    y.kind = Yaml::Kind::kScalar;
    y.scalar = number_text(static_cast<double>(n));
  } else if (n.isString()) {
    y.kind = Yaml::Kind::kScalar;
    y.scalar = static_cast<std::string>(n);
  }
  return y;
}

/// Whether the first key of the file starts its line, as in every file FileStorage writes.
/// OpenCV 4.6's FileStorage never returns (an endless loop in persistence_yml.cpp) on a file
/// whose first key is indented and a later, less indented key holds a block sequence, e.g.
/// "%YAML:1.0\n n: 1\nd:\n- 1\n" (found by fuzz/camera_yaml.cpp), so such files skip it.
bool first_key_unindented(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '%' || t[0] == '#' || t == "---") continue;
    return line[0] != ' ' && line[0] != '\t';
  }
  return true;
}

// ---- the camera from a YAML tree --------------------------------------------------------------

class CameraReader {
 public:
  CameraReader(const Yaml& root, const std::string& path) : root_(root), path_(path) {
    if (root.kind != Yaml::Kind::kMap) fail("expected a YAML mapping of keys");
  }

  [[noreturn]] void fail(const std::string& why) const { throw BadInput(path_, why); }

  /// The first of `keys` present and not null.
  const Yaml* find(std::initializer_list<const char*> keys, std::string* which = nullptr) const {
    for (const char* k : keys) {
      const Yaml* v = root_.find(k);
      if (v && v->kind != Yaml::Kind::kNull) {
        if (which) *which = k;
        return v;
      }
    }
    return nullptr;
  }

  double number(const Yaml& v, const std::string& key) const {
    if (v.kind != Yaml::Kind::kScalar) fail(key + ": expected a number");
    const std::optional<double> d = parse_double(v.scalar);
    if (!d) fail(key + ": expected a number, got '" + v.scalar + "'");
    return *d;
  }

  std::optional<double> optional_number(const char* key) const {
    const Yaml* v = find({key});
    if (!v) return std::nullopt;
    return number(*v, key);
  }

  int positive_int(std::initializer_list<const char*> keys, const std::string& what) const {
    std::string key;
    const Yaml* v = find(keys, &key);
    if (!v) fail("no " + what);
    const std::optional<std::int64_t> n =
        v->kind == Yaml::Kind::kScalar ? parse_int(v->scalar) : std::nullopt;
    if (!n || *n <= 0 || *n > 100000)
      fail(key + ": expected a positive integer number of pixels, got '" + v->scalar + "'");
    return static_cast<int>(*n);
  }

  /// A matrix as its numbers: a sequence, or a mapping with `data` (rows/cols checked if given).
  std::vector<double> values(const Yaml& v, const std::string& key) const {
    const Yaml* seq = &v;
    if (v.kind == Yaml::Kind::kMap) {
      seq = v.find("data");
      if (!seq) fail(key + ": no data");
    }
    if (seq->kind != Yaml::Kind::kSeq) fail(key + ": expected a list of numbers");
    std::vector<double> out;
    for (const Yaml& item : seq->items) out.push_back(number(item, key));
    if (v.kind == Yaml::Kind::kMap) {
      const Yaml* rows = v.find("rows");
      const Yaml* cols = v.find("cols");
      if (rows && cols) {
        const double r = number(*rows, key + ".rows"), c = number(*cols, key + ".cols");
        if (r * c != static_cast<double>(out.size()))
          fail(fmt::format("{}: rows x cols = {} x {} but data has {} numbers", key, r, c,
                           out.size()));
      }
    }
    return out;
  }

 private:
  const Yaml& root_;
  const std::string& path_;
};

Camera camera_from_yaml(const Yaml& root, const std::string& path, double default_depth_scale) {
  const CameraReader r(root, path);
  Camera cam;
  cam.pinhole.width = r.positive_int({"image_width", "width"}, "image_width (width)");
  cam.pinhole.height = r.positive_int({"image_height", "height"}, "image_height (height)");

  std::string k_key;
  const Yaml* k = r.find({"camera_matrix", "K", "k"}, &k_key);
  if (!k) r.fail("no camera_matrix (the 3x3 intrinsics; K in a CameraInfo message)");
  const std::vector<double> m = r.values(*k, k_key);
  if (m.size() != 9) r.fail(fmt::format("{}: expected 9 numbers (3x3), got {}", k_key, m.size()));
  cam.pinhole.fx = m[0];
  cam.pinhole.fy = m[4];
  cam.pinhole.cx = m[2];
  cam.pinhole.cy = m[5];
  for (const auto& [name, f] : {std::pair{"fx", m[0]}, std::pair{"fy", m[4]}})
    if (!(std::isfinite(f) && f > 0.0))
      r.fail(fmt::format("{}: {} = {} is not a positive focal length (pixels)", k_key, name,
                         std::isnan(f) ? std::string("NaN") : number_text(f)));
  if (!std::isfinite(m[2]) || !std::isfinite(m[5]))
    r.fail(k_key + ": the principal point (cx, cy) is not finite");
  // orient's pinhole has no skew; sub-millipixel skew from a calibration changes nothing.
  if (std::abs(m[1]) > 1e-3 || m[3] != 0.0 || m[6] != 0.0 || m[7] != 0.0 || m[8] != 1.0)
    r.fail(k_key + ": expected a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1]");

  std::string d_key;
  if (const Yaml* d = r.find({"distortion_coefficients", "D", "d"}, &d_key))
    cam.distortion = r.values(*d, d_key);

  cam.depth_scale = r.optional_number("depth_scale").value_or(default_depth_scale);
  if (const auto h = r.optional_number("camera_height_m")) {
    cam.ground.height_m = *h;
    cam.height_given = true;
  }
  if (const auto p = r.optional_number("camera_pitch_deg")) cam.ground.pitch_deg = *p;
  if (const auto f = r.optional_number("fps")) cam.fps = *f;
  try {
    cam.validate();
  } catch (const InvalidParams& e) {
    r.fail(e.what());
  }
  return cam;
}

// ---- PNG structure ----------------------------------------------------------------------------
// Checked before decoding: libpng reports a truncated or damaged file by printing to stderr, and
// the IHDR alone tells what kind of image a wrong file is.

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

struct PngHeader {
  int width = 0;
  int height = 0;
  int bit_depth = 0;
  int colour_type = 0;

  std::string kind() const {
    const char* c = "unknown-colour-type";
    switch (colour_type) {
      case 0:
        c = "greyscale";
        break;
      case 2:
        c = "RGB";
        break;
      case 3:
        c = "palette";
        break;
      case 4:
        c = "greyscale+alpha";
        break;
      case 6:
        c = "RGBA";
        break;
      default:
        break;
    }
    return fmt::format("{}-bit {} PNG", bit_depth, c);
  }
};

std::vector<unsigned char> read_binary_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw BadInput(path, "no such file");
  if (fs::is_directory(st)) throw BadInput(path, "is a folder, expected a PNG file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path, std::string("cannot open file: ") + std::strerror(errno));
  // One sized read: a byte-by-byte stream iterator costs ~0.4 ms on a 640x480 depth PNG.
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw BadInput(path, "cannot tell the file's size");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (in.gcount() != size) throw BadInput(path, "read error: the file shrank while being read");
  return bytes;
}

PngHeader check_png(const std::string& path, const std::vector<unsigned char>& b) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.empty()) throw BadInput(path, "empty file (0 bytes)");
  if (b.size() < 8 || std::memcmp(b.data(), kSignature, 8) != 0)
    throw BadInput(path, "not a PNG file");
  PngHeader h;
  std::size_t pos = 8;
  bool first = true;
  while (true) {
    if (b.size() - pos < 12)
      throw BadInput(path, fmt::format("truncated PNG: the file ends after {} bytes, before its "
                                       "IEND chunk",
                                       b.size()));
    const std::uint32_t len = be32(&b[pos]);
    const std::string type(reinterpret_cast<const char*>(&b[pos + 4]), 4);
    if (len > 0x7FFFFFFFu || b.size() - pos - 12 < len)
      throw BadInput(path, fmt::format("truncated PNG: the file ends inside its {} chunk (after "
                                       "{} bytes)",
                                       type, b.size()));
    if (::crc32(0L, &b[pos + 4], len + 4) != be32(&b[pos + 8 + len]))
      throw BadInput(
          path, fmt::format("corrupt PNG: checksum error in its {} chunk at byte {}", type, pos));
    if (first) {
      if (type != "IHDR" || len != 13) throw BadInput(path, "corrupt PNG: no IHDR chunk first");
      h.width = static_cast<int>(std::min<std::uint32_t>(be32(&b[pos + 8]), 0x7FFFFFFF));
      h.height = static_cast<int>(std::min<std::uint32_t>(be32(&b[pos + 12]), 0x7FFFFFFF));
      h.bit_depth = b[pos + 16];
      h.colour_type = b[pos + 17];
      first = false;
    }
    if (type == "IEND") return h;
    pos += 12 + std::size_t{len};
  }
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

cv::Mat decode(const std::string& path, const std::vector<unsigned char>& bytes) {
  cv::Mat img;
  try {
    img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw BadInput(path, "cannot decode PNG: " + trim(e.err));
  }
  if (img.empty()) throw BadInput(path, "cannot decode PNG (damaged image data)");
  return img;
}

// ---- frames.csv -------------------------------------------------------------------------------

constexpr const char* kFramesHeader = "frame,timestamp_s";
constexpr const char* kPoseHeader = ",tx,ty,tz,qx,qy,qz,qw";

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

bool is_rotation(const Eigen::Matrix3d& r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         r.determinant() > 0.0;
}

// ---- writing files atomically ----------------------------------------------------------------

/// Writes `bytes` to a hidden temporary next to `path`, then renames it into place, so that a
/// reader never sees a partial file under the final name.
void write_file_atomically(const fs::path& path, const std::vector<unsigned char>& bytes) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".part");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw BadInput(tmp.string(), std::string("cannot create file: ") + std::strerror(errno));
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw BadInput(tmp.string(), "write failed (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw BadInput(path.string(), "cannot rename the temporary file: " + ec.message());
}

std::vector<unsigned char> encode_png(const cv::Mat& img, const std::string& what) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(".png", img, buf)) throw BadInput(what, "cannot encode PNG");
  return buf;
}

/// Whether `name` is a file a DatasetWriter puts in depth/ or rgb/ (a frame or its temporary).
bool is_dataset_image(const std::string& name) {
  if (frame_number_from_file_name(name)) return true;
  const std::string suffix = ".part";
  return name.size() > 1 + suffix.size() && name[0] == '.' &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
         frame_number_from_file_name(name.substr(1, name.size() - 1 - suffix.size()));
}

void remove_previous_dataset(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"camera.yaml", "frames.csv", "labels.jsonl"}) {
    fs::remove(dir / f, ec);
    if (ec) throw BadInput((dir / f).string(), "cannot remove: " + ec.message());
  }
  for (const char* sub : {"depth", "rgb"}) {
    const fs::path d = dir / sub;
    if (!fs::is_directory(d, ec)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(d, ec)) {
      if (e.is_regular_file(ec) && is_dataset_image(e.path().filename().string())) {
        fs::remove(e.path(), ec);
        if (ec) throw BadInput(e.path().string(), "cannot remove: " + ec.message());
      }
    }
    if (ec) throw BadInput(d.string(), "cannot list: " + ec.message());
    if (fs::is_empty(d, ec)) fs::remove(d, ec);
  }
}

}  // namespace

// ---- camera.yaml ------------------------------------------------------------------------------

Camera read_camera_yaml(const std::string& path, double default_depth_scale) {
  const std::string text = read_text_file(path);
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw BadInput(path, "empty file");
  // Only text the subset parser accepts reaches OpenCV: FileStorage 4.6 loops forever on some
  // damaged files (fuzz/crashes/camera_yaml_opencv_hang*.yaml), and the subset parser's error
  // names the line.
  const Yaml root = YamlParser(text, path).parse();
  if (text.compare(first, 5, "%YAML") == 0 && first_key_unindented(text)) {
    // The contract's form: read it the way OpenCV (and cv2 in Python) does. A ROS file given a
    // %YAML header may use what OpenCV's parser lacks ("---" markers, unindented block
    // sequences); then the subset parser's reading stands.
    try {
      const cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
      if (fs.isOpened())
        return camera_from_yaml(from_file_node(fs.root()), path, default_depth_scale);
    } catch (const Error&) {
      throw;
    } catch (const std::exception&) {
      // cv::Exception, or std::length_error that FileStorage lets out on some damaged files.
    }
  }
  return camera_from_yaml(root, path, default_depth_scale);
}

void write_camera_yaml(const std::string& path, const Camera& camera) {
  camera.validate();
  const PinholeCamera& p = camera.pinhole;
  std::string y = "%YAML:1.0\n";
  y += "# orient camera description (docs/formats.md)\n";
  y += fmt::format("image_width: {}\nimage_height: {}\n", p.width, p.height);
  y += "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";
  y += fmt::format("   data: [ {}, 0., {}, 0., {}, {}, 0., 0., 1. ]\n", real_text(p.fx),
                   real_text(p.cx), real_text(p.fy), real_text(p.cy));
  if (!camera.distortion.empty()) {
    std::vector<std::string> d;
    for (const double v : camera.distortion) d.push_back(real_text(v));
    y += fmt::format(
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: {}\n   dt: d\n"
        "   data: [ {} ]\n",
        d.size(), fmt::join(d, ", "));
  }
  y += fmt::format("depth_scale: {}\n", real_text(camera.depth_scale));
  if (camera.height_given)
    y += fmt::format("camera_height_m: {}\n", real_text(camera.ground.height_m));
  y += fmt::format("camera_pitch_deg: {}\n", real_text(camera.ground.pitch_deg));
  y += fmt::format("fps: {}\n", real_text(camera.fps));
  write_text_file(path, y);
}

// ---- frames.csv -------------------------------------------------------------------------------

std::string frames_csv_header(bool with_pose) {
  return std::string(kFramesHeader) + (with_pose ? kPoseHeader : "");
}

std::string format_frames_csv_row(const FrameInfo& info, bool with_pose) {
  std::string row = std::to_string(info.frame) + ",";
  if (info.timestamp_s) {
    if (!std::isfinite(*info.timestamp_s))
      throw InvalidParams("frames.csv: frame " + std::to_string(info.frame) +
                          " timestamp_s is not finite");
    row += number_text(*info.timestamp_s);
  }
  if (!with_pose) return row;
  if (!info.world_from_camera) return row + ",,,,,,,";
  const Eigen::Isometry3d& t = *info.world_from_camera;
  if (!is_rotation(t.linear()) || !t.translation().allFinite())
    throw InvalidParams("frames.csv: frame " + std::to_string(info.frame) +
                        " world_from_camera is not a rigid transform");
  const Eigen::Quaterniond q(t.linear());
  for (const double v :
       {t.translation().x(), t.translation().y(), t.translation().z(), q.x(), q.y(), q.z(), q.w()})
    row += "," + number_text(v);
  return row;
}

FramesCsv read_frames_csv(const std::string& path) {
  std::istringstream in(read_text_file(path));
  FramesCsv out;
  std::vector<int> line_of;
  std::string line;
  int n = 0;
  bool header_seen = false;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    const std::string t = trim(line);
    if (t.empty()) continue;
    const std::vector<std::string> cells = split_csv(t);
    const std::string where = "line " + std::to_string(n) + ": ";
    if (!header_seen) {
      std::string joined;
      for (std::size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
      if (joined == frames_csv_header(false)) {
        out.has_poses = false;
      } else if (joined == frames_csv_header(true)) {
        out.has_poses = true;
      } else {
        throw BadInput(path, where + "header is '" + joined + "', expected '" + kFramesHeader +
                                 "' or '" + kFramesHeader + kPoseHeader + "'");
      }
      header_seen = true;
      columns = cells.size();
      continue;
    }
    if (cells.size() != columns)
      throw BadInput(path,
                     where + fmt::format("{} cells, the header has {}", cells.size(), columns));
    FrameInfo info;
    const std::optional<std::int64_t> frame = parse_int(cells[0]);
    if (!frame || *frame < 0)
      throw BadInput(path, where + "frame '" + cells[0] + "' is not an integer >= 0");
    info.frame = *frame;
    if (!cells[1].empty()) {
      const std::optional<double> ts = parse_double(cells[1]);
      if (!ts || !std::isfinite(*ts))
        throw BadInput(path, where + "timestamp_s '" + cells[1] + "' is not a number");
      info.timestamp_s = ts;
    }
    if (out.has_poses) {
      const auto given = std::count_if(cells.begin() + 2, cells.end(),
                                       [](const std::string& c) { return !c.empty(); });
      if (given != 0 && given != 7)
        throw BadInput(path, where + "a pose needs all of tx,ty,tz,qx,qy,qz,qw (or none)");
      if (given == 7) {
        double v[7];
        for (int i = 0; i < 7; ++i) {
          const std::optional<double> d = parse_double(cells[2 + i]);
          if (!d || !std::isfinite(*d))
            throw BadInput(path, where + "pose value '" + cells[2 + i] + "' is not a number");
          v[i] = *d;
        }
        Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // w, x, y, z
        const double norm = q.norm();
        if (std::abs(norm - 1.0) > 1e-3)
          throw BadInput(path, where + fmt::format("quaternion (qx, qy, qz, qw) = ({}, {}, {}, {}) "
                                                   "has norm {:.6g}, expected a unit quaternion",
                                                   v[3], v[4], v[5], v[6], norm));
        q.normalize();
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.linear() = q.toRotationMatrix();
        t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        info.world_from_camera = t;
      }
    }
    out.frames.push_back(std::move(info));
    line_of.push_back(n);
  }
  if (!header_seen)
    throw BadInput(path, std::string("empty file, expected the header '") + kFramesHeader + "'");

  std::vector<std::size_t> order(out.frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.frames[a].frame < out.frames[b].frame;
  });
  std::vector<FrameInfo> sorted;
  sorted.reserve(order.size());
  const FrameInfo* last_timed = nullptr;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const FrameInfo& f = out.frames[order[k]];
    const std::string where = "line " + std::to_string(line_of[order[k]]) + ": ";
    if (k > 0 && f.frame == out.frames[order[k - 1]].frame)
      throw BadInput(path, where + fmt::format("frame {} is listed twice (also line {})", f.frame,
                                               line_of[order[k - 1]]));
    if (f.timestamp_s) {
      if (last_timed && *f.timestamp_s < *last_timed->timestamp_s)
        throw BadInput(path, where + fmt::format("frame {} has timestamp_s {}, earlier than frame "
                                                 "{}'s {}",
                                                 f.frame, *f.timestamp_s, last_timed->frame,
                                                 *last_timed->timestamp_s));
      last_timed = &f;
    }
  }
  for (const std::size_t i : order) sorted.push_back(std::move(out.frames[i]));
  out.frames = std::move(sorted);
  return out;
}

void write_frames_csv(const std::string& path, const FramesCsv& table) {
  std::string text = frames_csv_header(table.has_poses) + "\n";
  for (const FrameInfo& f : table.frames) text += format_frames_csv_row(f, table.has_poses) + "\n";
  write_text_file(path, text);
}

// ---- images -----------------------------------------------------------------------------------

std::optional<std::int64_t> frame_number_from_file_name(const std::string& name) {
  const std::string ext = ".png";
  if (name.size() <= ext.size() || name.size() > 18 + ext.size() ||
      name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
    return std::nullopt;
  std::int64_t n = 0;
  for (std::size_t i = 0; i + ext.size() < name.size(); ++i) {
    const char c = name[i];
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + (c - '0');
  }
  return n;
}

std::string frame_file_name(std::int64_t frame) { return fmt::format("{:06d}.png", frame); }

cv::Mat read_depth_png(const std::string& path, const PinholeCamera* expected) {
  const std::vector<unsigned char> bytes = read_binary_file(path);
  const PngHeader h = check_png(path, bytes);
  if (h.bit_depth != 16 || h.colour_type != 0)
    throw BadInput(path, h.kind() + ", expected 16-bit single-channel depth");
  if (expected && (h.width != expected->width || h.height != expected->height))
    throw BadInput(path, "image is " + size_text(h.width, h.height) + ", the camera is " +
                             size_text(expected->width, expected->height));
  cv::Mat img = decode(path, bytes);
  if (img.type() != CV_16UC1)
    throw BadInput(path, "decoded to an unexpected image type, expected 16-bit single-channel");
  return img;
}

cv::Mat read_colour_png(const std::string& path, const cv::Size& expected_size) {
  const std::vector<unsigned char> bytes = read_binary_file(path);
  const PngHeader h = check_png(path, bytes);
  if (h.bit_depth > 8) throw BadInput(path, h.kind() + ", expected 8-bit colour");
  if (!expected_size.empty() &&
      (h.width != expected_size.width || h.height != expected_size.height))
    throw BadInput(path, "image is " + size_text(h.width, h.height) + ", the depth frame is " +
                             size_text(expected_size.width, expected_size.height));
  cv::Mat img = decode(path, bytes);
  if (img.depth() != CV_8U) throw BadInput(path, h.kind() + ", expected 8-bit colour");
  cv::Mat bgr;
  switch (img.channels()) {
    case 1:
      cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = img;
      break;
    case 4:
      cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw BadInput(path, h.kind() + ", expected 8-bit colour");
  }
  return bgr;
}

cv::Mat quantize_depth(const DepthFrame& frame, double depth_scale) {
  if (!(std::isfinite(depth_scale) && depth_scale > 0.0))
    throw InvalidParams("quantize_depth: depth_scale must be positive");
  frame.validate("frame " + std::to_string(frame.number));
  if (frame.depth.type() == CV_16UC1 && frame.depth_scale == depth_scale) return frame.depth;
  const double k = (frame.depth.type() == CV_16UC1 ? frame.depth_scale : 1.0) / depth_scale;
  cv::Mat out(frame.depth.size(), CV_16UC1);
  for (int r = 0; r < out.rows; ++r) {
    std::uint16_t* dst = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < out.cols; ++c) {
      const double v = frame.depth.type() == CV_16UC1
                           ? static_cast<double>(frame.depth.at<std::uint16_t>(r, c))
                           : static_cast<double>(frame.depth.at<float>(r, c));
      dst[c] = v <= 0.0 ? 0 : static_cast<std::uint16_t>(std::min(65535.0, std::round(v * k)));
    }
  }
  return out;
}

// ---- DatasetWriter ----------------------------------------------------------------------------

DatasetWriter::DatasetWriter(const std::string& dir, const Camera& camera, bool overwrite,
                             bool write_poses)
    : dir_(dir), camera_(camera), write_poses_(write_poses) {
  camera_.validate();
  const fs::path d(dir_);
  std::error_code ec;
  if (fs::exists(d, ec)) {
    if (!fs::is_directory(d, ec)) throw BadInput(dir_, "exists and is not a folder");
    if (!fs::is_empty(d, ec)) {
      if (!overwrite) throw BadInput(dir_, "exists and is not empty; use --force");
      remove_previous_dataset(d);
    }
  }
  fs::create_directories(d / "depth", ec);
  if (ec) throw BadInput((d / "depth").string(), "cannot create folder: " + ec.message());
  write_camera_yaml((d / "camera.yaml").string(), camera_);
  const std::string csv = (d / "frames.csv").string();
  frames_csv_.open(csv, std::ios::binary | std::ios::trunc);
  if (!frames_csv_) throw BadInput(csv, std::string("cannot create file: ") + std::strerror(errno));
  frames_csv_ << frames_csv_header(write_poses_) << '\n';
  frames_csv_.flush();
  if (!frames_csv_) throw BadInput(csv, "write failed");
}

void DatasetWriter::write(const DepthFrame& frame) { write_frame(frame, nullptr); }

void DatasetWriter::write(const DepthFrame& frame, const FrameLabel& label) {
  write_frame(frame, &label);
}

void DatasetWriter::write_frame(const DepthFrame& frame, const FrameLabel* label) {
  const fs::path d(dir_);
  const std::string what = "frame " + std::to_string(frame.number) + ": ";
  if (frame.number < 0) throw BadInput(dir_, what + "frame numbers must be >= 0");
  if (last_frame_ && frame.number <= *last_frame_)
    throw BadInput(dir_, what + "frame numbers must increase (the previous frame was " +
                             std::to_string(*last_frame_) + ")");
  if (frame.width() != camera_.pinhole.width || frame.height() != camera_.pinhole.height)
    throw BadInput(dir_, what + "depth is " + size_text(frame.width(), frame.height()) +
                             ", the camera is " +
                             size_text(camera_.pinhole.width, camera_.pinhole.height));
  if (label && label->frame != frame.number)
    throw BadInput(dir_, what + "the label is for frame " + std::to_string(label->frame));
  const bool has_colour = !frame.colour.empty();
  if (colour_ && *colour_ != has_colour)
    throw BadInput(dir_, what + (has_colour ? "has colour but the first frame had none"
                                            : "has no colour but the first frame had"));

  // Everything that can fail on bad values is done before anything is written.
  cv::Mat units;
  try {
    units = quantize_depth(frame, camera_.depth_scale);
  } catch (const BadInput& e) {
    throw BadInput(dir_, what + e.reason());
  }
  const std::vector<unsigned char> depth_png = encode_png(units, dir_);
  std::vector<unsigned char> colour_png;
  if (has_colour) colour_png = encode_png(frame.colour, dir_);
  FrameInfo info;
  info.frame = frame.number;
  info.timestamp_s = frame.timestamp_s;
  if (write_poses_) info.world_from_camera = frame.world_from_camera;
  std::string row;
  try {
    row = format_frames_csv_row(info, write_poses_);
  } catch (const InvalidParams& e) {
    throw BadInput(dir_, what + e.what());
  }
  const std::string label_line = label ? format_label_line(*label) : std::string();

  const std::string csv = (d / "frames.csv").string();
  frames_csv_ << row << '\n';
  frames_csv_.flush();
  if (!frames_csv_) throw BadInput(csv, "write failed (disk full?)");
  if (label) {
    const std::string path = (d / "labels.jsonl").string();
    if (!labels_.is_open()) {
      labels_.open(path, std::ios::binary | std::ios::trunc);
      if (!labels_)
        throw BadInput(path, std::string("cannot create file: ") + std::strerror(errno));
    }
    labels_ << label_line << '\n';
    labels_.flush();
    if (!labels_) throw BadInput(path, "write failed (disk full?)");
  }
  const std::string name = frame_file_name(frame.number);
  if (has_colour) {
    std::error_code ec;
    fs::create_directories(d / "rgb", ec);
    if (ec) throw BadInput((d / "rgb").string(), "cannot create folder: " + ec.message());
    // Colour before depth: a colour frame without its depth frame is ignored by readers.
    write_file_atomically(d / "rgb" / name, colour_png);
  }
  write_file_atomically(d / "depth" / name, depth_png);
  colour_ = has_colour;
  last_frame_ = frame.number;
  ++frames_written_;
}

}  // namespace orient
