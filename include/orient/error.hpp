#pragma once
// The exceptions orient throws. "Nobody in this frame" is never an error: it is an empty result.

#include <stdexcept>
#include <string>

namespace orient {

/// Base of every exception orient throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A Params struct failed validation; the message names the field and the bad value.
class InvalidParams : public Error {
 public:
  using Error::Error;
};

/// An input file or value is missing, corrupt or of the wrong kind.
/// what() reads "<file>: <reason>"; file() and reason() give the two parts.
class BadInput : public Error {
 public:
  BadInput(std::string file, std::string reason);
  const std::string& file() const noexcept { return file_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  std::string reason_;
};

}  // namespace orient
