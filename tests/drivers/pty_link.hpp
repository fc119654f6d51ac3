#pragma once
// Pseudo-terminals for the serial-line tests.
//   PtyPort: one pty; the device end (a path, for the code under test) and the master end
//            (an fd, for the test to play the peer).
//   PtyLink: two ptys whose master ends a relay thread joins, a null-modem cable between two
//            device paths, so two programs that each open a serial device can talk.
// Each device end is held open in raw mode by the test, so the line discipline neither echoes
// nor translates CR before the programs configure their ports.

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace sleipnir::testing {

class PtyPort {
 public:
  PtyPort() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) throw std::runtime_error("posix_openpt failed");
    device_ = ::ptsname(master_);
    hold_ = ::open(device_.c_str(), O_RDWR | O_NOCTTY);
    if (hold_ < 0) throw std::runtime_error("cannot open " + device_);
    termios t{};
    ::tcgetattr(hold_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(hold_, TCSANOW, &t);
  }
  ~PtyPort() {
    ::close(hold_);
    ::close(master_);
  }
  PtyPort(const PtyPort&) = delete;
  PtyPort& operator=(const PtyPort&) = delete;

  const std::string& device() const { return device_; }
  int master() const { return master_; }

  void write(const std::string& s) const {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(master_, s.data() + done, s.size() - done);
      if (n <= 0) throw std::runtime_error("pty write failed");
      done += std::size_t(n);
    }
  }
  /// Reads one CR-terminated line (without the CR) from the device end's output, or "" after
  /// timeout_ms.
  std::string read_line(int timeout_ms) const {
    std::string line;
    char c = 0;
    while (true) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return line;
      if (::read(master_, &c, 1) != 1) return line;
      if (c == '\r') return line;
      line += c;
    }
  }

 private:
  int master_ = -1;
  int hold_ = -1;
  std::string device_;
};

class PtyLink {
 public:
  PtyLink() : relay_([this] { run(); }) {}
  ~PtyLink() {
    stop_ = true;
    relay_.join();
  }
  const std::string& end_a() const { return a_.device(); }
  const std::string& end_b() const { return b_.device(); }

 private:
  void run() {
    char buf[4096];
    while (!stop_) {
      pollfd p[2] = {{a_.master(), POLLIN, 0}, {b_.master(), POLLIN, 0}};
      if (::poll(p, 2, 5) <= 0) continue;
      for (int i = 0; i < 2; ++i) {
        if (!(p[i].revents & POLLIN)) continue;
        const ssize_t n = ::read(p[i].fd, buf, sizeof buf);
        if (n > 0) {
          const int to = i == 0 ? b_.master() : a_.master();
          ssize_t done = 0;
          while (done < n) {
            const ssize_t w = ::write(to, buf + done, std::size_t(n - done));
            if (w <= 0) break;
            done += w;
          }
        }
      }
    }
  }
  PtyPort a_, b_;
  std::atomic<bool> stop_{false};
  std::thread relay_;
};

}  // namespace sleipnir::testing
