#include "sleipnir/drivers/pseudo_terminal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sleipnir::drivers {

PseudoTerminal::PseudoTerminal() {
  termios raw{};
  cfmakeraw(&raw);
  char name[256] = {};
  if (::openpty(&master_fd_, &slave_fd_, name, &raw, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty failed: ") + std::strerror(errno));
  }
  slave_path_ = name;
  ::tcsetattr(master_fd_, TCSANOW, &raw);
}

PseudoTerminal::~PseudoTerminal() {
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
}

StreamResult PseudoTerminal::read(std::span<std::uint8_t> out, double timeout_s) {
  pollfd p{master_fd_, POLLIN, 0};
  const int ms = timeout_s <= 0.0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
  const int r = ::poll(&p, 1, ms);
  if (r == 0) return {0, StreamStatus::kTimeout};
  if (r < 0) {
    last_error_ = std::strerror(errno);
    return {0, StreamStatus::kError};
  }
  const ssize_t n = ::read(master_fd_, out.data(), out.size());
  if (n > 0) return {static_cast<std::size_t>(n), StreamStatus::kOk};
  if (n == 0 || errno == EIO) return {0, StreamStatus::kEnd};
  last_error_ = std::strerror(errno);
  return {0, StreamStatus::kError};
}

StreamResult PseudoTerminal::try_write(std::span<const std::uint8_t> bytes) {
  const int flags = ::fcntl(master_fd_, F_GETFL);
  ::fcntl(master_fd_, F_SETFL, flags | O_NONBLOCK);
  std::size_t done = 0;
  StreamResult result{0, StreamStatus::kOk};
  while (done < bytes.size()) {
    const ssize_t n = ::write(master_fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      if (n < 0 && errno != EAGAIN) {
        last_error_ = std::strerror(errno);
        result.status = StreamStatus::kError;
      }
      break;
    }
  }
  ::fcntl(master_fd_, F_SETFL, flags);
  result.bytes = done;
  return result;
}

StreamResult PseudoTerminal::write(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(master_fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd p{master_fd_, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      last_error_ = std::strerror(errno);
      return {done, StreamStatus::kError};
    }
    done += static_cast<std::size_t>(n);
  }
  return {done, StreamStatus::kOk};
}

}  // namespace sleipnir::drivers
