// Only in ThreadSanitizer builds (tests/CMakeLists.txt adds this file to every test program when
// SLEIPNIR_SANITIZE has "thread"): OpenCV's parallel_for_ runs on plain std::threads instead of the
// TBB that Debian's OpenCV is built with. That TBB is not instrumented, so TSan cannot see the
// synchronisation inside it and reports every hand-over of a loop body between the caller and a
// TBB worker as a race. On std::thread (pthread_create and pthread_join, which TSan intercepts) it
// sees the same loop bodies with their real happens-before edges, so a race it reports is one
// between the bodies themselves: the races this build is for. OpenCV's own parallel loops
// (StereoBM, SGBM, filters) go through the same backend.

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include <opencv2/core/parallel/parallel_backend.hpp>

namespace {

thread_local int t_thread_index = 0;

class StdThreadParallelFor final : public cv::parallel::ParallelForAPI {
 public:
  void parallel_for(int tasks, FN_parallel_for_body_cb_t body, void* data) override {
    std::atomic<int> next{0};
    const auto work = [&](int index) {
      t_thread_index = index;
      for (int i = next.fetch_add(1); i < tasks; i = next.fetch_add(1)) body(i, i + 1, data);
      t_thread_index = 0;
    };
    std::vector<std::thread> helpers;
    for (int k = 1; k < std::min(threads_.load(), tasks); ++k) helpers.emplace_back(work, k);
    work(0);
    for (auto& h : helpers) h.join();
  }
  int getThreadNum() const override { return t_thread_index; }
  int getNumThreads() const override { return threads_; }
  int setNumThreads(int n) override { return threads_.exchange(n > 0 ? n : default_threads()); }
  const char* getName() const override { return "std::thread (sleipnir's ThreadSanitizer tests)"; }

 private:
  static int default_threads() { return int(std::max(2u, std::thread::hardware_concurrency())); }
  std::atomic<int> threads_{default_threads()};
};

const bool installed = [] {
  cv::parallel::setParallelForBackend(std::make_shared<StdThreadParallelFor>());
  return true;
}();

}  // namespace
