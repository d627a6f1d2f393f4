#include "model_file.hpp"

#include <unistd.h>

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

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
