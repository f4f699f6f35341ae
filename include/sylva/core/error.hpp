#pragma once
// One error type for everything a user can cause (bad file, bad field, bad config).
// The CLI prints it as `sylva: error: <what> (<context>)` and exits 1.
#include <stdexcept>
#include <string>

namespace sylva {

class Error : public std::runtime_error {
 public:
  // `context` names where: a file path, a topic, a config key, "file: field".
  explicit Error(const std::string& what, std::string context = {})
      : std::runtime_error(what), context_(std::move(context)) {}

  const std::string& context() const { return context_; }

  // The one-line message the CLI prints after "sylva: error: ".
  std::string message() const {
    return context_.empty() ? std::string(what()) : std::string(what()) + " (" + context_ + ")";
  }

 private:
  std::string context_;
};

}  // namespace sylva
