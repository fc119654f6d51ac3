#include "sleipnir/sim/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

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
  auto rows = [&](int r0, int r1, BoxStats* boxes) {
    std::vector<RaySample> samples(std::size_t(view.w));
    std::vector<std::uint8_t> dn_row(std::size_t(view.w));
    for (int v = r0; v < r1; ++v) {
      const Eigen::Vector3d row0 = view.enu_from_camera.col(2) + view.enu_from_camera.col(1) * ((v - view.cy) / view.f) -
                                   step * view.cx;
      // Camera z component of each ray 1: t is depth Z.
      world.trace_row(view.origin, row0, step, view.w, pixel_angle, &tile_lists[std::size_t(v / kTile) * tiles_x], kTile,
                      filter, samples.data());
      std::uint8_t* out = dn_row.data();
      for (int u = 0; u < view.w; ++u) {
        const RaySample& s = samples[std::size_t(u)];
        float dn = gain * s.radiance;
        if (noisy) {
          const std::uint64_t h = detail::mix64(noise_key + std::uint64_t(v) * std::uint64_t(view.w) + std::uint64_t(u));
          dn += std::sqrt(read2 + shot * std::max(dn, 0.0f)) * gaussian_from_hash(h);
        }
        out[u] = std::uint8_t(std::clamp(dn + 0.5f, 0.0f, 255.0f));
      }
      if (!targets.image.empty()) std::copy(out, out + view.w, targets.image.ptr<std::uint8_t>(v));
      if (!targets.mirrored.empty()) {  // no margin here
        std::uint8_t* dst = targets.mirrored.ptr<std::uint8_t>(targets.flip_code == 1 ? v : view.h - 1 - v);
        std::reverse_copy(out, out + view.w, dst);
      }
      if (v < m || v >= view.h - m) continue;
      // The ideal view: pixel (u, v) of the rendering is (u - m, v - m) of the view, or of its transpose.
      const int iv = v - m, u_end = view.w - m;
      if (!targets.view.empty()) {
        if (targets.transpose) {
          for (int u = m; u < u_end; ++u) targets.view.at<std::uint8_t>(u - m, iv) = out[u];
        } else {
          std::copy(out + m, out + u_end, targets.view.ptr<std::uint8_t>(iv));
        }
      }
      if (!targets.disparity.empty()) {  // d = f * B / Z, NaN for the sky
        for (int u = m; u < u_end; ++u) {
          const float z = samples[std::size_t(u)].t;
          const float d = std::isfinite(z) ? targets.fb / z : perception::DisparityImage::unknown();
          if (targets.transpose) {
            targets.disparity.at<float>(u - m, iv) = d;
          } else {
            targets.disparity.at<float>(iv, u - m) = d;
          }
        }
      }
      if (!targets.labels.empty()) {
        for (int u = m; u < u_end; ++u) {
          const int label = samples[std::size_t(u)].obstacle;
          if (targets.transpose) {
            targets.labels.at<int>(u - m, iv) = label;
          } else {
            targets.labels.at<int>(iv, u - m) = label;
          }
        }
      }
      if (boxes) {
        for (int u = m; u < u_end; ++u) {
          const RaySample& s = samples[std::size_t(u)];
          if (s.obstacle < 0 || s.obstacle >= n_obstacles) continue;
          const int x = targets.transpose ? iv : u - m, y = targets.transpose ? u - m : iv;
          BoxStats& b = boxes[s.obstacle];
          b.u0 = std::min(b.u0, x);
          b.u1 = std::max(b.u1, x);
          b.v0 = std::min(b.v0, y);
          b.v1 = std::max(b.v1, y);
          b.depths.push_back(s.t);
        }
      }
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
  for (int k = 0; k < threads; ++k) {
    const int r0 = view.h * k / threads, r1 = view.h * (k + 1) / threads;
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
