#include "sleipnir/sim/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "cpu_features.hpp"
#include "frame_pool.hpp"
#include "mip_texture.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::sim {

namespace {

constexpr int kTile = 16;  // obstacle culling tiles, pixels
constexpr double kNear_m = 0.05;

Eigen::Matrix3d rotation_zyx(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Standard normal deviate from a 64-bit hash: the sum of four 16-bit uniforms (Irwin-Hall), rescaled.
// The sum is formed in integers, two halves at a time (exact, as the float sum of the four was).
inline float gaussian_from_hash(std::uint64_t h) {
  const std::uint64_t pairs = (h & 0x0000FFFF0000FFFFull) + ((h >> 16) & 0x0000FFFF0000FFFFull);
  const float s = float(std::uint32_t(pairs) + std::uint32_t(pairs >> 32));
  return (s * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

// max(x, 0) and min(x, 255) as the SSE/AVX instructions do them (the second operand when the
// comparison fails, so NaN gives 0): the scalar and the vector exposure agree on every input.
inline float max0(float x) { return x > 0.0f ? x : 0.0f; }
inline float min255(float x) { return x < 255.0f ? x : 255.0f; }

// Grey levels of one row: gain times radiance, then (when `noisy`) read and shot noise drawn from
// the counter key0 + u, rounded and clamped to [0, 255].
inline std::uint8_t expose(float radiance, std::uint64_t key, float gain, float read2, float shot, bool noisy) {
  float dn = gain * radiance;
  if (noisy) dn += std::sqrt(read2 + shot * max0(dn)) * gaussian_from_hash(detail::mix64(key));
  return std::uint8_t(int(min255(max0(dn + 0.5f))));
}

void expose_row_scalar(const float* radiance, int count, std::uint64_t key0, float gain, float read2, float shot,
                       bool noisy, std::uint8_t* out) {
  for (int u = 0; u < count; ++u) out[u] = expose(radiance[u], key0 + std::uint64_t(u), gain, read2, shot, noisy);
}

#if SLEIPNIR_SIM_X86

// a * b mod 2^64 in each 64-bit lane, from 32-bit products.
SLEIPNIR_AVX2 __m256i mul64(__m256i a, __m256i b) {
  const __m256i lo = _mm256_mul_epu32(a, b);
  const __m256i cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), b),
                                         _mm256_mul_epu32(a, _mm256_srli_epi64(b, 32)));
  return _mm256_add_epi64(lo, _mm256_slli_epi64(cross, 32));
}

// detail::mix64 in four lanes.
SLEIPNIR_AVX2 __m256i mix64x4(__m256i x) {
  x = _mm256_add_epi64(x, _mm256_set1_epi64x(std::int64_t(0x9E3779B97F4A7C15ull)));
  x = mul64(_mm256_xor_si256(x, _mm256_srli_epi64(x, 30)), _mm256_set1_epi64x(std::int64_t(0xBF58476D1CE4E5B9ull)));
  x = mul64(_mm256_xor_si256(x, _mm256_srli_epi64(x, 27)), _mm256_set1_epi64x(std::int64_t(0x94D049BB133111EBull)));
  return _mm256_xor_si256(x, _mm256_srli_epi64(x, 31));
}

// The Irwin-Hall sum of gaussian_from_hash() in four lanes, as 32-bit integers in the low half.
SLEIPNIR_AVX2 __m128i irwin_hall_sum(__m256i h) {
  const __m256i mask = _mm256_set1_epi64x(0x0000FFFF0000FFFFll);
  const __m256i pairs = _mm256_add_epi64(_mm256_and_si256(h, mask), _mm256_and_si256(_mm256_srli_epi64(h, 16), mask));
  const __m256i sums = _mm256_add_epi32(pairs, _mm256_srli_epi64(pairs, 32));  // lane sum in the low 32 bits
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(sums, _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6)));
}

// expose() for eight pixels at a time: the same operations in the same order (no FMA), so the same bytes.
[[gnu::target("avx2")]] void expose_row_avx2(const float* radiance, int count, std::uint64_t key0, float gain,
                                             float read2, float shot, bool noisy, std::uint8_t* out) {
  const __m256 g = _mm256_set1_ps(gain), r2 = _mm256_set1_ps(read2), sh = _mm256_set1_ps(shot);
  const __m256 zero = _mm256_setzero_ps(), half = _mm256_set1_ps(0.5f), top = _mm256_set1_ps(255.0f);
  const __m256 inv = _mm256_set1_ps(1.0f / 65536.0f), two = _mm256_set1_ps(2.0f), sqrt3 = _mm256_set1_ps(1.7320508f);
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3), four = _mm256_set1_epi64x(4);
  int u = 0;
  for (; u + 8 <= count; u += 8) {
    __m256 dn = _mm256_mul_ps(g, _mm256_loadu_ps(radiance + u));
    if (noisy) {
      const __m256i k0 = _mm256_add_epi64(_mm256_set1_epi64x(std::int64_t(key0 + std::uint64_t(u))), lane);
      const __m128i s0 = irwin_hall_sum(mix64x4(k0));
      const __m128i s1 = irwin_hall_sum(mix64x4(_mm256_add_epi64(k0, four)));
      const __m256 s = _mm256_cvtepi32_ps(_mm256_set_m128i(s1, s0));
      const __m256 gauss = _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(s, inv), two), sqrt3);
      const __m256 sigma = _mm256_sqrt_ps(_mm256_add_ps(r2, _mm256_mul_ps(sh, _mm256_max_ps(dn, zero))));
      dn = _mm256_add_ps(dn, _mm256_mul_ps(sigma, gauss));
    }
    const __m256 level = _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(dn, half), zero), top);
    const __m256i i32 = _mm256_cvttps_epi32(level);
    const __m128i u16 = _mm_packus_epi32(_mm256_castsi256_si128(i32), _mm256_extracti128_si256(i32, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + u), _mm_packus_epi16(u16, u16));
  }
  expose_row_scalar(radiance + u, count - u, key0 + std::uint64_t(u), gain, read2, shot, noisy, out + u);
}
#endif

void expose_row(const float* radiance, int count, std::uint64_t key0, float gain, float read2, float shot, bool noisy,
                std::uint8_t* out) {
#if SLEIPNIR_SIM_X86
  if (detail::has_avx2()) {
    expose_row_avx2(radiance, count, key0, gain, read2, shot, noisy, out);
    return;
  }
#endif
  expose_row_scalar(radiance, count, key0, gain, read2, shot, noisy, out);
}

}  // namespace

const core::ParamTable<MountOptions>& MountOptions::params() {
  using O = MountOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(x_m), "m", -5.0, 5.0, "reference camera forward of the body origin (rear axle)")
          .add(SLEIPNIR_PARAM(y_m), "m", -3.0, 3.0, "reference camera left of the body origin")
          .add(SLEIPNIR_PARAM(height_m), "m", 0.1, 5.0, "reference camera above the ground")
          .add(SLEIPNIR_PARAM(pitch_rad), "rad", -1.0, 1.0, "optical axis below the horizon (positive looks down)")
          .add(SLEIPNIR_PARAM(yaw_rad), "rad", -3.2, 3.2, "optical axis left of body x")
          .add(SLEIPNIR_PARAM(roll_rad), "rad", -1.0, 1.0, "rotation about the optical axis");
  return t;
}

const core::ParamTable<StereoCameraOptions>& StereoCameraOptions::params() {
  using O = StereoCameraOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(layout), "mirror_box: one frame, upper/lower views; pair: two cameras",
               {"mirror_box", "pair"})
          .add(SLEIPNIR_PARAM(width_px), "px", 16, 8192, "sensor frame width (each camera for a pair)")
          .add(SLEIPNIR_PARAM(height_px), "px", 16, 8192,
               "sensor frame height (even for the mirror box; each camera for a pair)")
          .add(SLEIPNIR_PARAM(focal_px), "px", 10.0, 20000.0, "focal length of each (virtual) view")
          .add(SLEIPNIR_PARAM(baseline_m), "m", 0.01, 5.0,
               "distance between the two (virtual) cameras' centres")
          .nest(SLEIPNIR_PARAM(mount))
          .add(SLEIPNIR_PARAM(exposure_ev), "EV", -8.0, 8.0,
               "exposure in stops relative to lit ground at exposure_target_dn")
          .add(SLEIPNIR_PARAM(exposure_target_dn), "DN", 1.0, 255.0,
               "grey level of sunlit ground of mean albedo at 0 EV")
          .add(SLEIPNIR_PARAM(read_noise_dn), "DN", 0.0, 50.0, "Gaussian read noise (std)")
          .add(SLEIPNIR_PARAM(full_well_e), "e-", 0.0, 1e7,
               "electrons at full scale, for photon shot noise (0 = none)")
          .add(SLEIPNIR_PARAM(seed), "", 0, 2147483647, "sensor noise seed")
          .add(SLEIPNIR_PARAM(threads), "", 1, 256, "render threads")
          .nest(SLEIPNIR_PARAM(optics));
  return t;
}

struct StereoRenderer::View {
  Eigen::Vector3d origin;
  Eigen::Matrix3d enu_from_camera;  // columns: camera x (right), y (down), z (forward) in ENU
  int w = 0, h = 0;
  double f = 0, cx = 0, cy = 0;
};

StereoRenderer::StereoRenderer(StereoCameraOptions options) : opt_(std::move(options)) {
  StereoCameraOptions::params().validate(opt_, "camera");
  MountOptions::params().validate(opt_.mount, "camera", "mount");
  if (opt_.layout != "mirror_box" && opt_.layout != "pair") {
    throw core::InputError("camera", "", "'layout' = '" + opt_.layout + "' is not one of: mirror_box, pair");
  }
  mirror_ = opt_.layout == "mirror_box";
  if (mirror_ && opt_.height_px % 2 != 0) {
    throw core::InputError("camera", "", "'height_px' = " + std::to_string(opt_.height_px) +
                                             " must be even for the mirror box (two halves)");
  }
  view_w_ = opt_.width_px;
  view_h_ = mirror_ ? opt_.height_px / 2 : opt_.height_px;
  MirrorBoxOptics::params().validate(opt_.optics, "camera", "optics");
  if (!opt_.optics.ideal()) {
    if (!mirror_) throw core::InputError("camera", "optics", "lens and mirror optics are modelled for the mirror box only");
    optics_ = true;
    warp_ = OpticsWarp::build(opt_.optics, opt_.focal_px, view_w_, view_h_);
    // The frame's halves are the raw views mirrored: upper left-right, lower both ways. Remapping
    // through mirrored maps writes them in place, the same pixels as a remap then a flip.
    for (int c = 0; c < 2; ++c) {
      cv::flip(warp_.map_x[c], frame_map_x_[c], c == 0 ? 1 : -1);
      cv::flip(warp_.map_y[c], frame_map_y_[c], c == 0 ? 1 : -1);
    }
  }
}

perception::RectifiedStereo StereoRenderer::geometry() const {
  perception::RectifiedStereo g;
  const double cx = 0.5 * (view_w_ - 1), cy = 0.5 * (view_h_ - 1);
  g.fx_px = g.fy_px = opt_.focal_px;
  g.baseline_m = opt_.baseline_m;
  if (mirror_) {  // transposed upper view: rows of the rectified image are columns of the view
    g.width_px = view_h_;
    g.height_px = view_w_;
    g.cx_px = cy;
    g.cy_px = cx;
  } else {
    g.width_px = view_w_;
    g.height_px = view_h_;
    g.cx_px = cx;
    g.cy_px = cy;
  }
  return g;
}

// One obstacle's visible pixels in the ideal reference view, gathered by one thread.
struct StereoRenderer::BoxStats {
  int u0 = INT32_MAX, u1 = -1, v0 = INT32_MAX, v1 = -1;
  std::vector<float> depths;
};

// Where render_view() puts one view; empty Mats are not written. The view is rendered with the
// optics margin on every side: `image` is all of it, the others the ideal view inside it.
struct StereoRenderer::ViewTargets {
  int margin_px = 0;
  cv::Mat image;              // h x w as rendered (margin included), for the optics warp
  cv::Mat mirrored;           // the frame's half: the view flipped by `flip_code` (no margin)
  int flip_code = 1;          // 1: left-right (upper view), -1: both (lower view)
  cv::Mat view;               // the ideal view: as rendered (pair) or transposed (mirror box)
  cv::Mat disparity, labels;  // beside `view` (reference only)
  bool transpose = false;
  float fb = 0.0f;            // f * B for the disparity
  std::vector<BoxStats>* boxes = nullptr;  // threads x obstacles (reference only)
};

void StereoRenderer::render_view(const World& world, const View& view, ViewTargets& targets,
                                 std::uint64_t noise_key) const {
  // Cull obstacles per tile: project each one's bounding box; tiles keep the indices they may see.
  const int tiles_x = (view.w + kTile - 1) / kTile, tiles_y = (view.h + kTile - 1) / kTile;
  std::vector<std::vector<int>> tile_lists(std::size_t(tiles_x) * tiles_y);
  const Eigen::Matrix3d camera_from_enu = view.enu_from_camera.transpose();
  const auto& obstacles = world.obstacles();
  for (int i = 0; i < int(obstacles.size()); ++i) {
    const Obstacle& ob = obstacles[i];
    const double z0 = world.base_height_m(i) - 0.15, z1 = world.base_height_m(i) + ob.height_m + 0.01;
    double u0 = 1e30, u1 = -1e30, v0 = 1e30, v1 = -1e30;
    int behind = 0;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p(ob.east_m + ((c & 1) ? 1 : -1) * (ob.radius_m + 0.01),
                              ob.north_m + ((c & 2) ? 1 : -1) * (ob.radius_m + 0.01), (c & 4) ? z1 : z0);
      const Eigen::Vector3d q = camera_from_enu * (p - view.origin);
      if (q.z() < kNear_m) {
        ++behind;
        continue;
      }
      const double u = view.f * q.x() / q.z() + view.cx, v = view.f * q.y() / q.z() + view.cy;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
    if (behind == 8) continue;
    if (behind > 0) {  // straddles the camera plane: every tile may see it
      u0 = v0 = -1e30;
      u1 = v1 = 1e30;
    }
    const int tx0 = std::max(0, int(std::floor((u0 - 2) / kTile))), tx1 = std::min(tiles_x - 1, int(std::floor((u1 + 2) / kTile)));
    const int ty0 = std::max(0, int(std::floor((v0 - 2) / kTile))), ty1 = std::min(tiles_y - 1, int(std::floor((v1 + 2) / kTile)));
    for (int ty = ty0; ty <= ty1; ++ty) {
      for (int tx = tx0; tx <= tx1; ++tx) tile_lists[std::size_t(ty) * tiles_x + tx].push_back(i);
    }
  }

  // Exposure: sunlit flat ground of mean albedo maps to the target grey level.
  const WorldOptions& wo = world.options();
  const double lit_ground = wo.terrain.albedo * (wo.ambient + std::max(std::sin(wo.sun_elevation_rad), 0.0));
  const float gain = float(opt_.exposure_target_dn * std::exp2(opt_.exposure_ev) / std::max(lit_ground, 1e-3));
  const float read2 = float(opt_.read_noise_dn * opt_.read_noise_dn);
  const float shot = opt_.full_well_e > 0.0 ? float(255.0 / opt_.full_well_e) : 0.0f;
  const bool noisy = read2 > 0.0f || shot > 0.0f;

  const TextureFilter filter = mirror_ ? TextureFilter::kAlongView : TextureFilter::kBalanced;
  const Eigen::Vector3d step = view.enu_from_camera.col(0) / view.f;
  const double pixel_angle = 1.0 / view.f;
  const int m = targets.margin_px;
  const int n_obstacles = int(obstacles.size());
  // Rows go out in bands of kBand: the transposed outputs are written a band's block at a time
  // (cv::transpose), not a column of scattered stores per row. Bands start at multiples of kBand
  // whatever the thread count, and a band's rows bound each other's ground search (from its
  // bottom row up, World::trace_row), so the frame is the same for any number of threads.
  constexpr int kBand = 16;
  const bool bound_rows = world.rows_bound_each_other(view.enu_from_camera.col(1));
  auto rows = [&](int r0, int r1, BoxStats* boxes) {
    std::vector<RaySample> samples(std::size_t(view.w));
    std::vector<float> radiance(std::size_t(view.w));
    std::vector<double> clear_below(bound_rows ? std::size_t(view.w) : 0), clear_here(clear_below.size());
    cv::Mat dn_band(kBand, view.w, CV_8UC1), d_band, l_band;
    if (!targets.disparity.empty()) d_band.create(kBand, view.w, CV_32FC1);
    if (!targets.labels.empty()) l_band.create(kBand, view.w, CV_32SC1);
    for (int b0 = r0; b0 < r1; b0 += kBand) {
      const int b1 = std::min(r1, b0 + kBand);
      for (int v = b1 - 1; v >= b0; --v) {  // bottom up: on rolling ground each row starts where the one below met it
        const Eigen::Vector3d row0 = view.enu_from_camera.col(2) +
                                     view.enu_from_camera.col(1) * ((v - view.cy) / view.f) - step * view.cx;
        // Camera z component of each ray 1: t is depth Z.
        const double* from = bound_rows && v < b1 - 1 ? clear_below.data() : nullptr;
        world.trace_row(view.origin, row0, step, view.w, pixel_angle, &tile_lists[std::size_t(v / kTile) * tiles_x],
                        kTile, filter, samples.data(), from, bound_rows ? clear_here.data() : nullptr);
        if (bound_rows) std::swap(clear_below, clear_here);
        std::uint8_t* out = dn_band.ptr<std::uint8_t>(v - b0);
        for (int u = 0; u < view.w; ++u) radiance[std::size_t(u)] = samples[std::size_t(u)].radiance;
        expose_row(radiance.data(), view.w, noise_key + std::uint64_t(v) * std::uint64_t(view.w), gain, read2, shot,
                   noisy, out);
        if (!targets.image.empty()) std::copy(out, out + view.w, targets.image.ptr<std::uint8_t>(v));
        if (!targets.mirrored.empty()) {  // no margin here
          std::uint8_t* dst = targets.mirrored.ptr<std::uint8_t>(targets.flip_code == 1 ? v : view.h - 1 - v);
          std::reverse_copy(out, out + view.w, dst);
        }
        if (!d_band.empty()) {  // d = f * B / Z, NaN for the sky
          float* d = d_band.ptr<float>(v - b0);
          for (int u = 0; u < view.w; ++u) {
            const float z = samples[std::size_t(u)].t;
            d[u] = std::isfinite(z) ? targets.fb / z : perception::DisparityImage::unknown();
          }
        }
        if (!l_band.empty()) {
          int* l = l_band.ptr<int>(v - b0);
          for (int u = 0; u < view.w; ++u) l[u] = samples[std::size_t(u)].obstacle;
        }
        if (boxes && v >= m && v < view.h - m) {  // in the ideal view's pixels
          for (int u = m; u < view.w - m; ++u) {
            const RaySample& s = samples[std::size_t(u)];
            if (s.obstacle < 0 || s.obstacle >= n_obstacles) continue;
            const int x = targets.transpose ? v - m : u - m, y = targets.transpose ? u - m : v - m;
            BoxStats& bs = boxes[s.obstacle];
            bs.u0 = std::min(bs.u0, x);
            bs.u1 = std::max(bs.u1, x);
            bs.v0 = std::min(bs.v0, y);
            bs.v1 = std::max(bs.v1, y);
            bs.depths.push_back(s.t);
          }
        }
      }
      // The band's rows of the ideal view: rendered pixel (u, v) is (u - m, v - m) there, or of its transpose.
      const int i0 = std::max(b0, m), i1 = std::min(b1, view.h - m);
      if (i0 >= i1) continue;
      const cv::Rect inner(m, i0 - b0, view.w - 2 * m, i1 - i0);
      auto put = [&](const cv::Mat& band, cv::Mat& dst) {
        if (dst.empty()) return;
        if (targets.transpose) {
          cv::Mat strip = dst(cv::Rect(i0 - m, 0, i1 - i0, view.w - 2 * m));
          cv::transpose(band(inner), strip);
        } else {
          cv::Mat strip = dst.rowRange(i0 - m, i1 - m);
          band(inner).copyTo(strip);
        }
      };
      put(dn_band, targets.view);
      put(d_band, targets.disparity);
      put(l_band, targets.labels);
    }
  };

  const int threads = std::max(1, std::min(opt_.threads, view.h));
  if (targets.boxes) {
    targets.boxes->assign(std::size_t(threads) * std::size_t(n_obstacles), BoxStats{});
  }
  auto boxes_of = [&](int k) { return targets.boxes ? targets.boxes->data() + std::size_t(k) * n_obstacles : nullptr; };
  if (threads == 1) {
    rows(0, view.h, boxes_of(0));
    return;
  }
  std::vector<std::thread> pool;
  const int bands = (view.h + kBand - 1) / kBand;
  for (int k = 0; k < threads; ++k) {
    const int r0 = bands * k / threads * kBand, r1 = std::min(view.h, bands * (k + 1) / threads * kBand);
    pool.emplace_back(rows, r0, r1, boxes_of(k));
  }
  for (auto& th : pool) th.join();
}

StereoFrame StereoRenderer::render(const World& world, const VehiclePose& pose_in, double t_s,
                                   std::uint64_t frame_index, bool settle) const {
  StereoFrame out;
  out.frame_index = frame_index;
  out.pose = settle ? world.settle(pose_in.east_m, pose_in.north_m, pose_in.yaw_rad) : pose_in;
  const VehiclePose& pose = out.pose;

  const Eigen::Matrix3d enu_from_body = rotation_zyx(pose.yaw_rad, pose.pitch_rad, pose.roll_rad);
  const auto& mt = opt_.mount;
  const Eigen::Matrix3d body_from_mount = rotation_zyx(mt.yaw_rad, mt.pitch_rad, mt.roll_rad);
  Eigen::Matrix3d mount_from_camera;  // camera x right, y down, z forward in a body-aligned mount
  mount_from_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;

  View ref;
  ref.enu_from_camera = enu_from_body * body_from_mount * mount_from_camera;
  ref.origin = Eigen::Vector3d(pose.east_m, pose.north_m, pose.up_m) + enu_from_body * Eigen::Vector3d(mt.x_m, mt.y_m, mt.height_m);
  const int m = warp_.margin_px;  // 0 without optics
  ref.w = view_w_ + 2 * m;
  ref.h = view_h_ + 2 * m;
  ref.f = opt_.focal_px;
  ref.cx = 0.5 * (view_w_ - 1) + m;
  ref.cy = 0.5 * (view_h_ - 1) + m;
  View other = ref;
  // Pair: the right camera is along +x (right). Mirror box: the lower virtual camera along +y (down).
  other.origin = ref.origin + opt_.baseline_m * ref.enu_from_camera.col(mirror_ ? 1 : 0);

  const std::uint64_t key = detail::mix64(detail::mix64(std::uint64_t(opt_.seed)) ^ (frame_index * 0x9E3779B97F4A7C15ull));
  // Everything is written where it ends up: the ideal views (transposed for the mirror box), the
  // truth beside the reference, the frame's halves mirrored (or, with optics, warped from the
  // rendered views with the mirroring folded into the maps).
  const int rows = mirror_ ? view_w_ : view_h_, cols = mirror_ ? view_h_ : view_w_;
  out.left = detail::pooled_mat(rows, cols, CV_8UC1);
  out.right = detail::pooled_mat(rows, cols, CV_8UC1);
  out.truth.disparity = detail::pooled_mat(rows, cols, CV_32FC1);
  out.labels = detail::pooled_mat(rows, cols, CV_32SC1);
  if (mirror_) out.frame = detail::pooled_mat(opt_.height_px, opt_.width_px, CV_8UC1);
  std::vector<BoxStats> box_stats;
  ViewTargets ref_out, other_out;
  ref_out.view = out.left;
  other_out.view = out.right;
  ref_out.disparity = out.truth.disparity;
  ref_out.labels = out.labels;
  ref_out.transpose = other_out.transpose = mirror_;
  ref_out.margin_px = other_out.margin_px = m;
  ref_out.fb = float(opt_.focal_px * opt_.baseline_m);
  ref_out.boxes = &box_stats;
  if (mirror_ && optics_) {
    ref_out.image = detail::pooled_mat(ref.h, ref.w, CV_8UC1);
    other_out.image = detail::pooled_mat(other.h, other.w, CV_8UC1);
  } else if (mirror_) {
    ref_out.mirrored = out.frame.rowRange(0, view_h_);
    ref_out.flip_code = 1;
    other_out.mirrored = out.frame.rowRange(view_h_, 2 * view_h_);
    other_out.flip_code = -1;
  }
  render_view(world, ref, ref_out, key);
  render_view(world, other, other_out, key ^ 0xD1B54A32D192ED03ull);
  if (mirror_ && optics_) {  // the raw halves through the optics, mirrored by the maps
    cv::Mat top = out.frame.rowRange(0, view_h_), bottom = out.frame.rowRange(view_h_, 2 * view_h_);
    cv::remap(ref_out.image, top, frame_map_x_[0], frame_map_y_[0], cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::remap(other_out.image, bottom, frame_map_x_[1], frame_map_y_[1], cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  out.truth.geometry = geometry();
  out.truth.t_s = t_s;

  // Each obstacle's box in the reference view, from what each thread saw of it.
  const int n = int(world.obstacles().size());
  const int parts = n > 0 ? int(box_stats.size()) / n : 0;
  for (int i = 0; i < n; ++i) {
    BoxStats all;
    for (int k = 0; k < parts; ++k) {
      const BoxStats& p = box_stats[std::size_t(k) * n + i];
      all.u0 = std::min(all.u0, p.u0);
      all.u1 = std::max(all.u1, p.u1);
      all.v0 = std::min(all.v0, p.v0);
      all.v1 = std::max(all.v1, p.v1);
      all.depths.insert(all.depths.end(), p.depths.begin(), p.depths.end());
    }
    if (all.depths.empty()) continue;
    ObstacleImageBox b;
    b.obstacle = i;
    b.box_px = cv::Rect(all.u0, all.v0, all.u1 - all.u0 + 1, all.v1 - all.v0 + 1);
    b.visible_px = int(all.depths.size());
    const auto& ob = world.obstacles()[i];
    b.range_m = std::hypot(ob.east_m - ref.origin.x(), ob.north_m - ref.origin.y());
    auto mid = all.depths.begin() + all.depths.size() / 2;
    std::nth_element(all.depths.begin(), mid, all.depths.end());
    b.median_depth_m = *mid;
    out.boxes.push_back(b);
  }
  return out;
}

}  // namespace sleipnir::sim
