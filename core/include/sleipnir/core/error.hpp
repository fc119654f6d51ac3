#pragma once
// Bad input is refused at the boundary with a message naming the source, the position and what
// was expected (InputError, exit status 2). A file the program cannot read or write for a reason
// that is not its content (a full disk, a missing folder, permissions) is an IoError (exit
// status 1). Hot loops return status values instead of throwing.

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

/// An input or output the system failed (a full disk, a short write, permissions, a read error):
/// what() reads "path: reason", e.g. "/dev/full: cannot write: No space left on device".
class IoError : public std::runtime_error {
 public:
  IoError(std::string path, std::string reason)
      : std::runtime_error(path + ": " + reason), path_(std::move(path)), reason_(std::move(reason)) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_, reason_;
};

}  // namespace sleipnir::core
