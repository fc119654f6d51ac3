// Fuzzes image loading as `sleipnir stereo` and `sleipnir vfh` check it: any file is an image
// within the pixel limit (sized by its header before decoding, and the same size after), a
// disparity image of one channel as a float, or a core::InputError naming the file; no crash,
// and nothing larger than the limit is ever decoded.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/image_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  static const std::string path = "/tmp/sleipnir-image-fuzz-" + std::to_string(::getpid());
  constexpr std::int64_t kMaxPixels = 1 << 20;  // small, so a fuzzed header cannot cost
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  const auto named = [&](const core::InputError& e) { return std::string(e.what()).rfind(path, 0) == 0; };
  try {
    const auto header = perception::read_image_header(path);
    const cv::Mat grey = perception::read_image(path, cv::IMREAD_GRAYSCALE, kMaxPixels, "left image");
    if (grey.empty() || std::int64_t(grey.cols) * grey.rows > kMaxPixels || grey.channels() != 1) std::abort();
    if (header && header->format == "PNG" && (grey.cols != header->width_px || grey.rows != header->height_px)) std::abort();
  } catch (const core::InputError& e) {
    if (!named(e)) std::abort();
  }
  try {
    const cv::Mat d = perception::read_disparity_image(path, 0.0, kMaxPixels);
    if (d.type() != CV_32FC1 || std::int64_t(d.cols) * d.rows > kMaxPixels) std::abort();
  } catch (const core::InputError& e) {
    if (!named(e)) std::abort();
  }
  return 0;
}
