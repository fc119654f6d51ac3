#include "sleipnir/perception/dense_stereo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <type_traits>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/check.hpp"
#include "sleipnir/core/error.hpp"
#include "simd_clones.hpp"

// The kernels pass the compiler's vector types between internal, inlined functions; the ABI note GCC
// gives for such arguments without AVX concerns calls across translation units, which never happen.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sleipnir::perception {

namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();
constexpr double kMinSd = 1e-3;  // grey levels: a window flatter than this has no defined ZNCC
constexpr int kLanes = 16;       // the disparity axis is padded to whole groups of this many

// The row kernels work on the "score" of a disparity, higher is better: for ZNCC the correlation
// rho, for SAD minus the sum of absolute differences. Sums of 8-bit products over a column of at most 51
// rows stay below 2^24, so every column sum is an exact integer in float: the sums do not depend on
// the row a band starts at, which keeps the output the same for any split into bands and threads.

// Buffers on cache lines: a vector load that straddles two lines costs two.
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
  bool operator==(const CacheLineAllocator&) const { return true; }
};
using Floats = std::vector<float, CacheLineAllocator<float>>;

// One band's buffers, reused between frames by each thread (a result never refers to them).
struct BandScratch {
  Floats column;                 // width x padded disparities: column sums of the window
  Floats box;                    // the current pixel's window sums
  Floats curves;                 // the row's score curves, each with a -inf sentinel either side
  Floats right_best_score;       // per right pixel (reversed): the best score it gets
  Floats l_in, l_out;            // the image rows entering and leaving the window
  Floats r_in_rev, r_out_rev;    // the same rows of the right view, reversed
  Floats col_l, col_ll, col_r, col_rr;  // column sums of grey and grey^2
  Floats sum_l, inv_spread_l, nvar_l;   // per left pixel: window sum, 1 / sqrt(n var), n var
  Floats a_rev, b_rev;           // per right pixel (reversed): 1 / sqrt(n var), mean / sqrt(n var)
  Floats zeros;
  struct Peak {
    int k = -1;         // best disparity index, -1 none
    float best = 0.0f;  // its score
  };
  std::vector<Peak> peaks;
  // Pixel x's curve: np scores after a -inf sentinel, then -inf up to the next line-aligned curve.
  static std::size_t curve_stride(int np) { return std::size_t(np) + 16; }
  float* curve_of(int x, int np) { return curves.data() + 16 + std::size_t(x) * curve_stride(np); }
};

BandScratch& band_scratch() {
  thread_local BandScratch s;
  return s;
}

// The geometry of the search, shared by every band.
struct Search {
  int width = 0, height = 0;
  int radius = 0;     // window half side
  int n = 0;          // pixels in a window
  int dmin = 0;       // smallest disparity
  int nd = 0;         // disparities searched
  int nd_padded = 0;  // nd rounded up to kLanes
  int x_first = 0;    // leftmost column whose whole range fits in the right image
  int x_last = 0;     // rightmost column whose window fits in the image
  int rev_size = 0;   // length of the reversed right-view arrays
  int lr_tolerance = 1;  // left-right check tolerance in disparities, -1 off
  float bland_nvar = 0.0f;        // n var below n texture_min_grey^2: bland, no competing peak looked for
  CorrelationCost cost = CorrelationCost::kZncc;
};

// The vectorised kernels, written with the compiler's vector types (GCC and Clang vector
// extensions, kVec floats): each loops over a pixel's disparities, consecutive in memory, kVec at a
// time (8 floats: one AVX2 register). A clone for x86-64-v3 (AVX2 and FMA) is picked at load time
// where the processor has it (simd_clones.hpp); elsewhere the same code runs on SSE2, two
// instructions per vector. Every helper is forced inline, so that it is compiled for the clone that
// calls it.
#define SLEIPNIR_KERNEL inline __attribute__((always_inline))
#ifndef SLEIPNIR_DENSE_VEC
#define SLEIPNIR_DENSE_VEC 8
#endif

constexpr int kVec = SLEIPNIR_DENSE_VEC;
using FV = float __attribute__((vector_size(4 * kVec)));
using IV = std::int32_t __attribute__((vector_size(4 * kVec)));
static_assert(kLanes % kVec == 0);

SLEIPNIR_KERNEL FV load(const float* p) {
  FV v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
SLEIPNIR_KERNEL IV load(const std::int32_t* p) {
  IV v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
SLEIPNIR_KERNEL void store(float* p, FV v) { __builtin_memcpy(p, &v, sizeof v); }
SLEIPNIR_KERNEL FV splat(float v) { return FV{} + v; }
// An int in every lane. (IV{} + v compiles to a chain of lane inserts, not a broadcast.)
SLEIPNIR_KERNEL IV splat(std::int32_t v) {
#if SLEIPNIR_DENSE_VEC == 8
  IV one{};
  one[0] = v;
  return __builtin_shufflevector(one, one, 0, 0, 0, 0, 0, 0, 0, 0);
#else
  return IV{} + v;
#endif
}
SLEIPNIR_KERNEL FV absv(FV v) { return (FV)((IV)v & 0x7fffffff); }  // clears the sign bit
SLEIPNIR_KERNEL FV maxv(FV a, FV b) { return a > b ? a : b; }
SLEIPNIR_KERNEL FV minv(FV a, FV b) { return a < b ? a : b; }
SLEIPNIR_KERNEL IV minv(IV a, IV b) { return a < b ? a : b; }
#if SLEIPNIR_DENSE_VEC == 16
constexpr IV kLaneIndex = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
#define SLEIPNIR_LANE_STEPS(op)                                                                   \
  v = op(v, __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7)); \
  v = op(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11)); \
  v = op(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13)); \
  v = op(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14));
#else
constexpr IV kLaneIndex = {0, 1, 2, 3, 4, 5, 6, 7};
#define SLEIPNIR_LANE_STEPS(op)                                           \
  v = op(v, __builtin_shufflevector(v, v, 4, 5, 6, 7, 0, 1, 2, 3)); \
  v = op(v, __builtin_shufflevector(v, v, 2, 3, 0, 1, 6, 7, 4, 5)); \
  v = op(v, __builtin_shufflevector(v, v, 1, 0, 3, 2, 5, 4, 7, 6));
#endif

// Across the lanes: the largest float, the smallest int (log2 kVec shuffle steps).
SLEIPNIR_KERNEL float lane_max(FV v) {
  SLEIPNIR_LANE_STEPS(maxv)
  return v[0];
}
SLEIPNIR_KERNEL std::int32_t lane_min(IV v) {
  SLEIPNIR_LANE_STEPS(minv)
  return v[0];
}

// n * variance of windows from their sums and sums of squares, in double (the squares of the sums
// exceed float's exact integers), and 1 / sqrt of it in float (0 for a flat window). For 8 lanes
// in two halves of 4 doubles, split and joined in registers: GCC lowers a vector of 8 doubles, or
// halves joined through memory, by storing and reloading (a failed store-to-load forwarding per
// vector, which cost a quarter of the window moments' time).
SLEIPNIR_KERNEL FV window_variance(FV sum, FV sum_sq, double inv_n) {
#if SLEIPNIR_DENSE_VEC == 8
  using F4 = float __attribute__((vector_size(16)));
  using D4 = double __attribute__((vector_size(32)));
  const auto half = [inv_n](F4 s4, F4 q4) __attribute__((always_inline)) {
    const D4 s = __builtin_convertvector(s4, D4);
    const D4 v = __builtin_convertvector(q4, D4) - s * s * inv_n;
    return __builtin_convertvector(v > 0.0 ? v : D4{}, F4);
  };
  const F4 lo = half(__builtin_shufflevector(sum, sum, 0, 1, 2, 3),  //
                     __builtin_shufflevector(sum_sq, sum_sq, 0, 1, 2, 3));
  const F4 hi = half(__builtin_shufflevector(sum, sum, 4, 5, 6, 7),  //
                     __builtin_shufflevector(sum_sq, sum_sq, 4, 5, 6, 7));
  return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);
#else
  FV var;
  for (int l = 0; l < kVec; ++l) var[l] = float(std::max(0.0, double(sum_sq[l]) - double(sum[l]) * sum[l] * inv_n));
  return var;
#endif
}
SLEIPNIR_KERNEL void window_spread(FV sum, FV sum_sq, double n, double min_var, FV& variance, FV& inv_spread) {
  variance = window_variance(sum, sum_sq, 1.0 / n);
  FV root;
  for (int l = 0; l < kVec; ++l) root[l] = std::sqrt(variance[l]);  // vsqrtps (-fno-math-errno)
  inv_spread = variance > float(min_var) ? 1.0f / root : FV{};
}

void check_pair(const cv::Mat& left, const cv::Mat& right, const std::string& src) {
  if (left.empty()) throw core::InputError(src, "left", "empty image");
  if (right.empty()) throw core::InputError(src, "right", "empty image");
  for (const cv::Mat* m : {&left, &right}) {
    if (m->depth() != CV_8U || (m->channels() != 1 && m->channels() != 3)) {
      throw core::InputError(src, m == &left ? "left" : "right", "expected an 8-bit grey or BGR image");
    }
  }
  if (left.size() != right.size() || left.type() != right.type()) {
    throw core::InputError(src, "right",
                           "size " + std::to_string(right.cols) + "x" + std::to_string(right.rows) + " (" +
                               std::to_string(right.channels()) + " channels) differs from left " +
                               std::to_string(left.cols) + "x" + std::to_string(left.rows) + " (" +
                               std::to_string(left.channels()) + " channels)");
  }
}

cv::Mat to_grey(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

void resize_scratch(BandScratch& b, const Search& s) {
  b.column.assign(std::size_t(s.width) * std::size_t(s.nd_padded), 0.0f);
  b.box.assign(std::size_t(s.nd_padded), 0.0f);
  b.curves.assign(std::size_t(s.width + 1) * BandScratch::curve_stride(s.nd_padded) + 16, kNegInf);
  b.right_best_score.resize(std::size_t(s.rev_size));
  // Padded by a vector: row_moments' last group of pixels may run past the image's right edge.
  for (auto* v : {&b.l_in, &b.l_out, &b.col_l, &b.col_ll, &b.col_r, &b.col_rr, &b.sum_l, &b.inv_spread_l, &b.nvar_l})
    v->assign(std::size_t(s.width + 2 * kVec), 0.0f);
  for (auto* v : {&b.r_in_rev, &b.r_out_rev, &b.a_rev, &b.b_rev}) v->assign(std::size_t(s.rev_size), 0.0f);
  b.zeros.assign(std::size_t(s.nd_padded), 0.0f);
  b.peaks.resize(std::size_t(s.width));
}

// Stage 1: an image row into the float rows the kernels read (the right one from the mirrored
// right view, so that a pixel's disparities are consecutive: right[x - d] = rev[width - 1 - x + d]).
void load_row(const cv::Mat& left, const cv::Mat& right_flipped, int y, const Search& s, Floats& l, Floats& r_rev) {
  const std::uint8_t* pl = left.ptr<std::uint8_t>(y);
  const std::uint8_t* pr = right_flipped.ptr<std::uint8_t>(y);
  for (int x = 0; x < s.width; ++x) l[std::size_t(x)] = pl[x];
  for (int x = 0; x < s.width; ++x) r_rev[std::size_t(x)] = pr[x];
}

// Stage 2: the column sums of grey and grey^2 move down one row (in minus out).
void advance_moments(BandScratch& b, const Search& s, const Floats& r_in, const Floats& r_out, float sign_out) {
  for (int x = 0; x < s.width; ++x) {
    const float li = b.l_in[std::size_t(x)], lo = b.l_out[std::size_t(x)];
    b.col_l[std::size_t(x)] += li - sign_out * lo;
    b.col_ll[std::size_t(x)] += li * li - sign_out * lo * lo;
  }
  for (int j = 0; j < s.width; ++j) {
    const float ri = r_in[std::size_t(j)], ro = r_out[std::size_t(j)];
    b.col_r[std::size_t(j)] += ri - sign_out * ro;
    b.col_rr[std::size_t(j)] += ri * ri - sign_out * ro * ro;
  }
}

// Stage 3: the window moments of the current row: the left window's sum, standard deviation and
// 1 / sqrt(n var); the right window's 1 / sqrt(n var) and mean / sqrt(n var) (ZNCC's normalisation),
// reversed like the right rows. Window sums along the row: 2 r + 1 shifted column sums.
SLEIPNIR_SIMD_CLONES void row_moments(BandScratch& b, const Search& s) {
  const int r = s.radius, w = s.width;
  const double n = s.n, min_var = kMinSd * kMinSd * n;
  const FV inv_n = splat(float(1.0 / n));
  for (int x = r; x < w - r; x += kVec) {  // the arrays are padded: the last group may run past w - r
    FV sl{}, sll{}, sr{}, srr{};
    for (int i = -r; i <= r; ++i) {
      sl += load(b.col_l.data() + x + i);
      sll += load(b.col_ll.data() + x + i);
      sr += load(b.col_r.data() + x + i);
      srr += load(b.col_rr.data() + x + i);
    }
    FV var_l, inv_l, var_r, inv_r;
    window_spread(sl, sll, n, min_var, var_l, inv_l);
    window_spread(sr, srr, n, min_var, var_r, inv_r);
    store(b.sum_l.data() + x, sl);
    store(b.nvar_l.data() + x, var_l);
    store(b.inv_spread_l.data() + x, inv_l);
    store(b.a_rev.data() + x, inv_r);
    store(b.b_rev.data() + x, sr * inv_n * inv_r);
  }
  // Right windows that do not fit in the image have no normalisation (their pairs are never scored).
  std::fill(b.a_rev.begin(), b.a_rev.begin() + r, 0.0f);
  std::fill(b.b_rev.begin(), b.b_rev.begin() + r, 0.0f);
  std::fill(b.a_rev.begin() + (w - r), b.a_rev.end(), 0.0f);
  std::fill(b.b_rev.begin() + (w - r), b.b_rev.end(), 0.0f);
}

// The best score of a pixel's curve, per lane.
struct LaneBest {
  FV score = splat(kNegInf);
  IV k = splat(std::int32_t{-1});
};

// The rows entering and leaving the window at one column (right rows reversed, at this column's
// first disparity), for moving its column sums down a row.
struct ColumnStep {
  float l_in = 0.0f, l_out = 0.0f;
  const float* r_in = nullptr;
  const float* r_out = nullptr;
};

// Stage 4a: one column's window sums move down a row: + the entering row's cost, - the leaving one's.
template <CorrelationCost kCost, bool kLeaving>
SLEIPNIR_KERNEL FV moved_column(FV c, FV li, FV lo, const ColumnStep& step, int k) {
  if constexpr (kCost == CorrelationCost::kZncc) {
    c += li * load(step.r_in + k);
    if constexpr (kLeaving) c -= lo * load(step.r_out + k);
  } else {
    c += absv(li - load(step.r_in + k));
    if constexpr (kLeaving) c -= absv(lo - load(step.r_out + k));
  }
  return c;
}

template <CorrelationCost kCost, bool kLeaving>
SLEIPNIR_KERNEL void update_column(float* col, const ColumnStep& step, int np) {
  const FV li = splat(step.l_in), lo = splat(step.l_out);
  for (int k = 0; k < np; k += kVec) store(col + k, moved_column<kCost, kLeaving>(load(col + k), li, lo, step, k));
}

// A pixel's window sums over its disparities, moved along the row: in memory for long curves, in
// registers for a curve of a fixed length (the loops over it unrolled).
struct BoxInMemory {
  float* p;
  SLEIPNIR_KERNEL FV get(int k) const { return load(p + k); }
  SLEIPNIR_KERNEL void set(int k, FV v) { store(p + k, v); }
};
template <int kNp>
struct BoxInRegisters {
  FV v[kNp / kVec] = {};
  SLEIPNIR_KERNEL FV get(int k) const { return v[k / kVec]; }
  SLEIPNIR_KERNEL void set(int k, FV x) { v[k / kVec] = x; }
};

// Stage 4b: the pixel's window sums along the row (+ the entering column, moved down a row when
// kAdvance, - the leaving one), its score curve (-inf beyond k_max when kMasked), the best score
// per lane, and the best score seen by each right pixel so far.
template <CorrelationCost kCost, bool kAdvance, bool kMasked, class Box>
SLEIPNIR_KERNEL LaneBest score_curve(Box& box, float* col_in, const ColumnStep& step, const float* col_out, const float* a,
                            const float* bb, float sum_l, float inv_spread_l, int k_max, float* curve, float* rb_score,
                            int np) {
  LaneBest best;
  const FV sl = splat(sum_l), al = splat(inv_spread_l), ninf = splat(kNegInf);
  const FV li = splat(step.l_in), lo = splat(step.l_out);
  const IV kmax = splat(std::int32_t(k_max));
  IV kv = kLaneIndex;
  for (int k = 0; k < np; k += kVec, kv += kVec) {
    FV c = load(col_in + k);
    if constexpr (kAdvance) {
      c = moved_column<kCost, true>(c, li, lo, step, k);
      store(col_in + k, c);
    }
    const FV s = box.get(k) + c - load(col_out + k);
    box.set(k, s);
    FV q;
    if constexpr (kCost == CorrelationCost::kZncc) {
      q = (s * load(a + k) - sl * load(bb + k)) * al;  // rho, comparable between pixels
    } else {
      q = -s;
    }
    if constexpr (kMasked) q = kv <= kmax ? q : ninf;
    store(curve + k, q);
    const IV better = q > best.score;
    best.score = better ? q : best.score;
    best.k = better ? kv : best.k;
    store(rb_score + k, maxv(q, load(rb_score + k)));
  }
  return best;
}

// Stage 4c: the competing peak: the highest local maximum of the curve other than the best at k1
// (curve[-1] and curve[np] are -inf, so both ends can be maxima).
SLEIPNIR_KERNEL float competing_peak(const float* curve, int k1, int np) {
  const FV ninf = splat(kNegInf);
  const IV best = splat(std::int32_t(k1));
  FV top = ninf;
  IV kv = kLaneIndex;
  for (int k = 0; k < np; k += kVec, kv += kVec) {
    const FV v = load(curve + k);
    const IV peak = (v > load(curve + k - 1)) & (v >= load(curve + k + 1)) & (kv != best);
    top = maxv(top, peak ? v : ninf);
  }
  return lane_max(top);
}

// The lowest score of the curve (the competing value when it has a single peak); -inf lanes
// (masked disparities) do not count.
SLEIPNIR_KERNEL float curve_min(const float* curve, int np) {
  const FV inf = splat(std::numeric_limits<float>::infinity());
  FV m = inf;
  for (int k = 0; k < np; k += kVec) {
    const FV v = load(curve + k);
    m = minv(m, v > kNegInf ? v : inf);
  }
  return -lane_max(-m);
}

// Stage 4: one output row's scan along x: every searched pixel's curve (kept for the row, with a
// -inf sentinel either side) and best disparity, and the best score each right pixel gets over
// every left pixel and disparity (for the left-right check).
template <CorrelationCost kCost, bool kAdvance, int kFixedNp>
SLEIPNIR_SIMD_CLONES void scan_row(BandScratch& b, const Search& s) {
  const int r = s.radius, w = s.width, dmin = s.dmin, nd = s.nd, x_first = s.x_first, x_last = s.x_last;
  const int np = kFixedNp > 0 ? kFixedNp : s.nd_padded;  // a constant for short curves: loops unrolled
  float* const column = b.column.data();
  const auto col_at = [column, np](int c) __attribute__((always_inline)) {
    return column + std::size_t(c) * std::size_t(np);
  };
  // The right view at x - dmin - k is reversed index w - 1 - x + dmin + k.
  const auto step_at = [&b, w, dmin](int c) __attribute__((always_inline)) {
    const std::size_t j = std::size_t(w - 1 - c + dmin);
    return ColumnStep{b.l_in[std::size_t(c)], b.l_out[std::size_t(c)], b.r_in_rev.data() + j, b.r_out_rev.data() + j};
  };
  std::fill(b.box.begin(), b.box.end(), 0.0f);
  std::conditional_t<(kFixedNp > 0), BoxInRegisters<std::max(kFixedNp, kVec)>, BoxInMemory> box{};
  if constexpr (kFixedNp == 0) box.p = b.box.data();
  std::fill(b.right_best_score.begin(), b.right_best_score.end(), kNegInf);
  for (int c = 0; c < 2 * r; ++c) {
    if constexpr (kAdvance) update_column<kCost, true>(col_at(c), step_at(c), np);
    const float* col = col_at(c);
    for (int k = 0; k < np; k += kVec) box.set(k, box.get(k) + load(col + k));
  }
  BandScratch::Peak* const peaks = b.peaks.data();
  const float* const nvar_l = b.nvar_l.data();
  const float bland_nvar = s.bland_nvar;
  const auto pixel = [&]<bool kMasked>(int x) __attribute__((always_inline)) {
    const int k_max = std::min(nd - 1, x - r - dmin);  // the right window must lie inside the image
    const std::size_t j = std::size_t(w - 1 - x + dmin);
    const float* col_out = x - r - 1 >= 0 ? col_at(x - r - 1) : b.zeros.data();
    const LaneBest lanes = score_curve<kCost, kAdvance, kMasked>(
        box, col_at(x + r), step_at(x + r), col_out, b.a_rev.data() + j, b.b_rev.data() + j, b.sum_l[std::size_t(x)],
        b.inv_spread_l[std::size_t(x)], k_max, b.curve_of(x, np), b.right_best_score.data() + j, np);
    // The best: the highest score, the smallest disparity among equals (not looked for in a bland
    // window, which is rejected; its scores still count for the right view).
    BandScratch::Peak& peak = peaks[x];
    peak.k = -1;
    if (k_max < 0 || (nvar_l[x] < bland_nvar && x >= x_first)) return;
    const float q1 = lane_max(lanes.score);
    if (!(q1 > kNegInf)) return;
    peak.k = lane_min(lanes.score == q1 ? lanes.k : splat(std::int32_t{1 << 30}));
    peak.best = q1;
  };
  // Masked: the left strip (the range does not fit) and disparity lanes past num_disparities.
  const int x_unmasked = nd == np ? std::max(r, x_first) : x_last + 1;
  for (int x = r; x < std::min(x_unmasked, x_last + 1); ++x) pixel.template operator()<true>(x);
  for (int x = x_unmasked; x <= x_last; ++x) pixel.template operator()<false>(x);
}

template <CorrelationCost kCost, bool kAdvance>
void scan_row(BandScratch& b, const Search& s) {
  switch (s.nd_padded) {
    case kLanes: scan_row<kCost, kAdvance, kLanes>(b, s); break;
    case 2 * kLanes: scan_row<kCost, kAdvance, 2 * kLanes>(b, s); break;
    case 3 * kLanes: scan_row<kCost, kAdvance, 3 * kLanes>(b, s); break;
    case 4 * kLanes: scan_row<kCost, kAdvance, 4 * kLanes>(b, s); break;
    default: scan_row<kCost, kAdvance, 0>(b, s); break;
  }
}

template <CorrelationCost kCost>
void scan_row(BandScratch& b, const Search& s, bool advance) {
  if (advance) {
    scan_row<kCost, true>(b, s);
  } else {
    scan_row<kCost, false>(b, s);
  }
}

// Stage 5: one row's decisions, cheapest first: unsearched, bland, left-right (the right pixel's
// best match over all left pixels is no better than the best along this match's diagonal x + i,
// k + i, |i| <= tolerance), confidence (the competing peak), subpixel disparity.
template <CorrelationCost kCost, int kFixedNp>
SLEIPNIR_SIMD_CLONES void decide_row(BandScratch& b, const Search& s, const DenseStereoOptions& o, int y,
                                     DisparityImage& out, DenseStereoStats& stats) {
  constexpr bool kZncc = kCost == CorrelationCost::kZncc;
  float* const disp = out.disparity.ptr<float>(y);
  float* const conf = out.confidence.ptr<float>(y);
  const int r = s.radius, w = s.width, dmin = s.dmin, nd = s.nd, lr = s.lr_tolerance, x_first = s.x_first;
  const int np = kFixedNp > 0 ? kFixedNp : s.nd_padded;
  const bool subpixel = o.subpixel, left_strip = o.left_strip;
  const float bland_nvar = s.bland_nvar, min_conf = float(o.min_confidence), inv_n = 1.0f / float(s.n);
  const float* const right_best = b.right_best_score.data() + (w - 1 + dmin);  // [k - x]: right pixel x - dmin - k
  const BandScratch::Peak* const peaks = b.peaks.data();
  const float* const nvar_l = b.nvar_l.data();
  int unsearched = r + (w - 1 - s.x_last), bland = 0, low_confidence = 0, left_right = 0, valid = 0;
  // Scores to costs: ZNCC 1 - rho, SAD the mean absolute difference (correlation_confidence's
  // costs; the parabola is the same in either).
  const auto cost = [inv_n](float q) __attribute__((always_inline)) { return kZncc ? 1.0f - q : -q * inv_n; };
  // A pixel with a best disparity k and a textured window: left-right, confidence, subpixel.
  const auto decide = [&](int x, int k, float best) __attribute__((always_inline)) {
    const float* const curve = b.curve_of(x, np);
    if (lr >= 0) {
      // Neighbours outside the scanned pixels are -inf curves, and k +- 1 reach a sentinel at most.
      float diagonal = best;
      if (lr == 1) {
        diagonal = std::max({diagonal, b.curve_of(x - 1, np)[k - 1], b.curve_of(x + 1, np)[k + 1]});
      } else {
        for (int i = std::max({-lr, -x, -1 - k}); i <= std::min({lr, w - 1 - x, np - k}); ++i)
          diagonal = std::max(diagonal, b.curve_of(x + i, np)[k + i]);
      }
      if (!(diagonal >= right_best[k - x])) {
        ++left_right;
        return;
      }
    }
    const float q2 = competing_peak(curve, k, np);
    const float c1 = cost(best), c2 = cost(q2 > kNegInf ? q2 : curve_min(curve, np));
    // correlation_confidence(c1, c2), both finite here
    float c;
    if constexpr (kZncc) {
      c = std::min(1.0f, std::max(0.0f, c2 - c1) * 0.5f);
    } else {
      c = std::min(1.0f, c2 > 0.0f ? std::max(0.0f, c2 - c1) / c2 : 0.0f);
    }
    conf[x] = c;
    if (c < min_conf) {
      ++low_confidence;
      return;
    }
    float sub = 0.0f;
    const float below = curve[k - 1], above = curve[k + 1];  // -inf at the ends (sentinels, masked lanes)
    if (subpixel && k + 1 < nd && below > kNegInf && above > kNegInf) sub = parabola_offset(cost(below), c1, cost(above));
    disp[x] = float(dmin + k) + sub;
    ++valid;
  };
  // The left strip, where the whole range does not fit: searched over the disparities that do
  // (options.left_strip), unless the best lies on the truncated end (the match may lie beyond).
  const int x_main = std::min(std::max(r, x_first), s.x_last + 1);
  for (int x = r; x < x_main; ++x) {
    const int k = peaks[x].k;
    if (k < 0 || !left_strip || x - r - dmin < 2 || k >= x - r - dmin) {
      ++unsearched;
    } else if (nvar_l[x] < bland_nvar) {
      ++bland;
    } else {
      decide(x, k, peaks[x].best);
    }
  }
  // Past the strip scan_row looked for no best disparity in a bland window.
  for (int x = x_main; x <= s.x_last; ++x) {
    const int k = peaks[x].k;
    if (k >= 0) {
      decide(x, k, peaks[x].best);
    } else if (nvar_l[x] < bland_nvar) {
      ++bland;
    } else {
      ++unsearched;
    }
  }
  stats.unsearched += unsearched;
  stats.bland += bland;
  stats.low_confidence += low_confidence;
  stats.left_right += left_right;
  stats.valid += valid;
}

template <CorrelationCost kCost>
void decide_row(BandScratch& b, const Search& s, const DenseStereoOptions& o, int y, DisparityImage& out,
                DenseStereoStats& stats) {
  switch (s.nd_padded) {
    case kLanes: decide_row<kCost, kLanes>(b, s, o, y, out, stats); break;
    case 2 * kLanes: decide_row<kCost, 2 * kLanes>(b, s, o, y, out, stats); break;
    case 3 * kLanes: decide_row<kCost, 3 * kLanes>(b, s, o, y, out, stats); break;
    case 4 * kLanes: decide_row<kCost, 4 * kLanes>(b, s, o, y, out, stats); break;
    default: decide_row<kCost, 0>(b, s, o, y, out, stats); break;
  }
}

// Rows [y0, y1) of the output, all inside [radius, height - radius).
template <CorrelationCost kCost>
void match_band(const cv::Mat& left, const cv::Mat& right, const Search& s, const DenseStereoOptions& o, int y0,
                int y1, DisparityImage& out, DenseStereoStats& stats) {
  BandScratch& b = band_scratch();
  resize_scratch(b, s);
  const int r = s.radius, np = s.nd_padded, w = s.width;
  // The window of the band's first row, summed from scratch.
  std::fill(b.l_out.begin(), b.l_out.end(), 0.0f);
  std::fill(b.r_out_rev.begin(), b.r_out_rev.end(), 0.0f);
  for (int yy = y0 - r; yy <= y0 + r; ++yy) {
    load_row(left, right, yy, s, b.l_in, b.r_in_rev);
    advance_moments(b, s, b.r_in_rev, b.r_out_rev, 0.0f);
    for (int c = 0; c < w; ++c) {
      const std::size_t j = std::size_t(w - 1 - c + s.dmin);
      update_column<kCost, false>(b.column.data() + std::size_t(c) * std::size_t(np),
                                  ColumnStep{b.l_in[std::size_t(c)], 0.0f, b.r_in_rev.data() + j, nullptr}, np);
    }
  }
  for (int y = y0; y < y1; ++y) {
    const bool advance = y > y0;
    if (advance) {
      load_row(left, right, y + r, s, b.l_in, b.r_in_rev);
      load_row(left, right, y - r - 1, s, b.l_out, b.r_out_rev);
      advance_moments(b, s, b.r_in_rev, b.r_out_rev, 1.0f);
    }
    row_moments(b, s);
    scan_row<kCost>(b, s, advance);
    decide_row<kCost>(b, s, o, y, out, stats);
  }
}

}  // namespace

const std::vector<std::pair<std::string, CorrelationCost>>& correlation_cost_words() {
  static const std::vector<std::pair<std::string, CorrelationCost>> words{{"sad", CorrelationCost::kSad},
                                                                         {"zncc", CorrelationCost::kZncc}};
  return words;
}

const core::ParamTable<DenseStereoOptions>& DenseStereoOptions::params() {
  using O = DenseStereoOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(cost), "window comparison: sad (mean absolute difference) or zncc", correlation_cost_words())
          .add(SLEIPNIR_PARAM(min_disparity_px), "px", 0, 1024, "smallest disparity searched")
          .add(SLEIPNIR_PARAM(num_disparities), "", 2, 1024, "number of disparities searched")
          .add(SLEIPNIR_PARAM(window_px), "px", 3, 51, "correlation window side (odd)")
          .add(SLEIPNIR_PARAM(texture_min_grey), "grey", 0.0, 100.0,
               "windows with a grey-level standard deviation below this are bland and left unknown")
          .add(SLEIPNIR_PARAM(min_confidence), "", 0.0, 1.0,
               "matches whose confidence (best minus competing correlation peak) is below this are left unknown")
          .add(SLEIPNIR_PARAM(left_strip),
               "search the image's left strip over the disparities that fit there (else it stays unknown, as in StereoBM)")
          .add(SLEIPNIR_PARAM(lr_max_diff_px), "px", -1, 16, "left-right check tolerance; -1 disables it")
          .add(SLEIPNIR_PARAM(subpixel), "parabola fit through the correlation peak and its neighbours");
  return t;
}

void DenseStereoOptions::validate(const std::string& source) const {
  params().validate(*this, source);
  if (window_px % 2 == 0) {
    throw core::InputError(source, "window_px", "must be odd, got " + std::to_string(window_px));
  }
}

float correlation_confidence(float best_cost, float competing_cost, CorrelationCost cost) {
  if (!std::isfinite(best_cost) || !std::isfinite(competing_cost)) return 0.0f;
  const float diff = std::max(0.0f, competing_cost - best_cost);
  const float c = cost == CorrelationCost::kZncc ? diff / 2.0f : (competing_cost > 0.0f ? diff / competing_cost : 0.0f);
  return std::min(1.0f, c);
}

float parabola_offset(float cm, float c0, float cp) {
  const float denom = cm - 2.0f * c0 + cp;
  if (!(denom > 0.0f)) return 0.0f;
  return std::clamp(0.5f * (cm - cp) / denom, -0.5f, 0.5f);
}

DenseStereoMatcher::DenseStereoMatcher(DenseStereoOptions options) : options_(std::move(options)) {
  options_.validate();
}

DenseStereoStats DenseStereoMatcher::compute(const cv::Mat& left_in, const cv::Mat& right_in,
                                             const RectifiedStereo& geometry, DisparityImage& out) const {
  const std::string src = "DenseStereoMatcher::compute";
  check_pair(left_in, right_in, src);
  const cv::Mat left = to_grey(left_in);
  cv::Mat right;
  cv::flip(to_grey(right_in), right, 1);  // mirrored: see load_row

  Search s;
  s.width = left.cols;
  s.height = left.rows;
  s.radius = options_.window_px / 2;
  s.n = options_.window_px * options_.window_px;
  s.dmin = options_.min_disparity_px;
  s.nd = options_.num_disparities;
  s.nd_padded = (s.nd + kLanes - 1) / kLanes * kLanes;
  s.x_first = s.radius + s.dmin + s.nd - 1;
  s.x_last = s.width - s.radius - 1;
  s.rev_size = s.width + s.dmin + s.nd_padded + kLanes;
  s.lr_tolerance = options_.lr_max_diff_px;
  s.bland_nvar = float(double(s.n) * options_.texture_min_grey * options_.texture_min_grey);
  s.cost = options_.cost;

  out.geometry = geometry;
  out.disparity.create(s.height, s.width, CV_32F);
  out.disparity.setTo(DisparityImage::unknown());
  out.confidence.create(s.height, s.width, CV_32F);
  out.confidence.setTo(0.0f);

  DenseStereoStats stats;
  const int y_begin = s.radius, y_end = s.height - s.radius;
  if (y_end <= y_begin || s.x_last < s.radius) {  // smaller than one window: nothing is searched
    stats.unsearched = s.width * s.height;
    return stats;
  }
  stats.unsearched = s.width * (s.height - (y_end - y_begin));
  // Bands of rows for the threads: one on one thread (each band sums its first window from
  // scratch), else two per thread: some balance when a thread is held up, few first windows (KITTI's
  // 366 rows at four bands a thread ran 1.60x faster on 2 threads than on 1, at two 1.85x). The output
  // does not depend on the split.
  const int rows = y_end - y_begin, threads = std::max(1, cv::getNumThreads());
  const int bands = threads == 1 ? 1 : std::clamp(rows / 16, 1, 2 * threads);
  std::vector<DenseStereoStats> band_stats(static_cast<std::size_t>(bands));
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const int y0 = y_begin + rows * i / bands, y1 = y_begin + rows * (i + 1) / bands;
      if (s.cost == CorrelationCost::kZncc) {
        match_band<CorrelationCost::kZncc>(left, right, s, options_, y0, y1, out, band_stats[std::size_t(i)]);
      } else {
        match_band<CorrelationCost::kSad>(left, right, s, options_, y0, y1, out, band_stats[std::size_t(i)]);
      }
    }
  });
  for (const auto& b : band_stats) {
    stats.valid += b.valid;
    stats.bland += b.bland;
    stats.low_confidence += b.low_confidence;
    stats.left_right += b.left_right;
    stats.unsearched += b.unsearched;
  }
  return stats;
}

}  // namespace sleipnir::perception
