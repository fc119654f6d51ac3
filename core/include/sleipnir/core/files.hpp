#pragma once
// What the commands and reports write: whole files (in place, or atomically for files that
// others read while they are written), and CSV text fields.

#include <filesystem>
#include <fstream>
#include <string>

#include "sleipnir/core/error.hpp"

namespace sleipnir::core {

/// Writes `text` to `path` (replacing it); throws core::InputError naming the file when it cannot.
inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string(), "", "cannot write file");
  out << text;
  out.flush();
  if (!out) throw InputError(path.string(), "", "writing the file failed");
}

/// Writes `text` to PATH.tmp-PID, flushes it to disk and renames it to `path`: a reader (or a run
/// killed at any moment) sees the old file or the whole new one, never a part. Throws
/// core::InputError naming the file when it cannot.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

/// A CSV field's text with its double quotes doubled (RFC 4180); the caller adds the outer quotes.
inline std::string csv_quoted(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out;
}

}  // namespace sleipnir::core
