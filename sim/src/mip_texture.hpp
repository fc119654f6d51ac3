#pragma once
// A periodic, zero-mean procedural texture with a mip pyramid, sampled with trilinear filtering
// at the footprint of the pixel that sees it (so that distant ground is not aliased noise that
// differs between the two stereo views). Internal to the world.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "cpu_features.hpp"

namespace sleipnir::sim::detail {

class MipTexture {
 public:
  MipTexture() = default;
  /// A size x size tile (size a power of two) of `texel_m` texels: value-noise octaves from
  /// `finest_cell` texels up to `coarsest_cell` texels, amplitude growing as cell^exponent,
  /// normalised to unit standard deviation.
  MipTexture(int size, double texel_m, int finest_cell, int coarsest_cell, double exponent, std::uint64_t seed);

  /// log2 of a footprint in metres, for sample(): a piecewise-linear approximation (continuous and
  /// monotonic, within 0.09 of std::log2), so one pixel pays for one and the bands share it.
  static float fast_log2(float x) {
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const float exponent = float(int((bits >> 23) & 0xFF) - 127);
    bits = (bits & 0x007FFFFFu) | 0x3F800000u;  // mantissa in [1, 2)
    float mantissa;
    std::memcpy(&mantissa, &bits, sizeof mantissa);
    return exponent + (mantissa - 1.0f);
  }

  /// The texture at (x, y) metres, filtered over a square footprint whose log2 (metres) is
  /// `log2_footprint_m`; 0 (the mean) beyond the level where it has averaged out (std < 2 %).
  [[gnu::always_inline]] float sample(double x_m, double y_m, float log2_footprint_m) const {
    const float lod = log2_footprint_m - log2_texel_m_;
    if (lod >= top_lod_) return 0.0f;
    // Texel coordinates in 16.16 fixed point: each level is a shift, floor is an arithmetic shift.
    const auto u = std::int64_t(x_m * fixed_per_m_), v = std::int64_t(y_m * fixed_per_m_);
    if (lod <= 0.0f) return bilinear(0, u, v);
    const int l0 = int(lod);
    const float f = lod - float(l0);
    const float a = bilinear(l0, u, v);
    const float b = bilinear(l0 + 1, u, v);
    return a + f * (b - a);
  }

  /// The texture's axes in world coordinates: it is sampled at (xx x + xy y, yx x + yy y).
  struct Frame {
    double xx, xy, yx, yy;
  };

  /// out[i] = sample(f.xx x_m[i] + f.xy y_m[i], f.yx x_m[i] + f.yy y_m[i], log2_footprint_m[i]) for i
  /// in [0, count), bit for bit; eight points at a time with AVX2 where the processor has it.
  void sample_many(const double* x_m, const double* y_m, const Frame& f, const float* log2_footprint_m, int count,
                   float* out) const;

 private:
  [[gnu::always_inline]] float bilinear(int level, std::int64_t u_fixed, std::int64_t v_fixed) const {
    const int size = size0_ >> level;
    const std::int64_t mask = size - 1;
    const std::int64_t u = u_fixed >> level, v = v_fixed >> level;
    constexpr float kFraction = 1.0f / 65536.0f;
    const float wu = float(u & 0xFFFF) * kFraction, wv = float(v & 0xFFFF) * kFraction;
    // Wrap with a mask: the tile is periodic (two's complement keeps negatives right).
    const int u0 = int((u >> 16) & mask), v0 = int((v >> 16) & mask);
    // Levels are stored with the first column and row repeated (see the constructor): the
    // wrapped right and lower neighbours are simply the next texels.
    const float* p = texels_.data() + level_offset_[level];
    const float* r0 = p + v0 * (size + 1);
    const float* r1 = r0 + (size + 1);
    const float t0 = r0[u0] + wu * (r0[u0 + 1] - r0[u0]);
    const float t1 = r1[u0] + wu * (r1[u0 + 1] - r1[u0]);
    return t0 + wv * (t1 - t0);
  }

#if SLEIPNIR_SIM_X86
  [[gnu::target("avx2")]] void sample_many_avx2(const double* x_m, const double* y_m, const Frame& f,
                                                const float* log2_footprint_m, int count, float* out) const;
#endif

  int size0_ = 1;
  int log2_size0_ = 0;
  double fixed_per_m_ = 65536.0;  // 16.16 texel coordinates per metre: 65536 / texel (a power-of-two scaling)
  float log2_texel_m_ = 0.0f;
  float top_lod_ = 0.0f;
  std::vector<float> texels_;           // every level, finest first, each (s + 1) x (s + 1)
  std::vector<int> level_offset_;       // where each level starts in texels_
};

/// A 64-bit mixing function (splitmix64 finaliser): counter-based random numbers, so results do not
/// depend on the order or the thread in which they are drawn.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1) from a hash.
inline double unit_from_hash(std::uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace sleipnir::sim::detail
