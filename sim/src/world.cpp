#include "sleipnir/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>

#include "cpu_features.hpp"
#include "mip_texture.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSunk_m = 0.1;  // solids reach this far below their base so they never float on a grade

// Trash can proportions (DARPA site visit: about 0.6 m across and 1 m tall).
constexpr double kCanBodyRadiusFraction = 0.93;  // body radius / lid radius
constexpr double kCanLidHeight_m = 0.08;
constexpr double kCanLidAlbedo = 0.38;
constexpr double kCanRibPitch_m = 0.16;  // horizontal ribs moulded into the body

// Grass and bushes (grass(), bush()) are stands of blades: upright cylinders in the stand's own
// frame (x along its yaw, z up from its base) sheared by the lean (grass leans along its length,
// a bush's stems stand straight), one in most cells of a square lattice turned kLatticeTurn from
// that frame (so that no lane between lattice rows lines up with the stand's sides, along which a
// course's route runs). Each blade lies inside its cell, so the first blade hit in a walk through
// the cells along a ray is the nearest; a cell holds one only where its blade stands wholly inside
// the stand's footprint (grass: the rectangle; a bush: the disc).
constexpr double kBladeCell_m = 0.05;
constexpr double kBladeRadius_m = 0.006;
constexpr double kBladeJitter_m = 0.5 * kBladeCell_m - kBladeRadius_m - 1e-4;  // of a blade's centre from its cell's
constexpr double kLatticeTurn = 0.41;     // rad
constexpr double kGrassLean = 0.25;       // horizontal run along the length side per metre up (14 degrees)
constexpr double kGrassShortest = 0.55;   // the shortest blade, as a fraction of the patch's height
constexpr double kGrassPresent = 0.85;    // fraction of cells with a blade
constexpr double kBushShortest = 0.7;     // a stem's height over the dome's there, at least
static_assert(kBladeJitter_m + kBladeRadius_m < 0.5 * kBladeCell_m, "a blade must lie inside its cell");

// 16 bits of a hash (detail::mix64) from bit `shift` on, as a fraction in [0, 1): the blades' positions,
// heights and shades from their cell.
inline double unit_bits(std::uint64_t h, int shift) { return double((h >> shift) & 0xFFFF) / 65536.0; }

struct Hit {
  double t = kInf;
  Eigen::Vector3d normal{0, 0, 1};
  double albedo = 0.0;
  double u_m = 0.0, v_m = 0.0;  // surface coordinates for the texture
};

// Ground hits on their way through World::trace_row(), up to kChunk of them: everything but the
// texture first, then the texture of all of them in one pass.
constexpr int kChunk = 128;
struct GroundChunk {
  int count = 0;
  int pixel[kChunk];
  double x_m[kChunk], y_m[kChunk], t[kChunk];
  double sun_cos[kChunk];  // max(0, normal . sun)
  float log2_footprint_m[kChunk];
  float texture[kChunk];
};

// log2 of the texture footprint (m) of a pixel whose across-view size is `across_m`, on a surface
// seen at cosine `cos_inc`: the long axis is across / cos, the geometric mean across / sqrt(cos).
inline float log2_footprint(double across_m, double cos_inc, TextureFilter filter) {
  const float l_across = detail::MipTexture::fast_log2(float(across_m));
  const float l_cos = detail::MipTexture::fast_log2(float(cos_inc));
  return filter == TextureFilter::kAlongView ? l_across - l_cos : l_across - 0.5f * l_cos;
}

// Entry of the ray into the vertical cylinder |xy - c| <= r, z in [z0, z1] (side or top cap).
bool hit_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double cx, double cy, double r, double z0,
                  double z1, double t_max, double& t_out, Eigen::Vector3d& n_out) {
  const double px = o.x() - cx, py = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double c = px * px + py * py - r * r;
  double t_enter = 0.0, t_exit = kInf;
  if (a > 1e-18) {
    const double b = px * d.x() + py * d.y();
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;
    const double s = std::sqrt(disc);
    t_enter = (-b - s) / a;
    t_exit = (-b + s) / a;
  } else if (c > 0.0) {
    return false;
  }
  if (t_exit <= 1e-9) return false;
  const double z_enter = o.z() + t_enter * d.z();
  if (t_enter > 1e-9 && z_enter >= z0 && z_enter <= z1) {
    if (t_enter >= t_max) return false;
    t_out = t_enter;
    n_out = {(px + t_enter * d.x()) / r, (py + t_enter * d.y()) / r, 0.0};
    return true;
  }
  // Through the top cap coming down, or the bottom cap going up (a shadow ray under a can's lid).
  const bool down = d.z() < 0.0 && o.z() > z1, up = d.z() > 0.0 && o.z() < z0;
  if (down || up) {
    const double tc = ((down ? z1 : z0) - o.z()) / d.z();
    if (tc >= std::max(t_enter, 0.0) && tc <= t_exit && tc < t_max) {
      t_out = tc;
      n_out = {0.0, 0.0, down ? 1.0 : -1.0};
      return true;
    }
  }
  return false;
}

// sin and cos for the hills, which a rolling-ground frame evaluates millions of times (the
// library's sin was two thirds of such a frame). The hills are defined with this sine: a table of
// kSineSteps samples a period, linearly interpolated (within 3e-7 of sin, 1e-7 m of height for
// 0.3 m hills). The samples come from a polynomial (the argument reduced by pi/2 in two parts,
// Cody and Waite, then Taylor terms to r^13 and r^14, truncation below 3e-14) built from + and *
// alone, so the terrain is the same function on every machine and library.
constexpr int kSineSteps = 4096;

double polynomial_sin(double x) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2Hi = 1.57079632673412561417;      // pi/2 to 33 bits: k * kPio2Hi is exact
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // pi/2 - kPio2Hi
  const double k = std::nearbyint(x * kTwoOverPi);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;
  const double r2 = r * r;
  const double s = r + r * r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362880.0 +
                   r2 * (-1.0 / 39916800.0 + r2 * (1.0 / 6227020800.0))))));
  const double c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 +
                   r2 * (-1.0 / 3628800.0 + r2 * (1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0)))))));
  switch (static_cast<long long>(k) & 3) {
    case 0: return s;
    case 1: return c;
    case 2: return -s;
    default: return -c;
  }
}

const double* sine_table() {
  static const std::vector<double> table = [] {
    std::vector<double> t(kSineSteps + 1);
    for (int j = 0; j <= kSineSteps; ++j) t[std::size_t(j)] = polynomial_sin(2.0 * std::numbers::pi * j / kSineSteps);
    return t;
  }();
  return table.data();
}

// The table at x table steps (x = angle * kSineSteps / 2 pi), for |x| < 2^62.
inline double sine_at_step(const double* table, double x) {
  long long i = static_cast<long long>(x);
  if (x < double(i)) --i;  // floor
  const double f = x - double(i);
  const double* p = table + (i & (kSineSteps - 1));
  return p[0] + f * (p[1] - p[0]);
}
inline double hill_sin(const double* table, double angle) {
  return sine_at_step(table, angle * (kSineSteps / (2.0 * std::numbers::pi)));
}
inline double hill_cos(const double* table, double angle) {  // a quarter period on
  return sine_at_step(table, angle * (kSineSteps / (2.0 * std::numbers::pi)) + kSineSteps / 4);
}

// Gentle rolling hills, |u| <= 1, and its gradient.
struct Undulation {
  double k = 0.0;
  const double* sine = sine_table();
  double value(double x, double y) const {
    return 0.6 * hill_sin(sine, k * x + 1.3) * hill_sin(sine, 0.8 * k * y + 0.4) +
           0.4 * hill_sin(sine, 1.7 * k * (0.6 * x + 0.8 * y) + 2.1);
  }
  // An upper bound of |gradient|: each term's amplitude times its wavenumber (the table's chords
  // are no steeper than the sine).
  double gradient_bound() const { return 1.44 * k; }
  Eigen::Vector2d gradient(double x, double y) const {
    const double a = k * x + 1.3, b = 0.8 * k * y + 0.4, c = 1.7 * k * (0.6 * x + 0.8 * y) + 2.1;
    const double gc = 0.4 * hill_cos(sine, c) * 1.7 * k;
    return {0.6 * k * hill_cos(sine, a) * hill_sin(sine, b) + 0.6 * gc,
            0.6 * 0.8 * k * hill_sin(sine, a) * hill_cos(sine, b) + 0.8 * gc};
  }
};

// The ground's texture in three bands: grit (4 mm - 6 cm), dirt patches (4 cm - 10 m) and large
// patches (1 m - 64 m). Generating them is most of a World's construction, so worlds with the same
// seed share them.
struct GroundTextures {
  detail::MipTexture detail, medium, large;
};

std::shared_ptr<const GroundTextures> ground_textures_uncached(std::uint64_t seed) {
  auto t = std::make_shared<GroundTextures>();
  t->detail = detail::MipTexture(256, 0.004, 1, 16, 0.3, seed * 3 + 1);
  t->medium = detail::MipTexture(1024, 0.02, 2, 512, 0.45, seed * 3 + 2);
  t->large = detail::MipTexture(256, 0.5, 2, 128, 0.5, seed * 3 + 3);
  return t;
}

std::shared_ptr<const GroundTextures> ground_textures(std::uint64_t seed) {
  static std::mutex mutex;
  static std::map<std::uint64_t, std::shared_ptr<const GroundTextures>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[seed];
  if (!slot) {
    if (cache.size() > 8) {  // a handful of seeds at a time is plenty
      cache.clear();
      return ground_textures_uncached(seed);
    }
    slot = ground_textures_uncached(seed);
  }
  return slot;
}

struct ShadowMap {
  double e0 = 0, n0 = 0, inv_cell = 1;
  int w = 0, h = 0;
  std::vector<float> lit;  // fraction of the sun's disc visible, per cell centre

  bool contains(double e, double n) const {
    const double u = (e - e0) * inv_cell, v = (n - n0) * inv_cell;
    return u >= 0.0 && v >= 0.0 && u < w - 1 && v < h - 1;
  }
  float sample(double e, double n) const {
    const double u = (e - e0) * inv_cell, v = (n - n0) * inv_cell;
    const int iu = int(u), iv = int(v);
    const float fu = float(u - iu), fv = float(v - iv);
    const float* p = &lit[std::size_t(iv) * w + iu];
    const float a = p[0] + fu * (p[1] - p[0]);
    const float b = p[w] + fu * (p[w + 1] - p[w]);
    return a + fv * (b - a);
  }
};

}  // namespace

std::string to_string(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kTrashCan: return "trash_can";
    case ObstacleKind::kRock: return "rock";
    case ObstacleKind::kBox: return "box";
    case ObstacleKind::kPost: return "post";
    case ObstacleKind::kGrass: return "grass";
    case ObstacleKind::kBush: return "bush";
  }
  return "unknown";
}

Obstacle trash_can(double east_m, double north_m) {
  Obstacle o;
  o.kind = ObstacleKind::kTrashCan;
  o.east_m = east_m;
  o.north_m = north_m;
  o.radius_m = 0.30;
  o.height_m = 1.0;
  o.albedo = 0.10;
  return o;
}

Obstacle rock(double east_m, double north_m, double radius_m, double height_m) {
  Obstacle o;
  o.kind = ObstacleKind::kRock;
  o.east_m = east_m;
  o.north_m = north_m;
  o.radius_m = radius_m;
  o.height_m = height_m;
  o.albedo = 0.22;
  return o;
}

Obstacle box(double east_m, double north_m, double length_m, double width_m, double height_m, double yaw_rad) {
  Obstacle o;
  o.kind = ObstacleKind::kBox;
  o.east_m = east_m;
  o.north_m = north_m;
  o.length_m = length_m;
  o.width_m = width_m;
  o.radius_m = 0.5 * std::hypot(length_m, width_m);
  o.height_m = height_m;
  o.yaw_rad = yaw_rad;
  o.albedo = 0.45;
  return o;
}

Obstacle post(double east_m, double north_m, double radius_m, double height_m) {
  Obstacle o;
  o.kind = ObstacleKind::kPost;
  o.east_m = east_m;
  o.north_m = north_m;
  o.radius_m = radius_m;
  o.height_m = height_m;
  o.albedo = 0.28;
  return o;
}

Obstacle grass(double east_m, double north_m, double length_m, double width_m, double height_m, double yaw_rad) {
  Obstacle o;
  o.kind = ObstacleKind::kGrass;
  o.east_m = east_m;
  o.north_m = north_m;
  o.length_m = length_m;
  o.width_m = width_m;
  // The blades lean along the length: their tips reach lean * height past the rectangle's end.
  o.radius_m = 0.5 * std::hypot(length_m + 2.0 * kGrassLean * height_m, width_m);
  o.height_m = height_m;
  o.yaw_rad = yaw_rad;
  o.albedo = 0.32;
  o.traversable = true;
  return o;
}

Obstacle bush(double east_m, double north_m, double radius_m, double height_m) {
  Obstacle o;
  o.kind = ObstacleKind::kBush;
  o.east_m = east_m;
  o.north_m = north_m;
  o.radius_m = radius_m;
  o.height_m = height_m;
  o.albedo = 0.2;
  return o;
}

const core::ParamTable<TerrainOptions>& TerrainOptions::params() {
  using O = TerrainOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(base_height_m), "m", -1000.0, 9000.0, "ground height at the ENU origin")
          .add(SLEIPNIR_PARAM(grade_east), "m/m", -0.3, 0.3, "constant slope dz/dx of the ground")
          .add(SLEIPNIR_PARAM(grade_north), "m/m", -0.3, 0.3, "constant slope dz/dy of the ground")
          .add(SLEIPNIR_PARAM(undulation_m), "m", 0.0, 2.0, "amplitude of gentle rolling hills (0 = plane)")
          .add(SLEIPNIR_PARAM(undulation_wavelength_m), "m", 5.0, 1000.0,
               "horizontal scale of the rolling hills")
          .add(SLEIPNIR_PARAM(albedo), "", 0.02, 0.95, "mean diffuse reflectance of the ground")
          .add(SLEIPNIR_PARAM(texture_contrast), "", 0.0, 1.5,
               "standard deviation of log-albedo of the ground texture (all scales together)")
          .add(SLEIPNIR_PARAM(texture_seed), "", 0, 1000000, "seed of the ground texture");
  return t;
}

const core::ParamTable<WorldOptions>& WorldOptions::params() {
  using O = WorldOptions;
  static const auto t =
      core::ParamTable<O>()
          .nest(SLEIPNIR_PARAM(terrain))
          .add(SLEIPNIR_PARAM(sun_azimuth_rad), "rad", -2.0 * std::numbers::pi, 2.0 * std::numbers::pi,
               "direction towards the sun in plan, CCW from east")
          .add(SLEIPNIR_PARAM(sun_elevation_rad), "rad", 0.0, std::numbers::pi / 2,
               "sun above the horizon; low sun casts long shadows")
          .add(SLEIPNIR_PARAM(ambient), "", 0.0, 2.0, "sky light relative to direct sun at normal incidence")
          .add(SLEIPNIR_PARAM(sky_radiance), "", 0.0, 5.0, "brightness of the sky (white in full sun = 1 + ambient)")
          .add(SLEIPNIR_PARAM(visibility_m), "m", 10.0, 10000.0, "rays beyond this see the sky (no disparity)");
  return t;
}

struct World::Impl {
  WorldOptions opt;
  std::vector<Obstacle> obstacles;
  std::vector<double> base_z;
  std::vector<double> cos_yaw, sin_yaw;
  std::vector<std::uint64_t> stand_key;  // per obstacle: the seed of a stand's (grass, bush) blades
  Eigen::Vector3d sun{0, 0, 1};
  Eigen::Vector3d plane_normal{0, 0, 1};
  std::vector<std::vector<int>> shadow_casters;  // per obstacle: the obstacles whose shadow may fall on it
  Undulation undulation;
  std::shared_ptr<const GroundTextures> tex;
  double shade_e0 = 0, shade_e1 = -1, shade_n0 = 0, shade_n1 = -1;  // union of the shadow maps
  std::vector<ShadowMap> shadows;

  double height(double x, double y) const {
    const auto& t = opt.terrain;
    double z = t.base_height_m + t.grade_east * x + t.grade_north * y;
    if (t.undulation_m > 0.0) z += t.undulation_m * undulation.value(x, y);
    return z;
  }

  Eigen::Vector3d normal(double x, double y) const {
    const auto& t = opt.terrain;
    if (t.undulation_m <= 0.0) return plane_normal;
    Eigen::Vector2d g(t.grade_east, t.grade_north);
    if (t.undulation_m > 0.0) g += t.undulation_m * undulation.gradient(x, y);
    return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
  }

  // Height of `o` above the graded plane: the a of ground_t(), the same for every ray from o.
  double above_plane(const Eigen::Vector3d& o) const {
    const auto& tr = opt.terrain;
    return o.z() - tr.base_height_m - tr.grade_east * o.x() - tr.grade_north * o.y();
  }

  double ground_t(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const { return ground_t(o, d, above_plane(o)); }

  // The first ground hit of the ray o + t d before visibility, or infinity. `t_from`: the ray is
  // known to be above the ground for every t < t_from (0: nothing known), so the search starts
  // there. `clear_to`, when given, receives how far the ray was found clear: its hit, or where
  // the search ended (infinity when it can never reach the ground).
  double ground_t(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double a, double t_from = 0.0,
                  double* clear_to = nullptr) const {
    double clear = kInf;
    const double t = ground_search(o, d, a, t_from, clear);
    if (clear_to) *clear_to = clear;
    return t;
  }

  double ground_search(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double a, double t_from,
                       double& clear) const {
    const auto& tr = opt.terrain;
    // Height of the ray above the graded plane: a + b t.
    const double b = d.z() - tr.grade_east * d.x() - tr.grade_north * d.y();
    const double amp = tr.undulation_m;
    if (amp <= 0.0) {
      if (b >= 0.0 || a <= 0.0) return kInf;
      const double t = -a / b;
      clear = t;
      return t < opt.visibility_m / d.norm() ? t : kInf;
    }
    const double t_vis = opt.visibility_m / d.norm();
    // Rolling hills lie within +-amp of the plane: march between those bounds with steps that
    // cannot pass through the surface (the height above it falls at most at `rate` per unit t),
    // then refine the bracketed crossing (Illinois regula falsi).
    if (b >= 0.0 && a >= amp) return kInf;
    const double t_lo = std::max(b < 0.0 ? std::max(0.0, (a - amp) / -b) : 0.0, t_from);
    const double t_hi = b < 0.0 ? std::min(t_vis, (a + amp) / -b) : t_vis;
    clear = t_hi;
    if (t_lo >= t_hi) return kInf;
    auto above = [&](double t) { return a + b * t - amp * undulation.value(o.x() + t * d.x(), o.y() + t * d.y()); };
    const double dxy = std::hypot(d.x(), d.y());
    const double rate = std::max(-b, 0.0) + amp * undulation.gradient_bound() * dxy;
    const double min_step = tr.undulation_wavelength_m / 64.0 / std::max(dxy, 1e-9);
    double t0 = t_lo, s0 = above(t0);
    if (s0 <= 0.0) {
      clear = t0;
      return t0 > 0.0 ? t0 : kInf;
    }
    for (int i = 0; i < 1024 && t0 < t_hi; ++i) {
      const double t1 = std::min(t0 + std::max(s0 / rate, min_step), t_hi);
      const double s1 = above(t1);
      if (s1 <= 0.0) {
        double lo = t0, hi = t1, slo = s0, shi = s1;
        int side = 0;
        for (int k = 0; k < 30 && hi - lo > 1e-7 * hi; ++k) {
          const double tm = lo + (hi - lo) * slo / (slo - shi);
          const double sm = above(tm);
          if (std::abs(sm) < 1e-6) {
            clear = tm;
            return tm;
          }
          if (sm > 0.0) {
            lo = tm;
            slo = sm;
            if (side == 1) shi *= 0.5;
            side = 1;
          } else {
            hi = tm;
            shi = sm;
            if (side == -1) slo *= 0.5;
            side = -1;
          }
        }
        clear = hi;
        return hi;
      }
      t0 = t1;
      s0 = s1;
    }
    clear = t0;
    return kInf;
  }

  // Whether a ray's ground search may start where the ray `below` it in the image (camera y + 1
  // pixel, the same column) met the ground: moving along camera-down `down_world` from a point
  // under the ground stays under it when the ground's slope along that direction is less than its
  // descent (with a margin). Then a point on the upper ray at depth t is above the ground whenever
  // the lower ray's point at depth t is (it lies t / f up along that direction from it).
  bool rows_bound_each_other(const Eigen::Vector3d& down_world) const {
    const auto& tr = opt.terrain;
    if (!(tr.undulation_m > 0.0)) return false;
    const double slope = std::hypot(tr.grade_east, tr.grade_north) + tr.undulation_m * undulation.gradient_bound();
    return -down_world.z() > 2.0 * slope * std::hypot(down_world.x(), down_world.y());
  }

  // Primary intersection with one obstacle, nearer than t_max; shading inputs in `hit`.
  bool obstacle_hit(int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit& hit) const {
    const Obstacle& ob = obstacles[i];
    const double z0 = base_z[i] - kSunk_m;
    const double top = base_z[i] + ob.height_m;
    double t = kInf;
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    switch (ob.kind) {
      case ObstacleKind::kTrashCan: {
        const double lid_r = ob.radius_m, body_r = ob.radius_m * kCanBodyRadiusFraction;
        const double lid_z = top - kCanLidHeight_m;
        bool lid = false;
        if (hit_cylinder(o, d, ob.east_m, ob.north_m, body_r, z0, lid_z, t_max, t, n)) t_max = t;
        Eigen::Vector3d nl = Eigen::Vector3d::UnitZ();
        double tl;
        if (hit_cylinder(o, d, ob.east_m, ob.north_m, lid_r, lid_z, top, t_max, tl, nl)) {
          t = tl;
          n = nl;
          lid = true;
        }
        if (!(t < kInf)) return false;
        const Eigen::Vector3d p = o + t * d;
        const double zl = p.z() - base_z[i];
        hit.u_m = std::atan2(p.y() - ob.north_m, p.x() - ob.east_m) * ob.radius_m + 17.0 * i;
        hit.v_m = zl;
        if (lid) {
          hit.albedo = kCanLidAlbedo;
        } else {
          const double rib = std::sin(2.0 * std::numbers::pi * zl / kCanRibPitch_m);
          hit.albedo = ob.albedo * (1.0 + 0.35 * rib * rib * rib);
        }
        break;
      }
      case ObstacleKind::kPost: {
        if (!hit_cylinder(o, d, ob.east_m, ob.north_m, ob.radius_m, z0, top, t_max, t, n)) return false;
        const Eigen::Vector3d p = o + t * d;
        hit.u_m = std::atan2(p.y() - ob.north_m, p.x() - ob.east_m) * ob.radius_m + 17.0 * i;
        hit.v_m = p.z();
        hit.albedo = ob.albedo;
        break;
      }
      case ObstacleKind::kBox: {
        // Slab test in the box's own frame (x along its length).
        const double c = cos_yaw[i], s = sin_yaw[i];
        const double px = o.x() - ob.east_m, py = o.y() - ob.north_m;
        const double lo[3] = {c * px + s * py, -s * px + c * py, o.z()};
        const double ld[3] = {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
        const double bmin[3] = {-0.5 * ob.length_m, -0.5 * ob.width_m, z0};
        const double bmax[3] = {0.5 * ob.length_m, 0.5 * ob.width_m, top};
        double t_in = 0.0, t_out = t_max;
        int axis = -1;
        double sign = 0.0;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(ld[k]) < 1e-15) {
            if (lo[k] < bmin[k] || lo[k] > bmax[k]) return false;
            continue;
          }
          double ta = (bmin[k] - lo[k]) / ld[k], tb = (bmax[k] - lo[k]) / ld[k];
          double sg = -1.0;
          if (ta > tb) {
            std::swap(ta, tb);
            sg = 1.0;
          }
          if (ta > t_in) {
            t_in = ta;
            axis = k;
            sign = sg;
          }
          t_out = std::min(t_out, tb);
          if (t_in > t_out) return false;
        }
        if (axis < 0 || !(t_in < t_max)) return false;
        t = t_in;
        Eigen::Vector3d nl = Eigen::Vector3d::Zero();
        nl[axis] = sign;
        n = {c * nl.x() - s * nl.y(), s * nl.x() + c * nl.y(), nl.z()};
        const double hx = lo[0] + t * ld[0], hy = lo[1] + t * ld[1], hz = lo[2] + t * ld[2];
        hit.u_m = (axis == 0 ? hy : hx) + 17.0 * i;
        hit.v_m = axis == 2 ? hy : hz;
        hit.albedo = ob.albedo;
        break;
      }
      case ObstacleKind::kGrass:
      case ObstacleKind::kBush: {
        if (!stand_hit(i, o, d, t_max, t, n, hit)) return false;
        break;
      }
      case ObstacleKind::kRock: {
        // Ellipsoid (r, r, h) centred at the base: the part above ground is the rock.
        const double r = ob.radius_m, h = ob.height_m;
        const Eigen::Vector3d p((o.x() - ob.east_m) / r, (o.y() - ob.north_m) / r, (o.z() - base_z[i]) / h);
        const Eigen::Vector3d q(d.x() / r, d.y() / r, d.z() / h);
        const double a = q.squaredNorm(), b = p.dot(q), cc = p.squaredNorm() - 1.0;
        const double disc = b * b - a * cc;
        if (disc < 0.0) return false;
        t = (-b - std::sqrt(disc)) / a;
        if (t <= 1e-9 || t >= t_max) return false;
        const Eigen::Vector3d e = p + t * q;
        n = Eigen::Vector3d(e.x() / r, e.y() / r, e.z() / h).normalized();
        const Eigen::Vector3d w = o + t * d;
        hit.u_m = w.x() + 0.7 * w.z() + 17.0 * i;
        hit.v_m = w.y() - 0.7 * w.z();
        hit.albedo = ob.albedo;
        break;
      }
    }
    hit.t = t;
    hit.normal = n;
    return true;
  }

  // A stand's (grass, bush) lean, and the box that holds it in its sheared frame: x in [-ex, ex],
  // y in [-ey, ey], z in [-kSunk_m, height].
  double stand_lean(int i) const { return obstacles[std::size_t(i)].kind == ObstacleKind::kGrass ? kGrassLean : 0.0; }
  Eigen::Vector2d stand_extent(int i) const {
    const Obstacle& ob = obstacles[std::size_t(i)];
    return ob.kind == ObstacleKind::kGrass ? Eigen::Vector2d(0.5 * ob.length_m, 0.5 * ob.width_m)
                                           : Eigen::Vector2d(ob.radius_m, ob.radius_m);
  }

  // The blade in lattice cell (iu, iv) of stand i: false when the cell has none. (x, y) is its
  // axis in the sheared frame (where it meets the base height), (u, v) in the lattice's; `h`
  // receives the cell's hash (its shade).
  struct CellBlade {
    double u, v, x, y, tall;
  };
  bool blade_in_cell(int i, int iu, int iv, CellBlade& b, std::uint64_t& h) const {
    const Obstacle& ob = obstacles[std::size_t(i)];
    h = detail::mix64(stand_key[std::size_t(i)] ^ (std::uint64_t(std::uint32_t(iu)) << 32 | std::uint32_t(iv)));
    const bool grass = ob.kind == ObstacleKind::kGrass;
    if (grass && !(unit_bits(h, 0) < kGrassPresent)) return false;
    b.u = (iu + 0.5) * kBladeCell_m + kBladeJitter_m * (2.0 * unit_bits(h, 16) - 1.0);
    b.v = (iv + 0.5) * kBladeCell_m + kBladeJitter_m * (2.0 * unit_bits(h, 32) - 1.0);
    const double ct = std::cos(kLatticeTurn), st = std::sin(kLatticeTurn);
    b.x = ct * b.u - st * b.v;
    b.y = st * b.u + ct * b.v;
    if (grass) {
      if (std::abs(b.x) > 0.5 * ob.length_m - kBladeRadius_m || std::abs(b.y) > 0.5 * ob.width_m - kBladeRadius_m) return false;
      const double shortest = kGrassShortest * ob.height_m;
      b.tall = shortest + (ob.height_m - shortest) * unit_bits(h, 48);
    } else {  // a dome of stems
      const double rho = std::hypot(b.x, b.y) / (ob.radius_m - kBladeRadius_m);
      if (rho > 1.0) return false;
      b.tall = ob.height_m * std::sqrt(1.0 - rho * rho) * (kBushShortest + (1.0 - kBushShortest) * unit_bits(h, 48));
      if (b.tall < 0.02) return false;
    }
    return true;
  }

  // The first blade of stand i (grass, bush) that the ray meets before t_max: its t, the surface
  // normal and the shading inputs. The ray is clipped to the stand's box in its sheared frame, then
  // walks through the lattice cells it crosses there (Amanatides and Woo).
  bool stand_hit(int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t_hit,
                 Eigen::Vector3d& n_out, Hit& hit) const {
    const Obstacle& ob = obstacles[std::size_t(i)];
    const double c = cos_yaw[std::size_t(i)], s = sin_yaw[std::size_t(i)], lean = stand_lean(i);
    const double px = o.x() - ob.east_m, py = o.y() - ob.north_m, pz = o.z() - base_z[std::size_t(i)];
    // The ray in the sheared frame.
    const double ox = c * px + s * py - lean * pz, oy = -s * px + c * py;
    const double dx = c * d.x() + s * d.y() - lean * d.z(), dy = -s * d.x() + c * d.y();
    const Eigen::Vector2d ext = stand_extent(i);
    const double lo[3] = {ox, oy, pz}, ld[3] = {dx, dy, d.z()};
    const double bmin[3] = {-ext.x(), -ext.y(), -kSunk_m}, bmax[3] = {ext.x(), ext.y(), ob.height_m};
    double t0 = 0.0, t1 = t_max;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(ld[k]) < 1e-15) {
        if (lo[k] < bmin[k] || lo[k] > bmax[k]) return false;
        continue;
      }
      double ta = (bmin[k] - lo[k]) / ld[k], tb = (bmax[k] - lo[k]) / ld[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 >= t1) return false;
    }
    // The ray in the lattice's frame.
    const double ct = std::cos(kLatticeTurn), st = std::sin(kLatticeTurn);
    const Eigen::Vector3d lo_l(ct * ox + st * oy, -st * ox + ct * oy, pz);
    const Eigen::Vector3d ld_l(ct * dx + st * dy, -st * dx + ct * dy, d.z());
    int iu = int(std::floor((lo_l.x() + t0 * ld_l.x()) / kBladeCell_m));
    int iv = int(std::floor((lo_l.y() + t0 * ld_l.y()) / kBladeCell_m));
    const int su = ld_l.x() > 0.0 ? 1 : -1, sv = ld_l.y() > 0.0 ? 1 : -1;
    const bool moves_u = std::abs(ld_l.x()) > 1e-15, moves_v = std::abs(ld_l.y()) > 1e-15;
    double next_u = moves_u ? ((iu + (su > 0)) * kBladeCell_m - lo_l.x()) / ld_l.x() : kInf;
    double next_v = moves_v ? ((iv + (sv > 0)) * kBladeCell_m - lo_l.y()) / ld_l.y() : kInf;
    const double step_u = moves_u ? kBladeCell_m / std::abs(ld_l.x()) : kInf;
    const double step_v = moves_v ? kBladeCell_m / std::abs(ld_l.y()) : kInf;
    // A blade whose axis the ray's plan view passes farther than its radius from is missed, side
    // and top (hit_cylinder()'s discriminant, negative): most are, so they are told at once.
    const double a = ld_l.x() * ld_l.x() + ld_l.y() * ld_l.y(), reach2 = kBladeRadius_m * kBladeRadius_m * a;
    const bool plan_test = a > 1e-18;
    for (double t_cell = t0; t_cell < t1;) {
      CellBlade b;
      std::uint64_t h;
      double tb;
      Eigen::Vector3d nb;
      const bool near = [&] {
        if (!blade_in_cell(i, iu, iv, b, h)) return false;
        const double cross = (lo_l.x() - b.u) * ld_l.y() - (lo_l.y() - b.v) * ld_l.x();
        return !plan_test || cross * cross <= reach2;
      }();
      if (near && hit_cylinder(lo_l, ld_l, b.u, b.v, kBladeRadius_m, -kSunk_m, b.tall, t1, tb, nb)) {
        // Normals go back through the lattice's turn, the shear's transpose, then the stand's yaw.
        const double nx = ct * nb.x() - st * nb.y(), ny = st * nb.x() + ct * nb.y(), nz = nb.z() - lean * nx;
        n_out = Eigen::Vector3d(c * nx - s * ny, s * nx + c * ny, nz).normalized();
        t_hit = tb;
        const double z = pz + tb * d.z();
        const double up = std::clamp(z / b.tall, 0.0, 1.0);
        hit.albedo = ob.albedo * (0.75 + 0.5 * unit_bits(detail::mix64(h), 0)) * (0.35 + 0.65 * up);  // darker at the roots
        hit.u_m = 0.37 * iu + 0.61 * iv + 17.0 * i;
        hit.v_m = z;
        return true;
      }
      if (next_u < next_v) {
        t_cell = next_u;
        next_u += step_u;
        iu += su;
      } else {
        t_cell = next_v;
        next_v += step_v;
        iv += sv;
      }
    }
    return false;
  }

  double obstacles_t(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int* which) const {
    double best = t_max;
    int best_i = -1;
    Hit h;
    for (int i = 0; i < int(obstacles.size()); ++i) {
      if (obstacle_hit(i, o, d, best, h)) {
        best = h.t;
        best_i = i;
      }
    }
    if (which) *which = best_i;
    return best_i >= 0 ? best : kInf;
  }

  float sunlight_on_ground(double e, double n) const {
    float lit = 1.0f;
    if (e < shade_e0 || e > shade_e1 || n < shade_n0 || n > shade_n1) return lit;
    for (const auto& m : shadows) {
      if (m.contains(e, n)) lit *= m.sample(e, n);
    }
    return lit;
  }

  void build_shadow_maps() {
    shadows.assign(obstacles.size(), {});
    const double elev = opt.sun_elevation_rad;
    if (elev < 0.02) return;  // sun on the horizon: no direct light anywhere
    const Eigen::Vector2d away = -Eigen::Vector2d(sun.x(), sun.y()).normalized();
    const double max_grade = std::hypot(opt.terrain.grade_east, opt.terrain.grade_north) +
                             opt.terrain.undulation_m * undulation.k * 1.7;
    for (int i = 0; i < int(obstacles.size()); ++i) {
      const Obstacle& ob = obstacles[i];
      const double slope = std::max(std::tan(elev) - max_grade, 0.05);
      const double length = std::min(ob.height_m / slope + ob.radius_m, 60.0);
      const Eigen::Vector2d c(ob.east_m, ob.north_m);
      const Eigen::Vector2d far = c + away * length;
      const double pad = ob.radius_m + 0.05;
      const double e0 = std::min(c.x(), far.x()) - pad, e1 = std::max(c.x(), far.x()) + pad;
      const double n0 = std::min(c.y(), far.y()) - pad, n1 = std::max(c.y(), far.y()) + pad;
      const double cell = std::max({0.02, (e1 - e0) / 800.0, (n1 - n0) / 800.0});  // bounded work for a low sun
      ShadowMap& m = shadows[i];
      m.e0 = e0;
      m.n0 = n0;
      m.inv_cell = 1.0 / cell;
      m.w = int(std::ceil((e1 - e0) / cell)) + 2;
      m.h = int(std::ceil((n1 - n0) / cell)) + 2;
      m.lit.assign(std::size_t(m.w) * m.h, 1.0f);
      const bool first = shade_e1 < shade_e0;
      shade_e0 = first ? e0 : std::min(shade_e0, e0);
      shade_n0 = first ? n0 : std::min(shade_n0, n0);
      shade_e1 = first ? e0 + m.w * cell : std::max(shade_e1, e0 + m.w * cell);
      shade_n1 = first ? n0 + m.h * cell : std::max(shade_n1, n0 + m.h * cell);
      Hit h;
      for (int y = 0; y < m.h; ++y) {
        for (int x = 0; x < m.w; ++x) {
          int blocked = 0;
          for (int s = 0; s < 4; ++s) {  // 2 x 2 samples per cell: antialiased shadow edges
            const double e = e0 + (x + 0.25 + 0.5 * (s & 1) - 0.5) * cell;
            const double nn = n0 + (y + 0.25 + 0.5 * (s >> 1) - 0.5) * cell;
            const Eigen::Vector3d p(e, nn, height(e, nn) + 1e-4);
            blocked += obstacle_hit(i, p, sun, kInf, h) ? 1 : 0;
          }
          m.lit[std::size_t(y) * m.w + x] = 1.0f - 0.25f * float(blocked);
        }
      }
    }
  }

  float sky(const Eigen::Vector3d& d) const {
    const double up = std::max(0.0, d.z() / d.norm());
    return float(opt.sky_radiance * (1.0 - 0.35 * up));
  }

  // trace() in steps, so that trace_row() can sample the ground's texture for many pixels at once
  // with the same arithmetic.
  // The nearest of the ground and the listed obstacles (all when `candidates` is null): its ray
  // parameter (infinity for the sky); `which` is the obstacle (-1: the ground), `hit` its surface.
  // `a` is above_plane(o). (obstacle_hit() writes `hit` only when it returns true.)
  double primary_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double a, const int* candidates, int count,
                     int& which, Hit& hit, double t_from = 0.0, double* clear_to = nullptr) const {
    double t_best = ground_t(o, d, a, t_from, clear_to);
    which = -1;
    for (int k = 0; k < count; ++k) {
      const int i = candidates ? candidates[k] : k;
      if (obstacle_hit(i, o, d, t_best, hit)) {
        t_best = hit.t;
        which = i;
      }
    }
    return t_best;
  }

  RaySample sky_sample(const Eigen::Vector3d& d) const {
    RaySample out;
    out.radiance = sky(d);
    out.t = std::numeric_limits<float>::infinity();
    out.obstacle = RaySample::kSky;
    return out;
  }

  RaySample shade_obstacle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_best, int which, const Hit& hit,
                           double pixel_angle_rad, TextureFilter filter) const {
    const Eigen::Vector3d p = o + t_best * d;
    const double len = d.norm(), inv_len = 1.0 / len;
    const double footprint_per_t = len * pixel_angle_rad;
    const Eigen::Vector3d& n = hit.normal;
    const double cos_inc = std::max(std::abs(n.dot(d)) * inv_len, 0.05);
    const float lf = log2_footprint(t_best * footprint_per_t, cos_inc, filter);
    const double albedo = hit.albedo * double(std::exp(0.3f * tex->medium.sample(hit.u_m, hit.v_m, lf) - 0.045f));
    double lit = 1.0;
    if (n.dot(sun) > 0.0) {
      const Eigen::Vector3d q = p + 1e-4 * n;
      Hit h;
      for (const int i : shadow_casters[which]) {
        if (obstacle_hit(i, q, sun, kInf, h)) {
          lit = 0.0;
          break;
        }
      }
    }
    const double direct = std::max(0.0, n.dot(sun)) * lit;
    RaySample out;
    out.radiance = float(albedo * (opt.ambient + direct));
    out.t = float(t_best);
    out.obstacle = which;
    return out;
  }

  // Appends a ground hit to `g`, up to its texture: where, the texture footprint, the cosine to the sun.
  void add_ground_point(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_best, double pixel_angle_rad,
                        TextureFilter filter, int pixel, GroundChunk& g) const {
    const Eigen::Vector3d p = o + t_best * d;
    const double len = d.norm(), inv_len = 1.0 / len;
    const double footprint_per_t = len * pixel_angle_rad;
    const Eigen::Vector3d n = normal(p.x(), p.y());
    const double cos_inc = std::max(std::abs(n.dot(d)) * inv_len, 0.02);
    const int k = g.count++;
    g.pixel[k] = pixel;
    g.x_m[k] = p.x();
    g.y_m[k] = p.y();
    g.t[k] = t_best;
    // The footprint's long axis runs along the view; see TextureFilter.
    g.log2_footprint_m[k] = log2_footprint(t_best * footprint_per_t, cos_inc, filter);
    g.sun_cos[k] = std::max(0.0, n.dot(sun));
  }

  // The ground texture of the points in `g`: three bands, each in its own rotated frame, so that no
  // lattice direction lines up with the view.
  void ground_texture(GroundChunk& g) const {
    float band[3][kChunk];
    tex->detail.sample_many(g.x_m, g.y_m, {0.80, -0.60, 0.60, 0.80}, g.log2_footprint_m, g.count, band[0]);
    tex->medium.sample_many(g.x_m, g.y_m, {0.96, 0.28, -0.28, 0.96}, g.log2_footprint_m, g.count, band[1]);
    tex->large.sample_many(g.x_m, g.y_m, {0.5, -0.866, 0.866, 0.5}, g.log2_footprint_m, g.count, band[2]);
    for (int k = 0; k < g.count; ++k) g.texture[k] = 0.55f * band[0][k] + 0.65f * band[1][k] + 0.5f * band[2][k];
  }

#if SLEIPNIR_SIM_X86
  // trace_row()'s pixels [u, u1) of a tile that tests no obstacle, on graded (not rolling) ground,
  // four at a time: the sky's samples written, the ground's points appended to `g`. The very
  // operations of sky(), ground_t() and add_ground_point() in the same order (no FMA: the avx2
  // target does not enable it), so the same bits. Returns the first pixel not done.
  [[gnu::target("avx2")]] int flat_run_avx2(const Eigen::Vector3d& o, const Eigen::Vector3d& row0,
                                            const Eigen::Vector3d& step, double a, int u, int u1,
                                            double pixel_angle_rad, TextureFilter filter, GroundChunk& g,
                                            RaySample* out) const {
    const auto& tr = opt.terrain;
    const __m256d lane = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
    const __m256d r0x = _mm256_set1_pd(row0.x()), r0y = _mm256_set1_pd(row0.y()), r0z = _mm256_set1_pd(row0.z());
    const __m256d sx = _mm256_set1_pd(step.x()), sy = _mm256_set1_pd(step.y()), sz = _mm256_set1_pd(step.z());
    const __m256d ox = _mm256_set1_pd(o.x()), oy = _mm256_set1_pd(o.y());
    const __m256d ge = _mm256_set1_pd(tr.grade_east), gn = _mm256_set1_pd(tr.grade_north);
    const __m256d nx = _mm256_set1_pd(plane_normal.x()), ny = _mm256_set1_pd(plane_normal.y()),
                  nz = _mm256_set1_pd(plane_normal.z());
    const __m256d neg_a = _mm256_set1_pd(-a), vis = _mm256_set1_pd(opt.visibility_m);
    const __m256d pa = _mm256_set1_pd(pixel_angle_rad), one = _mm256_set1_pd(1.0), min_cos = _mm256_set1_pd(0.02);
    const __m256d zero = _mm256_setzero_pd(), sign = _mm256_set1_pd(-0.0);
    const __m256d sky_rad = _mm256_set1_pd(opt.sky_radiance), k035 = _mm256_set1_pd(0.35);
    const __m128i exp_mask = _mm_set1_epi32(0xFF), bias = _mm_set1_epi32(127);
    const __m128i mant_mask = _mm_set1_epi32(0x007FFFFF), one_bits = _mm_set1_epi32(0x3F800000);
    const __m128 onef = _mm_set1_ps(1.0f), halff = _mm_set1_ps(0.5f);
    const bool along = filter == TextureFilter::kAlongView;
    const double sun_cos = std::max(0.0, plane_normal.dot(sun));
    const bool ground_possible = a > 0.0;
    auto log2v = [&](__m128 x) {  // MipTexture::fast_log2 in four lanes
      const __m128i bits = _mm_castps_si128(x);
      const __m128 e = _mm_cvtepi32_ps(_mm_sub_epi32(_mm_and_si128(_mm_srli_epi32(bits, 23), exp_mask), bias));
      const __m128 mant = _mm_castsi128_ps(_mm_or_si128(_mm_and_si128(bits, mant_mask), one_bits));
      return _mm_add_ps(e, _mm_sub_ps(mant, onef));
    };
    alignas(32) double t_l[4], px_l[4], py_l[4], sky_l[4];
    alignas(16) float lf_l[4];
    for (; u + 4 <= u1; u += 4) {
      const __m256d uu = _mm256_add_pd(_mm256_set1_pd(double(u)), lane);
      const __m256d dx = _mm256_add_pd(r0x, _mm256_mul_pd(sx, uu));
      const __m256d dy = _mm256_add_pd(r0y, _mm256_mul_pd(sy, uu));
      const __m256d dz = _mm256_add_pd(r0z, _mm256_mul_pd(sz, uu));
      const __m256d len = _mm256_sqrt_pd(
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
      const __m256d b = _mm256_sub_pd(_mm256_sub_pd(dz, _mm256_mul_pd(ge, dx)), _mm256_mul_pd(gn, dy));
      int ground = 0;
      __m256d t = zero;
      if (ground_possible) {
        t = _mm256_div_pd(neg_a, b);
        const __m256d hit = _mm256_and_pd(_mm256_cmp_pd(b, zero, _CMP_LT_OQ),
                                          _mm256_cmp_pd(t, _mm256_div_pd(vis, len), _CMP_LT_OQ));
        ground = _mm256_movemask_pd(hit);
      }
      if (ground != 0xF) {  // sky(): radiance * (1 - 0.35 max(0, d_z / |d|))
        const __m256d up = _mm256_max_pd(_mm256_div_pd(dz, len), zero);
        _mm256_store_pd(sky_l, _mm256_mul_pd(sky_rad, _mm256_sub_pd(one, _mm256_mul_pd(k035, up))));
      }
      if (ground != 0) {
        const __m256d inv_len = _mm256_div_pd(one, len);
        const __m256d footprint_per_t = _mm256_mul_pd(len, pa);
        const __m256d ndotd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, dx), _mm256_mul_pd(ny, dy)),
                                            _mm256_mul_pd(nz, dz));
        const __m256d cos_inc = _mm256_max_pd(_mm256_mul_pd(_mm256_andnot_pd(sign, ndotd), inv_len), min_cos);
        const __m128 l_across = log2v(_mm256_cvtpd_ps(_mm256_mul_pd(t, footprint_per_t)));
        const __m128 l_cos = log2v(_mm256_cvtpd_ps(cos_inc));
        _mm_store_ps(lf_l, along ? _mm_sub_ps(l_across, l_cos) : _mm_sub_ps(l_across, _mm_mul_ps(halff, l_cos)));
        _mm256_store_pd(t_l, t);
        _mm256_store_pd(px_l, _mm256_add_pd(ox, _mm256_mul_pd(t, dx)));
        _mm256_store_pd(py_l, _mm256_add_pd(oy, _mm256_mul_pd(t, dy)));
      }
      for (int k = 0; k < 4; ++k) {
        if (ground >> k & 1) {
          const int c = g.count++;
          g.pixel[c] = u + k;
          g.x_m[c] = px_l[k];
          g.y_m[c] = py_l[k];
          g.t[c] = t_l[k];
          g.log2_footprint_m[c] = lf_l[k];
          g.sun_cos[c] = sun_cos;
        } else {
          RaySample& r = out[u + k];
          r.radiance = float(sky_l[k]);
          r.t = std::numeric_limits<float>::infinity();
          r.obstacle = RaySample::kSky;
        }
      }
    }
    return u;
  }
#endif

  RaySample shade_ground(const GroundChunk& g, int k) const {
    const float c = float(opt.terrain.texture_contrast);
    const double albedo = opt.terrain.albedo * double(std::exp(c * g.texture[k] - 0.5f * c * c));
    const double lit = sunlight_on_ground(g.x_m[k], g.y_m[k]);
    const double direct = g.sun_cos[k] * lit;
    RaySample out;
    out.radiance = float(albedo * (opt.ambient + direct));
    out.t = float(g.t[k]);
    out.obstacle = RaySample::kGround;
    return out;
  }
};

World::World(WorldOptions options, std::vector<Obstacle> obstacles) : impl_(std::make_unique<Impl>()) {
  WorldOptions::params().validate(options, "world");
  TerrainOptions::params().validate(options.terrain, "world", "terrain");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    const bool finite = std::isfinite(o.east_m) && std::isfinite(o.north_m) && std::isfinite(o.yaw_rad);
    if (!finite || !(o.radius_m > 0.0) || !(o.height_m > 0.0) || !(o.albedo >= 0.0 && o.albedo <= 1.0) ||
        ((o.kind == ObstacleKind::kBox || o.kind == ObstacleKind::kGrass) && !(o.length_m > 0.0 && o.width_m > 0.0)) ||
        ((o.kind == ObstacleKind::kGrass || o.kind == ObstacleKind::kBush) && o.height_m > 5.0)) {
      throw core::InputError("world", "obstacle " + std::to_string(i),
                             to_string(o.kind) + " needs finite position, radius_m > 0, height_m > 0, albedo in [0, 1]" +
                                 (o.kind == ObstacleKind::kBox || o.kind == ObstacleKind::kGrass ? ", length_m > 0 and width_m > 0"
                                                                                                  : "") +
                                 (o.kind == ObstacleKind::kGrass || o.kind == ObstacleKind::kBush ? ", height_m <= 5" : ""));
    }
  }
  Impl& m = *impl_;
  m.opt = options;
  m.obstacles = std::move(obstacles);
  m.undulation.k = 2.0 * std::numbers::pi / options.terrain.undulation_wavelength_m;
  m.plane_normal = Eigen::Vector3d(-options.terrain.grade_east, -options.terrain.grade_north, 1.0).normalized();
  const double ce = std::cos(options.sun_elevation_rad);
  m.sun = {ce * std::cos(options.sun_azimuth_rad), ce * std::sin(options.sun_azimuth_rad),
           std::sin(options.sun_elevation_rad)};
  for (const auto& o : m.obstacles) {
    m.base_z.push_back(m.height(o.east_m, o.north_m));
    m.cos_yaw.push_back(std::cos(o.yaw_rad));
    m.sin_yaw.push_back(std::sin(o.yaw_rad));
    m.stand_key.push_back(detail::mix64(0x9E3779B97F4A7C15ull * std::uint64_t(m.stand_key.size() + 1)));
  }
  const auto seed = std::uint64_t(options.terrain.texture_seed);
  // Three bands: grit (4 mm - 25 cm), dirt patches (4 cm - 10 m), large patches (1 m - 64 m).
  m.tex = ground_textures(seed);
  m.build_shadow_maps();
  // Which obstacles may shade which: a caster's shadow region overlaps the receiver's footprint.
  // A can shades itself (the lid overhangs the body), and so do grass and bushes (blade on blade);
  // the other solids are convex.
  m.shadow_casters.resize(m.obstacles.size());
  for (int r = 0; r < int(m.obstacles.size()); ++r) {
    const Obstacle& rec = m.obstacles[r];
    for (int c = 0; c < int(m.obstacles.size()); ++c) {
      if (c == r) {
        if (rec.kind == ObstacleKind::kTrashCan || rec.kind == ObstacleKind::kGrass || rec.kind == ObstacleKind::kBush) {
          m.shadow_casters[r].push_back(c);
        }
        continue;
      }
      const ShadowMap& sm = m.shadows[c];
      if (sm.w == 0) continue;
      const double e1 = sm.e0 + sm.w / sm.inv_cell, n1 = sm.n0 + sm.h / sm.inv_cell;
      if (rec.east_m + rec.radius_m >= sm.e0 && rec.east_m - rec.radius_m <= e1 && rec.north_m + rec.radius_m >= sm.n0 &&
          rec.north_m - rec.radius_m <= n1) {
        m.shadow_casters[r].push_back(c);
      }
    }
  }
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldOptions& World::options() const { return impl_->opt; }
const std::vector<Obstacle>& World::obstacles() const { return impl_->obstacles; }
double World::ground_height_m(double east_m, double north_m) const { return impl_->height(east_m, north_m); }
Eigen::Vector3d World::ground_normal(double east_m, double north_m) const { return impl_->normal(east_m, north_m); }
Eigen::Vector3d World::sun_direction() const { return impl_->sun; }
double World::base_height_m(int obstacle) const { return impl_->base_z.at(std::size_t(obstacle)); }
double World::ground_sunlight(double east_m, double north_m) const { return impl_->sunlight_on_ground(east_m, north_m); }

VehiclePose World::settle(double east_m, double north_m, double yaw_rad, double wheelbase_m, double track_m) const {
  VehiclePose p;
  p.east_m = east_m;
  p.north_m = north_m;
  p.yaw_rad = yaw_rad;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  // Rear axle at the origin, front axle a wheelbase ahead; wheels half a track to each side.
  const double z_rear = impl_->height(east_m, north_m);
  const double z_front = impl_->height(east_m + wheelbase_m * c, north_m + wheelbase_m * s);
  const double mid_e = east_m + 0.5 * wheelbase_m * c, mid_n = north_m + 0.5 * wheelbase_m * s;
  const double z_left = impl_->height(mid_e - 0.5 * track_m * s, mid_n + 0.5 * track_m * c);
  const double z_right = impl_->height(mid_e + 0.5 * track_m * s, mid_n - 0.5 * track_m * c);
  p.up_m = z_rear;
  p.pitch_rad = std::atan2(z_rear - z_front, wheelbase_m);
  p.roll_rad = std::atan2(z_left - z_right, track_m);
  return p;
}

double World::clearance_m(double east_m, double north_m, int* nearest) const {
  double best = kInf;
  int best_i = -1;
  for (int i = 0; i < int(impl_->obstacles.size()); ++i) {
    const Obstacle& o = impl_->obstacles[i];
    const double d = std::hypot(east_m - o.east_m, north_m - o.north_m) - o.radius_m;
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  if (nearest) *nearest = best_i;
  return best;
}

std::vector<Blade> World::blades(int obstacle) const {
  const Impl& m = *impl_;
  std::vector<Blade> out;
  const Obstacle& ob = m.obstacles.at(std::size_t(obstacle));
  if (ob.kind != ObstacleKind::kGrass && ob.kind != ObstacleKind::kBush) return out;
  const double c = m.cos_yaw[std::size_t(obstacle)], s = m.sin_yaw[std::size_t(obstacle)];
  const double base = m.base_z[std::size_t(obstacle)], lean = m.stand_lean(obstacle);
  // The lattice cells over the stand's box: its corners in the lattice's frame.
  const Eigen::Vector2d ext = m.stand_extent(obstacle);
  const double reach = ext.norm() / kBladeCell_m + 1.0;
  for (int iu = -int(reach); iu <= int(reach); ++iu) {
    for (int iv = -int(reach); iv <= int(reach); ++iv) {
      Impl::CellBlade b;
      std::uint64_t h;
      if (!m.blade_in_cell(obstacle, iu, iv, b, h)) continue;
      Blade g;
      g.east_m = ob.east_m + c * b.x - s * b.y;
      g.north_m = ob.north_m + s * b.x + c * b.y;
      g.radius_m = kBladeRadius_m;
      g.bottom_m = base - kSunk_m;
      g.top_m = base + b.tall;
      g.lean_east = lean * c;
      g.lean_north = lean * s;
      out.push_back(g);
    }
  }
  return out;
}

double World::intersect_obstacles(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, int* hit) const {
  return impl_->obstacles_t(origin, dir, kInf, hit);
}

double World::intersect_ground(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  return impl_->ground_t(origin, dir);
}

RaySample World::trace(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double pixel_angle_rad,
                       const int* candidates, int candidate_count, TextureFilter filter) const {
  const Impl& m = *impl_;
  int which = -1;
  Hit hit;
  const double a = m.above_plane(o);
  const double t = candidate_count < 0 ? m.primary_hit(o, d, a, nullptr, int(m.obstacles.size()), which, hit)
                                       : m.primary_hit(o, d, a, candidates, candidate_count, which, hit);
  if (!(t < kInf)) return m.sky_sample(d);
  if (which >= 0) return m.shade_obstacle(o, d, t, which, hit, pixel_angle_rad, filter);
  GroundChunk g;
  m.add_ground_point(o, d, t, pixel_angle_rad, filter, 0, g);
  m.ground_texture(g);
  return m.shade_ground(g, 0);
}

bool World::rows_bound_each_other(const Eigen::Vector3d& camera_down) const {
  return impl_->rows_bound_each_other(camera_down);
}

void World::trace_row(const Eigen::Vector3d& o, const Eigen::Vector3d& row0, const Eigen::Vector3d& step, int count,
                      double pixel_angle_rad, const std::vector<int>* tiles, int tile_px, TextureFilter filter,
                      RaySample* out, const double* clear_from, double* clear_to) const {
  const Impl& m = *impl_;
  const double a = m.above_plane(o);
  GroundChunk g;
  Hit hit;
#if SLEIPNIR_SIM_X86
  const bool avx2 = detail::has_avx2();
  const bool finite = o.allFinite() && row0.allFinite() && step.allFinite() && std::isfinite(a);
  const bool vector_flat = avx2 && finite && !(m.opt.terrain.undulation_m > 0.0) && !clear_to;
#endif
  for (int c0 = 0; c0 < count; c0 += kChunk) {
    const int c1 = std::min(count, c0 + kChunk);
    g.count = 0;
    for (int u0 = c0; u0 < c1;) {  // runs of pixels in one tile
      const std::vector<int>& cand = tiles[u0 / tile_px];
      const int u1 = std::min(c1, (u0 / tile_px + 1) * tile_px);
      int u = u0;
#if SLEIPNIR_SIM_X86
      if (vector_flat && cand.empty()) u = m.flat_run_avx2(o, row0, step, a, u0, u1, pixel_angle_rad, filter, g, out);
#endif
      for (; u < u1; ++u) {
        const Eigen::Vector3d d = row0 + step * double(u);  // as the caller of trace() would step
        int which = -1;
        const double t = m.primary_hit(o, d, a, cand.data(), int(cand.size()), which, hit,
                                       clear_from ? clear_from[u] : 0.0, clear_to ? clear_to + u : nullptr);
        if (!(t < kInf)) {
          out[u] = m.sky_sample(d);
        } else if (which >= 0) {
          out[u] = m.shade_obstacle(o, d, t, which, hit, pixel_angle_rad, filter);
        } else {
          m.add_ground_point(o, d, t, pixel_angle_rad, filter, u, g);
        }
      }
      u0 = u1;
    }
    m.ground_texture(g);
    for (int k = 0; k < g.count; ++k) out[g.pixel[k]] = m.shade_ground(g, k);
  }
}

}  // namespace sleipnir::sim
