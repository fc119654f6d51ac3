#pragma once
// Bad input is refused at the boundary with a message naming the source, the position and what
// was expected (InputError). Hot loops return status values instead of throwing.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace sleipnir::core {

/// A user's bad input: a file, a line, a sentence, a frame or a configuration value.
/// what() reads "source:position: reason", e.g. "route.rddf:7: latitude 91.2 out of range [-90, 90]".
class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::string position, std::string reason)
      : std::runtime_error(format(source, position, reason)),
        source_(std::move(source)), position_(std::move(position)), reason_(std::move(reason)) {}

  /// Convenience for line-oriented files.
  static InputError at_line(const std::string& source, std::size_t line, const std::string& reason) {
    return InputError(source, std::to_string(line), reason);
  }

  const std::string& source() const { return source_; }
  const std::string& position() const { return position_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& s, const std::string& p, const std::string& r) {
    return p.empty() ? s + ": " + r : s + ":" + p + ": " + r;
  }
  std::string source_, position_, reason_;
};

}  // namespace sleipnir::core
