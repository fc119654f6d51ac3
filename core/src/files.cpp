#include "sleipnir/core/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

namespace sleipnir::core {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::strerror(e); }

// Every byte, or an IoError naming the path.
void write_all(int fd, const fs::path& path, const void* data, std::size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int e = w < 0 ? errno : ENOSPC;
      ::close(fd);
      throw IoError(path.string(), "cannot write: " + errno_text(e));
    }
    p += w;
    n -= std::size_t(w);
  }
}

int open_for_writing(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(path.string(), "cannot create: " + errno_text(errno));
  return fd;
}

void close_checked(int fd, const fs::path& path) {
  if (::close(fd) != 0) throw IoError(path.string(), "cannot write: " + errno_text(errno));
}

void write_file(const fs::path& path, const void* data, std::size_t n) {
  const int fd = open_for_writing(path);
  write_all(fd, path, data, n);
  close_checked(fd, path);
}

}  // namespace

void write_text(const fs::path& path, const std::string& text) { write_file(path, text.data(), text.size()); }

void write_bytes(const fs::path& path, std::span<const std::uint8_t> bytes) {
  write_file(path, bytes.data(), bytes.size());
}

void write_stream(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  constexpr std::size_t kBuffer = 1 << 20;
  const auto buffer = std::make_unique<char[]>(kBuffer);
  std::ofstream out;
  out.rdbuf()->pubsetbuf(buffer.get(), kBuffer);  // before open, as libstdc++ requires
  errno = 0;
  out.open(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path.string(), "cannot create: " + errno_text(errno != 0 ? errno : EIO));
  write(out);
  out.flush();
  // The stream keeps the errno of the write that failed (ENOSPC on a full disk).
  if (!out) throw IoError(path.string(), "cannot write: " + errno_text(errno != 0 ? errno : EIO));
  out.close();
  if (!out) throw IoError(path.string(), "cannot write: " + errno_text(errno != 0 ? errno : EIO));
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = fs::path(path.string() + ".tmp-" + std::to_string(::getpid()));
  const int fd = open_for_writing(tmp);
  try {
    write_all(fd, tmp, text.data(), text.size());  // closes fd when it throws
    if (::fsync(fd) != 0) {
      const int e = errno;
      ::close(fd);
      throw IoError(tmp.string(), "cannot sync: " + errno_text(e));
    }
    close_checked(fd, tmp);
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw IoError(path.string(), "cannot replace: " + errno_text(errno));
  } catch (const IoError&) {
    ::unlink(tmp.c_str());  // no half-written file left beside it
    throw;
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    ::fsync(dfd);  // the rename itself, on the disk
    ::close(dfd);
  }
}

void require_input_file(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(path.string(), "", errno == ENOENT ? "no such file" : "cannot open: " + errno_text(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path.string(), "", "is a directory, not a file");
}

std::string read_text_file(const fs::path& path, std::uint64_t max_bytes, const std::string& limit_text) {
  require_input_file(path);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path.string(), "", "cannot open: " + errno_text(errno));
  struct stat st {};
  if (max_bytes > 0 && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && std::uint64_t(st.st_size) > max_bytes) {
    ::close(fd);
    throw InputError(path.string(), "", "is " + std::to_string(st.st_size) + " bytes, more than " + limit_text);
  }
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      const int e = errno;
      ::close(fd);
      throw IoError(path.string(), "cannot read: " + errno_text(e));
    }
    if (r == 0) break;
    text.append(buf, std::size_t(r));
    if (max_bytes > 0 && text.size() > max_bytes) {  // a pipe or a device: no size to ask beforehand
      ::close(fd);
      throw InputError(path.string(), "", "holds more bytes than " + limit_text);
    }
  }
  ::close(fd);
  return text;
}

}  // namespace sleipnir::core
