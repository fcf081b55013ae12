#pragma once
// The one exception type of baton's setup code. Per-cycle code never throws; it returns statuses.

#include <stdexcept>
#include <string>

namespace baton {

/// A setup-time error: malformed input file, invalid parameter, inconsistent specification.
/// what() is "baton: " + message(); the message names what is at fault (file, field, joint,
/// constraint).
class Error : public std::runtime_error {
 public:
  /// An error whose what() is "baton: " + `message`.
  explicit Error(const std::string& message)
      : std::runtime_error("baton: " + message), message_(message) {}
  /// The message without the "baton: " prefix (for wrapping into a more specific message).
  const std::string& message() const noexcept { return message_; }

 private:
  std::string message_;
};

}  // namespace baton
