#pragma once
// Image files as the commands read them: the size, bit depth and channels come from the file's
// header before it is decoded (PNG, JPEG, PGM/PPM, BMP), so an image beyond the pixel limit
// (core::InputLimits::max_image_pixels) is refused before it costs anything; every failure,
// OpenCV's included, is a core::InputError naming the file.

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace sleipnir::perception {

struct ImageHeader {
  int width_px = 0, height_px = 0;
  int bit_depth = 8;  // bits per sample as stored: 1, 2, 4, 8 or 16
  int channels = 1;   // as stored: 1 grey, 2 grey + alpha, 3 colour, 4 colour + alpha (a palette: 3)
  std::string format;  // "PNG", "JPEG", "PNM", "BMP"
};

/// The header of the image at `path`, or nothing for a format it does not read (OpenCV may still).
/// Throws core::InputError for a missing file or a directory.
std::optional<ImageHeader> read_image_header(const std::string& path);

/// cv::imread(path, flags), refused first (from the header, before decoding; else after it) when
/// it holds more than `max_pixels` pixels: "big.png: 20000 x 20000 = 400000000 pixels is more than
/// limits.max_image_pixels = 100000000". An unreadable image names the file and `what` it was for.
cv::Mat read_image(const std::string& path, int flags, std::int64_t max_pixels, const std::string& what = "image");

/// A disparity image (the README's `vfh --disparity`): a PNG of one channel, 16-bit value / scale
/// (KITTI's 256 when `scale` is 0) or 8-bit value / scale (1 when 0), 0 unknown; or a float image
/// in px. Anything else is refused by name: colour or alpha, 1-, 2- or 4-bit samples (as stored:
/// OpenCV would widen or mix them silently). Returns CV_32F, NaN where unknown.
cv::Mat read_disparity_image(const std::string& path, double scale, std::int64_t max_pixels);

/// The same check for an image already in memory (a camera's frame, a rendered one).
void check_image_pixels(int width_px, int height_px, std::int64_t max_pixels, const std::string& source);

}  // namespace sleipnir::perception
