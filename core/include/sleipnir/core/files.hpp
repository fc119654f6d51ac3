#pragma once
// What the commands read and write: whole files, checked. A write that fails or comes up short is
// a core::IoError naming the path (exit status 1), never a silent success; an input that is not
// a readable file (missing, a directory) is a core::InputError naming it (exit status 2).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>

#include "sleipnir/core/error.hpp"

namespace sleipnir::core {

/// Writes `text` to `path` (replacing it); throws core::IoError naming the file when any byte of
/// it could not be written (a full disk, a missing folder, permissions).
void write_text(const std::filesystem::path& path, const std::string& text);
void write_bytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

/// Streams a file too large to build in memory first: `write` is given a buffered stream on
/// `path` (replacing it); when any byte of it could not be written, core::IoError names the file.
void write_stream(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// Writes `text` to PATH.tmp-PID, syncs it and renames it over `path` (and syncs the folder): a
/// reader (or a run killed at any moment, or a power cut) sees the old file or the whole new one,
/// never a part. Throws core::IoError naming the file when it cannot.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

/// Refuses `path` as an input file: core::InputError "PATH: no such file" or "PATH: is a
/// directory, not a file".
void require_input_file(const std::filesystem::path& path);

/// The whole of a file (require_input_file first; a read error is a core::IoError). When
/// `max_bytes` > 0, a larger file is refused before it is read: "PATH: is N bytes, more than
/// " + `limit_text` (which names the limit, e.g. "limits.max_config_bytes = 4194304 bytes").
std::string read_text_file(const std::filesystem::path& path, std::uint64_t max_bytes = 0,
                           const std::string& limit_text = "");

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
