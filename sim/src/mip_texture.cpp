#include "mip_texture.hpp"

#include "cpu_features.hpp"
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

#if SLEIPNIR_SIM_X86

// The low 32 bits of std::int64_t(x) for |x| < 2^62: the truncation reduced modulo 2^32 (every step
// exact), shifted into int32 range for the conversion and back.
SLEIPNIR_AVX2 __m128i low32_of_int64(__m256d x) {
  const __m256d t = _mm256_round_pd(x, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __m256d q = _mm256_floor_pd(_mm256_mul_pd(t, _mm256_set1_pd(1.0 / 4294967296.0)));
  const __m256d r = _mm256_sub_pd(_mm256_sub_pd(t, _mm256_mul_pd(q, _mm256_set1_pd(4294967296.0))),
                                  _mm256_set1_pd(2147483648.0));
  return _mm_xor_si128(_mm256_cvttpd_epi32(r), _mm_set1_epi32(INT32_MIN));
}

// Eight lanes of the texel pairs (t[i], t[i + 1]) at the eight float indices `index`: two 64-bit
// gathers of four, then the first and second of each pair into their own registers.
SLEIPNIR_AVX2 void gather_pairs(const float* texels, __m256i index, __m256& first, __m256& second) {
  const auto* base = reinterpret_cast<const long long*>(texels);
  const __m256 lo = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_castsi256_si128(index), 4));
  const __m256 hi = _mm256_castsi256_ps(_mm256_i32gather_epi64(base, _mm256_extracti128_si256(index, 1), 4));
  // lo = a0 b0 a1 b1 | a2 b2 a3 b3, hi = a4 b4 a5 b5 | a6 b6 a7 b7
  const __m256 a = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));  // a0 a1 a4 a5 | a2 a3 a6 a7
  const __m256 b = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
  first = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(a), _MM_SHUFFLE(3, 1, 2, 0)));
  second = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(b), _MM_SHUFFLE(3, 1, 2, 0)));
}

// MipTexture::bilinear() in eight lanes, each at its own level, whose texels start at `base`.
SLEIPNIR_AVX2 __m256 bilinear8(const float* texels, __m256i base, __m256i size0, __m256i level, __m256i u_fixed,
                               __m256i v_fixed) {
  const __m256i low16 = _mm256_set1_epi32(0xFFFF), one = _mm256_set1_epi32(1);
  const __m256 fraction = _mm256_set1_ps(1.0f / 65536.0f);
  const __m256i u = _mm256_srav_epi32(u_fixed, level), v = _mm256_srav_epi32(v_fixed, level);
  const __m256 wu = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(u, low16)), fraction);
  const __m256 wv = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(v, low16)), fraction);
  const __m256i size = _mm256_srlv_epi32(size0, level);
  const __m256i mask = _mm256_sub_epi32(size, one);
  const __m256i u0 = _mm256_and_si256(_mm256_srai_epi32(u, 16), mask);
  const __m256i v0 = _mm256_and_si256(_mm256_srai_epi32(v, 16), mask);
  const __m256i stride = _mm256_add_epi32(size, one);
  const __m256i i0 = _mm256_add_epi32(_mm256_add_epi32(base, _mm256_mullo_epi32(v0, stride)), u0);
  __m256 a0, a1, b0, b1;
  gather_pairs(texels, i0, a0, a1);
  gather_pairs(texels, _mm256_add_epi32(i0, stride), b0, b1);
  const __m256 t0 = _mm256_add_ps(a0, _mm256_mul_ps(wu, _mm256_sub_ps(a1, a0)));
  const __m256 t1 = _mm256_add_ps(b0, _mm256_mul_ps(wu, _mm256_sub_ps(b1, b0)));
  return _mm256_add_ps(t0, _mm256_mul_ps(wv, _mm256_sub_ps(t1, t0)));
}
#endif

}  // namespace

MipTexture::MipTexture(int size, double texel_m, int finest_cell, int coarsest_cell, double exponent,
                       std::uint64_t seed)
    : size0_(size), fixed_per_m_(1.0 / texel_m * 65536.0) {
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

  std::vector<std::vector<float>> levels;
  levels.push_back(std::move(base));
  for (int s = size / 2; s >= 1; s /= 2) {
    const std::vector<float>& fine = levels.back();
    std::vector<float> coarse(std::size_t(s) * s);
    const int fs = s * 2;
    for (int y = 0; y < s; ++y) {
      for (int x = 0; x < s; ++x) {
        coarse[std::size_t(y) * s + x] = 0.25f * (fine[std::size_t(2 * y) * fs + 2 * x] + fine[std::size_t(2 * y) * fs + 2 * x + 1] +
                                                  fine[std::size_t(2 * y + 1) * fs + 2 * x] +
                                                  fine[std::size_t(2 * y + 1) * fs + 2 * x + 1]);
      }
    }
    levels.push_back(std::move(coarse));
  }
  // Above the level where the coarsest octave has averaged out, the texture is its mean: stop there.
  top_lod_ = float(levels.size() - 1);
  for (std::size_t l = 1; l < levels.size(); ++l) {
    double v2 = 0.0;
    for (float v : levels[l]) v2 += double(v) * v;
    if (std::sqrt(v2 / double(levels[l].size())) < 0.02) {
      top_lod_ = float(l);
      break;
    }
  }
  log2_texel_m_ = fast_log2(float(texel_m));
  while ((1 << log2_size0_) < size) ++log2_size0_;
  // Each level s x s is stored (s + 1) x (s + 1): its first column repeated after the last and its
  // first row after the bottom one, so a bilinear footprint's right and lower texels are always the
  // next ones in memory (the tile wraps). Two texels side by side are one 64-bit load.
  for (const auto& level : levels) {
    level_offset_.push_back(int(texels_.size()));
    const int s = int(std::sqrt(double(level.size())) + 0.5);
    for (int y = 0; y <= s; ++y) {
      const float* row = level.data() + std::size_t(y % s) * s;
      texels_.insert(texels_.end(), row, row + s);
      texels_.push_back(row[0]);
    }
  }
}

void MipTexture::sample_many(const double* x_m, const double* y_m, const Frame& f, const float* log2_footprint_m,
                             int count, float* out) const {
#if SLEIPNIR_SIM_X86
  if (detail::has_avx2()) {
    sample_many_avx2(x_m, y_m, f, log2_footprint_m, count, out);
    return;
  }
#endif
  for (int i = 0; i < count; ++i) {
    out[i] = sample(f.xx * x_m[i] + f.xy * y_m[i], f.yx * x_m[i] + f.yy * y_m[i], log2_footprint_m[i]);
  }
}

#if SLEIPNIR_SIM_X86
// sample() for eight points in the lanes of AVX2 registers, with the same operations in the same
// order (no FMA: the avx2 target does not enable it), so the results are identical. Only the low
// 16 + log2(size) bits of the 16.16 coordinates are ever used (fraction and wrapped texel index at
// every level), so 32-bit lanes holding the low 32 bits of sample()'s 64-bit integers are exact. A
// group with a non-finite footprint or a coordinate beyond 2^62 goes through sample() instead.
[[gnu::target("avx2")]] void MipTexture::sample_many_avx2(const double* x_m, const double* y_m, const Frame& f,
                                                          const float* log2_footprint_m, int count, float* out) const {
  const __m256d xx = _mm256_set1_pd(f.xx), xy = _mm256_set1_pd(f.xy), yx = _mm256_set1_pd(f.yx),
                yy = _mm256_set1_pd(f.yy);
  const __m256d scale = _mm256_set1_pd(fixed_per_m_);
  const __m256d limit = _mm256_set1_pd(4611686018427387904.0);  // 2^62
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256 top = _mm256_set1_ps(top_lod_), zero = _mm256_setzero_ps();
  const __m256 log2_texel = _mm256_set1_ps(log2_texel_m_);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i size0 = _mm256_set1_epi32(size0_);
  const float* texels = texels_.data();
  const int* offsets = level_offset_.data();
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256 lod = _mm256_sub_ps(_mm256_loadu_ps(log2_footprint_m + i), log2_texel);
    const __m256 live = _mm256_cmp_ps(lod, top, _CMP_LT_OQ);  // sample() returns 0 for the others
    const int live_bits = _mm256_movemask_ps(live);
    if (live_bits == 0 && _mm256_movemask_ps(_mm256_cmp_ps(lod, lod, _CMP_UNORD_Q)) == 0) {
      _mm256_storeu_ps(out + i, zero);
      continue;
    }
    __m256d xs[2], ys[2];
    bool fits = _mm256_movemask_ps(_mm256_cmp_ps(lod, lod, _CMP_UNORD_Q)) == 0;
    for (int h = 0; h < 2; ++h) {
      const __m256d x = _mm256_loadu_pd(x_m + i + 4 * h), y = _mm256_loadu_pd(y_m + i + 4 * h);
      xs[h] = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(xx, x), _mm256_mul_pd(xy, y)), scale);
      ys[h] = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(yx, x), _mm256_mul_pd(yy, y)), scale);
      const __m256d ax = _mm256_andnot_pd(sign, xs[h]), ay = _mm256_andnot_pd(sign, ys[h]);
      fits = fits && _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(ax, limit, _CMP_LT_OQ),
                                                      _mm256_cmp_pd(ay, limit, _CMP_LT_OQ))) == 0xF;
    }
    if (!fits) {
      for (int k = i; k < i + 8; ++k) {
        out[k] = sample(f.xx * x_m[k] + f.xy * y_m[k], f.yx * x_m[k] + f.yy * y_m[k], log2_footprint_m[k]);
      }
      continue;
    }
    const __m256i u = _mm256_set_m128i(low32_of_int64(xs[1]), low32_of_int64(xs[0]));
    const __m256i v = _mm256_set_m128i(low32_of_int64(ys[1]), low32_of_int64(ys[0]));
    const __m256 finest = _mm256_cmp_ps(lod, zero, _CMP_LE_OQ);  // sample(): level 0 alone
    // Level int(lod) for the trilinear lanes, 0 for the others (whose second level is not used).
    const __m256i level0 =
        _mm256_and_si256(_mm256_cvttps_epi32(lod), _mm256_castps_si256(_mm256_andnot_ps(finest, live)));
    const __m256 frac = _mm256_sub_ps(lod, _mm256_cvtepi32_ps(level0));
    // Where each lane's two levels start: the next level follows this one's (s + 1)^2 texels.
    const __m256i base0 = _mm256_i32gather_epi32(offsets, level0, 4);
    const __m256i stride0 = _mm256_add_epi32(_mm256_srlv_epi32(size0, level0), one);
    const __m256i base1 = _mm256_add_epi32(base0, _mm256_mullo_epi32(stride0, stride0));
    const __m256 a = bilinear8(texels, base0, size0, level0, u, v);
    const __m256 b = bilinear8(texels, base1, size0, _mm256_add_epi32(level0, one), u, v);
    const __m256 mixed = _mm256_add_ps(a, _mm256_mul_ps(frac, _mm256_sub_ps(b, a)));
    const __m256 value = _mm256_blendv_ps(mixed, a, finest);
    _mm256_storeu_ps(out + i, _mm256_and_ps(value, live));
  }
  for (; i < count; ++i) out[i] = sample(f.xx * x_m[i] + f.xy * y_m[i], f.yx * x_m[i] + f.yy * y_m[i], log2_footprint_m[i]);
}
#endif

}  // namespace sleipnir::sim::detail
