#pragma once
// A byte stream between the stack and a device: a serial port (libserial), a pseudo-terminal
// (tests, the simulator's real-time mode), a file (replay) or memory (the simulator's lock-step
// mode). Reads and writes return status values; they never throw once the stream is open.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace sleipnir::drivers {

enum class StreamStatus {
  kOk,       // bytes were transferred
  kTimeout,  // nothing arrived within the timeout
  kEnd,      // the stream is exhausted (file replayed to its end, peer closed)
  kError,    // the device failed; see ByteStream::last_error()
};

struct StreamResult {
  std::size_t bytes = 0;
  StreamStatus status = StreamStatus::kOk;
};

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  /// Reads up to out.size() bytes, waiting at most timeout_s for the first one.
  virtual StreamResult read(std::span<std::uint8_t> out, double timeout_s) = 0;
  /// Writes all of `bytes` (commands to the receiver).
  virtual StreamResult write(std::span<const std::uint8_t> bytes) = 0;
  /// What the stream is, for messages ("/dev/ttyUSB0", "navcom.log", "memory").
  virtual std::string name() const = 0;
  virtual std::string last_error() const { return {}; }
};

/// Lock-step simulation: the emulated receiver pushes bytes, the driver reads them; what the
/// driver writes is kept for the emulator to take. Safe to use from two threads.
class MemoryStream final : public ByteStream {
 public:
  explicit MemoryStream(std::string name = "memory") : name_(std::move(name)) {}
  /// Bytes from the device side (the emulated receiver).
  void push(std::span<const std::uint8_t> bytes);
  void push(const std::string& bytes);
  /// Marks the device side closed: reads return kEnd once the buffer is drained.
  void close();
  /// Takes everything the host has written so far.
  std::vector<std::uint8_t> take_written();
  std::size_t available() const;

  /// Never waits: in lock-step the emulator has already pushed this step's bytes.
  StreamResult read(std::span<std::uint8_t> out, double timeout_s) override;
  StreamResult write(std::span<const std::uint8_t> bytes) override;
  std::string name() const override { return name_; }

 private:
  mutable std::mutex mutex_;
  std::deque<std::uint8_t> incoming_;
  std::vector<std::uint8_t> written_;
  bool closed_ = false;
  std::string name_;
};

/// Replay of recorded bytes (a file's contents, or a gpsd capture with its comments removed).
/// Reads hand out up to `chunk_bytes` at a time and kEnd at the end; writes are discarded.
class ReplayStream final : public ByteStream {
 public:
  ReplayStream(std::vector<std::uint8_t> bytes, std::string name, std::size_t chunk_bytes = 4096)
      : bytes_(std::move(bytes)), name_(std::move(name)), chunk_(chunk_bytes == 0 ? 1 : chunk_bytes) {}
  /// The raw bytes of a file; throws core::InputError naming the file when it cannot be read.
  static ReplayStream from_file(const std::string& path, std::size_t chunk_bytes = 4096);

  StreamResult read(std::span<std::uint8_t> out, double timeout_s) override;
  StreamResult write(std::span<const std::uint8_t> bytes) override { return {bytes.size(), StreamStatus::kOk}; }
  std::string name() const override { return name_; }
  std::size_t position() const { return pos_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::string name_;
  std::size_t chunk_;
  std::size_t pos_ = 0;
};

/// Reads a whole file; throws core::InputError ("path: cannot open ...") when it cannot.
std::vector<std::uint8_t> read_file_bytes(const std::string& path);

}  // namespace sleipnir::drivers
