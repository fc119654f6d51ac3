#include "mip_texture.hpp"

#include "sleipnir/core/check.hpp"

namespace sleipnir::sim::detail {

namespace {

// One octave of periodic value noise: random values on a lattice of `cell` texels, smoothstep
// interpolation between them.
void add_value_noise(std::vector<float>& out, int size, int cell, float amplitude, std::uint64_t seed) {
  const int n = size / cell;  // lattice points per side (the tile stays periodic)
  std::vector<float> lattice(std::size_t(n) * n);
  for (int i = 0; i < n * n; ++i) lattice[i] = float(unit_from_hash(mix64(seed + std::uint64_t(i))) * 2.0 - 1.0);
  const float inv = 1.0f / float(cell);
  for (int y = 0; y < size; ++y) {
    const float fy = float(y) * inv;
    const int y0 = int(fy) % n, y1 = (y0 + 1) % n;
    float ty = fy - std::floor(fy);
    ty = ty * ty * (3.0f - 2.0f * ty);
    for (int x = 0; x < size; ++x) {
      const float fx = float(x) * inv;
      const int x0 = int(fx) % n, x1 = (x0 + 1) % n;
      float tx = fx - std::floor(fx);
      tx = tx * tx * (3.0f - 2.0f * tx);
      const float a = lattice[y0 * n + x0] + tx * (lattice[y0 * n + x1] - lattice[y0 * n + x0]);
      const float b = lattice[y1 * n + x0] + tx * (lattice[y1 * n + x1] - lattice[y1 * n + x0]);
      out[std::size_t(y) * size + x] += amplitude * (a + ty * (b - a));
    }
  }
}

}  // namespace

MipTexture::MipTexture(int size, double texel_m, int finest_cell, int coarsest_cell, double exponent,
                       std::uint64_t seed)
    : size0_(size), inv_texel_m_(1.0 / texel_m) {
  SLEIPNIR_CHECK(texel_m > 0.0) << "texel " << texel_m << " m";
  SLEIPNIR_CHECK(size >= 2 && (size & (size - 1)) == 0) << "texture size " << size << " is not a power of two";
  std::vector<float> base(std::size_t(size) * size, 0.0f);
  int octave = 0;
  for (int cell = finest_cell; cell <= coarsest_cell && cell <= size; cell *= 2, ++octave) {
    add_value_noise(base, size, cell, float(std::pow(double(cell), exponent)), mix64(seed * 1315423911ull + octave));
  }
  double sum = 0.0, sum2 = 0.0;
  for (float v : base) {
    sum += v;
    sum2 += double(v) * v;
  }
  const double mean = sum / double(base.size());
  const double sd = std::sqrt(std::max(sum2 / double(base.size()) - mean * mean, 1e-12));
  for (float& v : base) v = float((v - mean) / sd);

  levels_.push_back(std::move(base));
  for (int s = size / 2; s >= 1; s /= 2) {
    const std::vector<float>& fine = levels_.back();
    std::vector<float> coarse(std::size_t(s) * s);
    const int fs = s * 2;
    for (int y = 0; y < s; ++y) {
      for (int x = 0; x < s; ++x) {
        coarse[std::size_t(y) * s + x] = 0.25f * (fine[std::size_t(2 * y) * fs + 2 * x] + fine[std::size_t(2 * y) * fs + 2 * x + 1] +
                                                  fine[std::size_t(2 * y + 1) * fs + 2 * x] +
                                                  fine[std::size_t(2 * y + 1) * fs + 2 * x + 1]);
      }
    }
    levels_.push_back(std::move(coarse));
  }
  // Above the level where the coarsest octave has averaged out, the texture is its mean: stop there.
  top_lod_ = float(levels_.size() - 1);
  for (std::size_t l = 1; l < levels_.size(); ++l) {
    double v2 = 0.0;
    for (float v : levels_[l]) v2 += double(v) * v;
    if (std::sqrt(v2 / double(levels_[l].size())) < 0.02) {
      top_lod_ = float(l);
      break;
    }
  }
  log2_texel_m_ = fast_log2(float(texel_m));
}

}  // namespace sleipnir::sim::detail
