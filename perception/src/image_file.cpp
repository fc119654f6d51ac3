#include "sleipnir/perception/image_file.hpp"

#include <cctype>
#include <cmath>
#include <limits>
#include <fstream>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::perception {

namespace {

std::uint32_t be32(const unsigned char* p) { return (std::uint32_t(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }
std::uint16_t be16(const unsigned char* p) { return std::uint16_t((p[0] << 8) | p[1]); }
std::int32_t le32(const unsigned char* p) {
  return std::int32_t(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24));
}

std::optional<ImageHeader> png_header(const std::vector<unsigned char>& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (b.size() < 26 || !std::equal(sig, sig + 8, b.begin())) return std::nullopt;
  if (std::string(b.begin() + 12, b.begin() + 16) != "IHDR") return std::nullopt;
  ImageHeader h;
  h.format = "PNG";
  h.width_px = int(std::min<std::uint32_t>(be32(&b[16]), 0x7FFFFFFF));
  h.height_px = int(std::min<std::uint32_t>(be32(&b[20]), 0x7FFFFFFF));
  h.bit_depth = b[24];
  switch (b[25]) {  // colour type
    case 0: h.channels = 1; break;
    case 2: h.channels = 3; break;
    case 3: h.channels = 3; break;  // a palette, decoded to colour
    case 4: h.channels = 2; break;
    case 6: h.channels = 4; break;
    default: return std::nullopt;
  }
  return h;
}

// JPEG: the first start-of-frame marker holds the precision, height, width and components.
std::optional<ImageHeader> jpeg_header(std::ifstream& in) {
  auto byte = [&]() { return in.get(); };
  for (;;) {
    int c = byte();
    while (c != 0xFF && c != EOF) c = byte();
    while (c == 0xFF) c = byte();
    if (c == EOF) return std::nullopt;
    if (c == 0xD8 || c == 0x01 || (c >= 0xD0 && c <= 0xD7)) continue;  // no length
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) return std::nullopt;
    const int n = be16(len);
    if (n < 2) return std::nullopt;
    const bool sof = c >= 0xC0 && c <= 0xCF && c != 0xC4 && c != 0xC8 && c != 0xCC;
    if (sof) {
      unsigned char s[6];
      if (n < 8 || !in.read(reinterpret_cast<char*>(s), 6)) return std::nullopt;
      ImageHeader h;
      h.format = "JPEG";
      h.bit_depth = s[0];
      h.height_px = be16(&s[1]);
      h.width_px = be16(&s[3]);
      h.channels = s[5];
      return h;
    }
    in.seekg(n - 2, std::ios::cur);
    if (!in) return std::nullopt;
  }
}

// Netpbm: "P5 <width> <height> <maxval>" with # comments (P2/P5 grey, P3/P6 colour).
std::optional<ImageHeader> pnm_header(std::ifstream& in) {
  char p = 0, kind = 0;
  if (!in.get(p) || !in.get(kind) || p != 'P' || (kind != '2' && kind != '3' && kind != '5' && kind != '6')) return std::nullopt;
  auto number = [&]() -> std::optional<long long> {
    int c = in.get();
    while (c != EOF && (std::isspace(c) || c == '#')) {
      if (c == '#') while (c != EOF && c != '\n') c = in.get();
      c = in.get();
    }
    if (c == EOF || !std::isdigit(c)) return std::nullopt;
    long long v = 0;
    while (c != EOF && std::isdigit(c) && v < (1LL << 40)) {
      v = v * 10 + (c - '0');
      c = in.get();
    }
    return v;
  };
  const auto w = number(), h = number(), maxval = number();
  if (!w || !h || !maxval) return std::nullopt;
  ImageHeader out;
  out.format = "PNM";
  out.width_px = int(std::min<long long>(*w, 0x7FFFFFFF));
  out.height_px = int(std::min<long long>(*h, 0x7FFFFFFF));
  out.bit_depth = *maxval > 255 ? 16 : 8;
  out.channels = kind == '3' || kind == '6' ? 3 : 1;
  return out;
}

std::optional<ImageHeader> bmp_header(const std::vector<unsigned char>& b) {
  if (b.size() < 30 || b[0] != 'B' || b[1] != 'M') return std::nullopt;
  ImageHeader h;
  h.format = "BMP";
  const std::int64_t w = le32(&b[18]), ht = le32(&b[22]);
  h.width_px = int(std::min<std::int64_t>(w < 0 ? -w : w, 0x7FFFFFFF));
  h.height_px = int(std::min<std::int64_t>(ht < 0 ? -ht : ht, 0x7FFFFFFF));
  const int bpp = b[28] | (b[29] << 8);
  h.channels = bpp >= 32 ? 4 : bpp >= 24 ? 3 : 1;
  h.bit_depth = bpp >= 8 ? 8 : bpp;
  return h;
}

}  // namespace

std::optional<ImageHeader> read_image_header(const std::string& path) {
  core::require_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, "", "cannot open the image");
  std::vector<unsigned char> head(32);
  in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  if (auto h = png_header(head)) return h;
  if (auto h = bmp_header(head)) return h;
  in.clear();
  if (head.size() >= 2 && head[0] == 0xFF && head[1] == 0xD8) {
    in.seekg(0);
    return jpeg_header(in);
  }
  if (!head.empty() && head[0] == 'P') {
    in.seekg(0);
    return pnm_header(in);
  }
  return std::nullopt;
}

void check_image_pixels(int width_px, int height_px, std::int64_t max_pixels, const std::string& source) {
  const std::int64_t pixels = std::int64_t(width_px) * std::int64_t(height_px);
  if (pixels > max_pixels) {
    throw core::InputError(source, "",
                           fmt::format("{} x {} = {} pixels is more than limits.max_image_pixels = {}", width_px,
                                       height_px, pixels, max_pixels));
  }
}

cv::Mat read_image(const std::string& path, int flags, std::int64_t max_pixels, const std::string& what) {
  const auto header = read_image_header(path);
  if (header) check_image_pixels(header->width_px, header->height_px, max_pixels, path);
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw core::InputError(path, "", "cannot read the " + what + ": OpenCV: " + e.err);
  }
  if (m.empty()) throw core::InputError(path, "", "cannot read the " + what + " (not an image OpenCV decodes)");
  if (!header) check_image_pixels(m.cols, m.rows, max_pixels, path);
  return m;
}

cv::Mat read_disparity_image(const std::string& path, double scale, std::int64_t max_pixels) {
  if (!(scale >= 0.0) || !std::isfinite(scale)) throw core::InputError(path, "", fmt::format("disparity scale {} is not positive", scale));
  const auto header = read_image_header(path);
  if (header && (header->channels != 1 || (header->bit_depth != 8 && header->bit_depth != 16))) {
    throw core::InputError(path, "", fmt::format("a disparity image has one channel of 8 or 16 bits; this {} has {} "
                                                 "channel(s) of {} bit(s)",
                                                 header->format, header->channels, header->bit_depth));
  }
  const cv::Mat raw = read_image(path, cv::IMREAD_UNCHANGED, max_pixels, "disparity image");
  if (raw.channels() != 1 || (raw.depth() != CV_8U && raw.depth() != CV_16U && raw.depth() != CV_32F)) {
    throw core::InputError(path, "", fmt::format("a disparity image has one channel of 8 or 16 bits or a float; this one "
                                                 "has {} channel(s) of OpenCV depth {}",
                                                 raw.channels(), raw.depth()));
  }
  cv::Mat d;
  if (raw.depth() == CV_32F) {
    d = raw.clone();
  } else {
    const double s = scale > 0.0 ? scale : (raw.depth() == CV_16U ? 256.0 : 1.0);
    raw.convertTo(d, CV_32F, 1.0 / s);
    d.setTo(std::numeric_limits<float>::quiet_NaN(), raw == 0);
  }
  return d;
}

}  // namespace sleipnir::perception
