#include "sleipnir/drivers/byte_stream.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::drivers {

void MemoryStream::push(std::span<const std::uint8_t> bytes) {
  std::lock_guard lock(mutex_);
  incoming_.insert(incoming_.end(), bytes.begin(), bytes.end());
}

void MemoryStream::push(const std::string& bytes) {
  push(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

void MemoryStream::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
}

std::vector<std::uint8_t> MemoryStream::take_written() {
  std::lock_guard lock(mutex_);
  std::vector<std::uint8_t> out;
  out.swap(written_);
  return out;
}

std::size_t MemoryStream::available() const {
  std::lock_guard lock(mutex_);
  return incoming_.size();
}

StreamResult MemoryStream::read(std::span<std::uint8_t> out, double) {
  std::lock_guard lock(mutex_);
  if (incoming_.empty()) return {0, closed_ ? StreamStatus::kEnd : StreamStatus::kTimeout};
  const std::size_t n = std::min(out.size(), incoming_.size());
  std::copy_n(incoming_.begin(), n, out.begin());
  incoming_.erase(incoming_.begin(), incoming_.begin() + static_cast<std::ptrdiff_t>(n));
  return {n, StreamStatus::kOk};
}

StreamResult MemoryStream::write(std::span<const std::uint8_t> bytes) {
  std::lock_guard lock(mutex_);
  written_.insert(written_.end(), bytes.begin(), bytes.end());
  return {bytes.size(), StreamStatus::kOk};
}

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  const std::string text = core::read_text_file(path);  // a missing file or a directory is named
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

ReplayStream ReplayStream::from_file(const std::string& path, std::size_t chunk_bytes) {
  return ReplayStream(read_file_bytes(path), path, chunk_bytes);
}

StreamResult ReplayStream::read(std::span<std::uint8_t> out, double) {
  if (pos_ >= bytes_.size()) return {0, StreamStatus::kEnd};
  const std::size_t n = std::min({out.size(), chunk_, bytes_.size() - pos_});
  std::copy_n(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_), n, out.begin());
  pos_ += n;
  return {n, StreamStatus::kOk};
}

}  // namespace sleipnir::drivers
