#pragma once
// SLEIPNIR_CHECK(condition) << "what": a broken invariant, a bug in the code and not the user's
// input, aborts with the file, line and message (Ceres's CHECK, glog's). Bad input is a
// core::InputError at the boundary; a numerical failure is a returned status. The check runs in
// every build, Release included: a vehicle must not drive on after one.

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace sleipnir::core::detail {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition) {
    stream_ << file << ":" << line << ": check failed: " << condition << ": ";
  }
  ~CheckFailure() {  // ends the program
    std::fprintf(stderr, "%s\n", stream_.str().c_str());
    std::fflush(stderr);
    std::abort();
  }
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

// Lets `SLEIPNIR_CHECK(c) << ...` be a void expression on both branches of the ternary.
struct Voidify {
  void operator&(std::ostream&) {}
};

}  // namespace sleipnir::core::detail

#define SLEIPNIR_CHECK(condition)                  \
  (condition) ? (void)0                            \
              : ::sleipnir::core::detail::Voidify() & \
                    ::sleipnir::core::detail::CheckFailure(__FILE__, __LINE__, #condition).stream()
