#include "frame_pool.hpp"

#include <cstddef>
#include <mutex>
#include <vector>

namespace sleipnir::sim::detail {

namespace {

// OpenCV's standard allocator (contiguous, steps from the element size), with freed buffers kept
// for reuse: up to kMaxFree of them and kMaxFreeBytes in all, the oldest freed first.
class RecyclingAllocator final : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, std::size_t* step, cv::AccessFlag,
                         cv::UMatUsageFlags) const override {
    std::size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {
      if (step) {
        if (data0 && step[i] != cv::Mat::AUTO_STEP) {
          CV_Assert(total <= step[i]);
          total = step[i];
        } else {
          step[i] = total;
        }
      }
      total *= std::size_t(sizes[i]);
    }
    auto* u = new cv::UMatData(this);
    u->size = total;
    if (data0) {
      u->data = u->origdata = static_cast<uchar*>(data0);
      u->flags |= cv::UMatData::USER_ALLOCATED;
      return u;
    }
    uchar* data = take(total);
    u->data = u->origdata = data ? data : static_cast<uchar*>(cv::fastMalloc(total));
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override { return u != nullptr; }

  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) give(u->origdata, u->size);
    u->origdata = nullptr;
    delete u;
  }

 private:
  static constexpr std::size_t kMaxFree = 32;
  static constexpr std::size_t kMaxFreeBytes = std::size_t(96) << 20;

  struct Block {
    uchar* data;
    std::size_t bytes;
  };

  uchar* take(std::size_t bytes) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = free_.size(); i-- > 0;) {  // the most recently freed: likeliest in cache
      if (free_[i].bytes == bytes) {
        uchar* data = free_[i].data;
        free_bytes_ -= bytes;
        free_.erase(free_.begin() + std::ptrdiff_t(i));
        return data;
      }
    }
    return nullptr;
  }

  void give(uchar* data, std::size_t bytes) const {
    std::vector<uchar*> release;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      free_.push_back({data, bytes});
      free_bytes_ += bytes;
      while (free_.size() > kMaxFree || free_bytes_ > kMaxFreeBytes) {
        release.push_back(free_.front().data);
        free_bytes_ -= free_.front().bytes;
        free_.erase(free_.begin());
      }
    }
    for (uchar* p : release) cv::fastFree(p);
  }

  mutable std::mutex mutex_;
  mutable std::vector<Block> free_;
  mutable std::size_t free_bytes_ = 0;
};

// Never destroyed: a Mat may outlive every static object (it returns its buffer here).
RecyclingAllocator* allocator() {
  static auto* a = new RecyclingAllocator;
  return a;
}

}  // namespace

cv::Mat pooled_mat(int rows, int cols, int type) {
  cv::Mat m;
  m.allocator = allocator();
  m.create(rows, cols, type);
  return m;
}

}  // namespace sleipnir::sim::detail
