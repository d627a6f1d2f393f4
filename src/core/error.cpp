#include "orient/error.hpp"

#include <utility>

namespace orient {

BadInput::BadInput(std::string file, std::string reason)
    : Error(file.empty() ? reason : file + ": " + reason),
      file_(std::move(file)),
      reason_(std::move(reason)) {}

}  // namespace orient
