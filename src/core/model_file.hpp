#pragma once
// Internal: the checked text file every orient model is stored in, and the bridge to libsvm's
// model text. libsvm stays in src/.
//
//   <magic>                      e.g. orient-detector
//   version N
//   key values...                header lines, read back in the same order
//   payload_bytes N              then, per section:
//   payload_fnv1a64 H            size and FNV-1a 64 checksum of the bytes that follow
//   <section name>               e.g. libsvm
//   N bytes
//
// Loading names the file and what is wrong: wrong magic or version, a malformed header line,
// a truncated or corrupt (checksum) section, trailing data.

#include <svm.h>

#include <locale>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "orient/error.hpp"

namespace orient::detail {

/// Shortest text that reads back to exactly `v` (locale-independent).
std::string exact_text(double v);
/// `v` rounded to the 8 significant digits libsvm's model files store ("%.8g").
double round_to_svm_precision(double v);

class ModelFileWriter {
 public:
  ModelFileWriter(const std::string& magic, int version);
  /// One header line "key v1 v2 ..."; doubles are written exactly.
  template <typename... T>
  ModelFileWriter& header(const std::string& key, const T&... values) {
    std::ostringstream line;
    line.imbue(std::locale::classic());
    line << key;
    ((line << ' ' << text(values)), ...);
    text_ += line.str() + '\n';
    return *this;
  }
  ModelFileWriter& section(const std::string& name, std::string_view bytes);
  /// Throws BadInput(path, reason) when the file cannot be written.
  void save(const std::string& path) const;

 private:
  static std::string text(double v) { return exact_text(v); }
  static std::string text(int v) { return std::to_string(v); }
  static std::string text(std::size_t v) { return std::to_string(v); }
  static std::string text(const std::string& v) { return v; }
  static std::string text(const char* v) { return v; }
  std::string text_;
};

class ModelFileReader {
 public:
  /// Reads `path` and checks its magic line and version. `what` names the kind of file in the
  /// message for a wrong magic ("an orient detector model").
  ModelFileReader(const std::string& path, const std::string& magic, const std::string& what,
                  int version);

  /// The next header line, which must be "key" followed by exactly sizeof...(T) values.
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
  /// Reads the next header line like values() when its key is `key` and returns true; returns
  /// false, reading nothing, when it is another line (a key that older files lack).
  template <typename... T>
  bool optional_values(const char* key, T&... out) {
    if (next_key() != key) return false;
    values(key, out...);
    return true;
  }
  /// The next section, which must be called `name`; its size and checksum are checked.
  std::string_view section(const std::string& name);
  /// Throws unless the whole file has been read.
  void finish() const;

  const std::string& path() const { return path_; }
  /// BadInput for this file.
  [[noreturn]] void fail(const std::string& reason) const;

 private:
  std::string line();
  std::string_view next_key() const;

  std::string path_;
  std::string content_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
};

struct SvmModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};
using SvmModelPtr = std::unique_ptr<svm_model, SvmModelDeleter>;

/// libsvm's model text (what svm_save_model writes). Throws BadInput(for_path, ...) on failure.
std::string svm_model_text(const svm_model& model, const std::string& for_path);
/// A model from libsvm's model text. Throws BadInput(for_path, ...) when libsvm cannot read it.
SvmModelPtr svm_model_from_text(std::string_view text, const std::string& for_path);
/// svm_train with the parameters checked (InvalidParams naming libsvm's complaint) and libsvm's
/// console output silenced. `problem` must outlive the model (libsvm's SVs point into it) unless
/// the model is first serialised.
SvmModelPtr svm_train_checked(const svm_problem& problem, const svm_parameter& param);

}  // namespace orient::detail
