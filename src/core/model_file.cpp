#include "model_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

namespace orient::detail {
namespace {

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

std::string read_all(const std::string& path, const std::string& for_path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(for_path, "cannot open for reading");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw BadInput(for_path, "read error");
  return s;
}

// svm_save_model/svm_load_model only take file names, so the text passes through a private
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

bool parse_number(const std::string& t, double& v) {
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(v);
}

bool parse_integer(const std::string& t, long long& v, long long lo, long long hi) {
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && end == t.data() + t.size() && v >= lo && v <= hi;
}

// libsvm's svm_load_model trusts its input: a count read before nr_class allocates with an
// uninitialised size, a repeated line leaks, and a short or malformed SV line makes it read
// through a null pointer or past its buffer (found by fuzz/detector_model.cpp). So the text is
// first checked against the layout svm_save_model writes: one header key per line, each once,
// the counts that follow from nr_class, then exactly total_sv lines of nr_class - 1 coefficients
// and index:value pairs with increasing indices. Every number must be finite.
void check_svm_text(std::string_view text, const std::string& for_path) {
  std::istringstream in{std::string(text)};
  int n = 0;
  const auto fail = [&](const std::string& what) {
    throw BadInput(for_path, "libsvm payload line " + std::to_string(n) + ": " + what);
  };
  std::vector<std::string> seen;
  std::string svm_type, line;
  long long nr_class = 0, total_sv = -1, nr_sv_sum = -1, k = 0;
  double d = 0.0;
  while (true) {
    ++n;
    if (!std::getline(in, line)) fail("the header ends before the line 'SV'");
    std::istringstream ls(line);
    std::string key;
    std::vector<std::string> args;
    ls >> key;
    for (std::string t; ls >> t;) args.push_back(t);
    if (key == "SV" && args.empty()) break;
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail("'" + key + "' given twice");
    seen.push_back(key);
    const auto values = [&](long long count) {
      if (static_cast<long long>(args.size()) != count)
        fail("'" + key + "' needs " + std::to_string(count) + " value(s)");
    };
    const auto pairs = nr_class * (nr_class - 1) / 2;
    const bool per_class =
        key == "rho" || key == "probA" || key == "probB" || key == "label" || key == "nr_sv";
    if (per_class && nr_class == 0) fail("'" + key + "' before nr_class");
    if (key == "svm_type" || key == "kernel_type") {
      values(1);
      static const char* const kKnown[] = {"c_svc",   "nu_svc",     "one_class",  "epsilon_svr",
                                           "nu_svr",  "linear",     "polynomial", "rbf",
                                           "sigmoid", "precomputed"};
      if (std::find_if(std::begin(kKnown), std::end(kKnown),
                       [&](const char* v) { return args[0] == v; }) == std::end(kKnown))
        fail("unknown " + key + " '" + args[0] + "'");
      if (key == "svm_type") svm_type = args[0];
    } else if (key == "degree" || key == "gamma" || key == "coef0") {
      values(1);
      if (!parse_number(args[0], d)) fail(key + " is not a finite number");
    } else if (key == "nr_class" || key == "total_sv") {
      values(1);
      long long& v = key == "nr_class" ? nr_class : total_sv;
      if (!parse_integer(args[0], v, key == "nr_class" ? 2 : 0,
                         key == "nr_class" ? 1000 : 100000000))
        fail(key + " '" + args[0] + "' is out of range");
    } else if (key == "rho" || key == "probA" || key == "probB") {
      values(pairs);
      for (const std::string& a : args)
        if (!parse_number(a, d)) fail(key + ": '" + a + "' is not a finite number");
    } else if (key == "label" || key == "nr_sv") {
      values(nr_class);
      long long sum = 0;
      for (const std::string& a : args) {
        if (!parse_integer(a, k, key == "label" ? -2147483647 : 0, 2147483647))
          fail(key + ": '" + a + "' is not an integer in range");
        sum += k;
      }
      if (key == "nr_sv") nr_sv_sum = sum;
    } else {
      fail("unexpected '" + line + "' (libsvm model header key expected)");
    }
  }
  const auto given = [&](const char* key) {
    return std::find(seen.begin(), seen.end(), key) != seen.end();
  };
  for (const char* key : {"svm_type", "kernel_type", "nr_class", "total_sv", "rho"})
    if (!given(key)) fail(std::string("the header has no ") + key);
  const bool classifier = svm_type == "c_svc" || svm_type == "nu_svc";
  if (classifier && (!given("label") || !given("nr_sv")))
    fail("a classifier's header needs label and nr_sv");
  if (!classifier && nr_class != 2) fail("nr_class must be 2 for " + svm_type);
  if (nr_sv_sum >= 0 && nr_sv_sum != total_sv) fail("nr_sv does not add up to total_sv");
  for (long long i = 0; i < total_sv; ++i) {
    ++n;
    if (!std::getline(in, line))
      fail("expected " + std::to_string(total_sv) + " support vectors, found " + std::to_string(i));
    std::istringstream ls(line);
    std::string t;
    for (long long c = 0; c + 1 < nr_class; ++c)
      if (!(ls >> t) || !parse_number(t, d))
        fail("expected " + std::to_string(nr_class - 1) + " finite coefficient(s)");
    long long last = -1;
    while (ls >> t) {
      const std::size_t colon = t.find(':');
      if (colon == std::string::npos || !parse_integer(t.substr(0, colon), k, 0, 2147483646) ||
          k <= last || !parse_number(t.substr(colon + 1), d))
        fail("expected index:value with increasing indices >= 0, got '" + t + "'");
      last = k;
    }
  }
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") != std::string::npos) fail("data after the last SV");
  }
}

}  // namespace

std::string exact_text(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

double round_to_svm_precision(double v) {
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 8).ptr;
  double out = 0.0;
  std::from_chars(buf, end, out);
  return out;
}

ModelFileWriter::ModelFileWriter(const std::string& magic, int version)
    : text_(magic + "\nversion " + std::to_string(version) + "\n") {}

ModelFileWriter& ModelFileWriter::section(const std::string& name, std::string_view bytes) {
  text_ += "payload_bytes " + std::to_string(bytes.size()) + "\npayload_fnv1a64 " +
           hex64(fnv1a64(bytes)) + "\n" + name + "\n";
  text_.append(bytes);
  return *this;
}

void ModelFileWriter::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw BadInput(path, "cannot open for writing");
  out << text_;
  out.flush();
  if (!out) throw BadInput(path, "write error");
}

ModelFileReader::ModelFileReader(const std::string& path, const std::string& magic,
                                 const std::string& what, int version)
    : path_(path), content_(read_all(path, path)) {
  if (content_.compare(0, magic.size() + 1, magic + "\n") != 0)
    fail("not " + what + " (first line must be '" + magic + "')");
  line();
  int v = 0;
  values("version", v);
  if (v != version)
    fail("unsupported model format version " + std::to_string(v) + " (this build reads version " +
         std::to_string(version) + ")");
}

std::string ModelFileReader::line() {
  const std::size_t end = content_.find('\n', pos_);
  if (end == std::string::npos)
    fail("truncated: header line " + std::to_string(line_no_ + 1) + " is incomplete");
  std::string s = content_.substr(pos_, end - pos_);
  pos_ = end + 1;
  ++line_no_;
  return s;
}

std::string_view ModelFileReader::next_key() const {
  const std::string_view rest = std::string_view(content_).substr(pos_);
  return rest.substr(0, rest.find_first_of(" \n"));
}

std::string_view ModelFileReader::section(const std::string& name) {
  std::size_t bytes = 0;
  std::string hash;
  values("payload_bytes", bytes);
  values("payload_fnv1a64", hash);
  if (line() != name) fail("expected the line '" + name + "' before its payload");
  const std::string_view rest = std::string_view(content_).substr(pos_);
  if (rest.size() < bytes)
    fail("truncated: the " + name + " payload has " + std::to_string(rest.size()) + " of " +
         std::to_string(bytes) + " bytes");
  const std::string_view payload = rest.substr(0, bytes);
  if (hex64(fnv1a64(payload)) != hash) fail("payload checksum mismatch (corrupt file)");
  pos_ += bytes;
  return payload;
}

void ModelFileReader::finish() const {
  if (pos_ != content_.size())
    fail("trailing data: " + std::to_string(content_.size() - pos_) +
         " bytes after the last payload");
}

void ModelFileReader::fail(const std::string& reason) const { throw BadInput(path_, reason); }

std::string svm_model_text(const svm_model& model, const std::string& for_path) {
  const TempFile tmp(for_path);
  if (svm_save_model(tmp.path().c_str(), &model) != 0)
    throw BadInput(for_path, "libsvm could not write its model to " + tmp.path());
  return read_all(tmp.path(), for_path);
}

SvmModelPtr svm_model_from_text(std::string_view text, const std::string& for_path) {
  check_svm_text(text, for_path);
  const TempFile tmp(for_path);
  {
    std::ofstream out(tmp.path(), std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) throw BadInput(for_path, "cannot write the payload to " + tmp.path());
  }
  SvmModelPtr m(svm_load_model(tmp.path().c_str()));
  if (!m) throw BadInput(for_path, "libsvm cannot read the payload");
  return m;
}

SvmModelPtr svm_train_checked(const svm_problem& problem, const svm_parameter& param) {
  if (const char* err = svm_check_parameter(&problem, &param))
    throw InvalidParams(std::string("libsvm rejects the training parameters: ") + err);
  svm_set_print_string_function([](const char*) {});
  SvmModelPtr m(svm_train(&problem, &param));
  if (!m) throw InvalidParams("libsvm returned no model");
  return m;
}

}  // namespace orient::detail
