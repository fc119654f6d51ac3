#pragma once
// A periodic, zero-mean procedural texture with a mip pyramid, sampled with trilinear filtering
// at the footprint of the pixel that sees it (so that distant ground is not aliased noise that
// differs between the two stereo views). Internal to the world.

#include <cmath>
#include <cstdint>
#include <vector>

namespace sleipnir::sim::detail {

class MipTexture {
 public:
  MipTexture() = default;
  /// A size x size tile (size a power of two) of `texel_m` texels: value-noise octaves from
  /// `finest_cell` texels up to `coarsest_cell` texels, amplitude growing as cell^exponent,
  /// normalised to unit standard deviation.
  MipTexture(int size, double texel_m, int finest_cell, int coarsest_cell, double exponent, std::uint64_t seed);

  /// The texture at (x, y) metres, filtered over a square footprint of `footprint_m`; 0 beyond the pyramid.
  float sample(double x_m, double y_m, double footprint_m) const {
    const double lod = std::log2(footprint_m * inv_texel_m_ + 1e-12);
    if (lod >= top_lod_) return 0.0f;
    if (lod <= 0.0) return bilinear(0, x_m * inv_texel_m_, y_m * inv_texel_m_);
    const int l0 = int(lod);
    const float f = float(lod - l0);
    const double s0 = inv_texel_m_ / double(1 << l0);
    const float a = bilinear(l0, x_m * s0, y_m * s0);
    const float b = bilinear(l0 + 1, x_m * s0 * 0.5, y_m * s0 * 0.5);
    return a + f * (b - a);
  }

 private:
  float bilinear(int level, double u, double v) const {
    const int size = size0_ >> level;
    const int mask = size - 1;
    const double fu = std::floor(u), fv = std::floor(v);
    const float wu = float(u - fu), wv = float(v - fv);
    // Wrap with a mask: the tile is periodic (two's complement keeps negatives right).
    const int u0 = int(std::int64_t(fu) & mask), v0 = int(std::int64_t(fv) & mask);
    const int u1 = (u0 + 1) & mask, v1 = (v0 + 1) & mask;
    const float* p = levels_[level].data();
    const float t0 = p[v0 * size + u0] + wu * (p[v0 * size + u1] - p[v0 * size + u0]);
    const float t1 = p[v1 * size + u0] + wu * (p[v1 * size + u1] - p[v1 * size + u0]);
    return t0 + wv * (t1 - t0);
  }

  int size0_ = 1;
  double inv_texel_m_ = 1.0;
  double top_lod_ = 0.0;
  std::vector<std::vector<float>> levels_;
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
