#include "sleipnir/eval/course.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/site_visit.hpp"

namespace sleipnir::eval {

namespace {

constexpr const char* kSection = "sim.site_visit.course";

// Sizes of what the course places (m). Posts are fence posts and poles; a shade pole stands
// kShadePoleOutside_m outside the corridor and is as tall as its shadow needs to cross the route.
constexpr double kRockRadiusMin_m = 0.25, kRockRadiusMax_m = 0.45;
constexpr double kRockHeightMin_m = 0.25, kRockHeightMax_m = 0.5;
constexpr double kPostRadius_m = 0.06, kPostHeightMin_m = 1.2, kPostHeightMax_m = 1.6;
constexpr double kGatePostRadius_m = 0.08, kGatePostHeight_m = 1.4, kFencePostHeight_m = 1.2;
constexpr double kFencePastEdge_m = 1.0;  // the fence runs this far past the corridor's edges
constexpr double kFlatRockRadiusMin_m = 0.3, kFlatRockRadiusMax_m = 0.6;
constexpr double kShadePoleRadius_m = 0.12, kShadePoleOutside_m = 1.5;
constexpr double kShadePoleHeightMin_m = 3.0, kShadePoleHeightMax_m = 12.0;
constexpr double kBushRadiusMin_m = 0.3, kBushRadiusMax_m = 0.6, kBushHeightMin_m = 0.6, kBushHeightMax_m = 1.2;
constexpr double kGateSideMargin_m = 0.2;  // the gate leaves at least this beside the vehicle on each side

std::string key(const char* name) { return std::string(kSection) + "." + name; }

// Stations still free for a spaced feature: [s0, s1] less spacing either side of each taken one.
class FreeStations {
 public:
  FreeStations(double s0, double s1) {
    if (s1 > s0) free_.push_back({s0, s1});
  }
  double length() const {
    double l = 0.0;
    for (const auto& [a, b] : free_) l += b - a;
    return l;
  }
  // A station uniform over what is free (u in [0, 1)).
  double at(double u) const {
    double x = u * length();
    for (const auto& [a, b] : free_) {
      if (x <= b - a) return a + x;
      x -= b - a;
    }
    return free_.back().second;
  }
  void take(double s, double spacing) {
    std::vector<std::pair<double, double>> out;
    for (const auto& [a, b] : free_) {
      if (s - spacing > a) out.push_back({a, std::min(b, s - spacing)});
      if (s + spacing < b) out.push_back({std::max(a, s + spacing), b});
    }
    free_.clear();
    for (const auto& iv : out)
      if (iv.second > iv.first) free_.push_back(iv);
  }

 private:
  std::vector<std::pair<double, double>> free_;
};

Eigen::Vector2d lateral(const navigation::Corridor& c, double s, double offset_m) {
  const double yaw = c.heading_at_station_rad(s);
  return c.point_at_station(s) + offset_m * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
}

double uniform(std::mt19937& rng, double a, double b) {
  return a < b ? std::uniform_real_distribution<double>(a, b)(rng) : a;
}

}  // namespace

bool CourseOptions::is_paper() const {
  return rocks == 0 && posts == 0 && !gate && flat_rocks == 0 && shade_poles == 0 && grass_bands == 0 && bushes == 0 && !draw_sun &&
         !draw_ground && !draw_can_albedo;
}

const core::ParamTable<CourseOptions>& CourseOptions::params() {
  using O = CourseOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(rocks), "", 0, 20, "rocks to steer around (0.25 to 0.45 m radius, 0.25 to 0.5 m tall), passable as the cans")
          .add(SLEIPNIR_PARAM(posts), "", 0, 20, "lone posts (0.12 m across, 1.2 to 1.6 m tall) inside the corridor, passable as the cans")
          .add(SLEIPNIR_PARAM(gate), "a gate across the route: two posts in a fence line that reaches past the corridor's edges")
          .add(SLEIPNIR_PARAM(gate_gap_m), "m", 1.0, 10.0,
               "between the gate posts' surfaces; at least the footprint's width plus 0.2 m each side")
          .add(SLEIPNIR_PARAM(fence_post_spacing_m), "m", 0.3, 5.0, "the gate's fence posts, centre to centre")
          .add(SLEIPNIR_PARAM(flat_rocks), "", 0, 40,
               "flat rocks the vehicle drives over (traversable: no collision is counted), anywhere in the corridor")
          .add(SLEIPNIR_PARAM(flat_rock_height_m), "m", 0.01, 0.2, "the flat rocks' height above the ground")
          .add(SLEIPNIR_PARAM(shade_poles), "", 0, 20,
               "tall poles outside the corridor on the sun's side, as tall as their shadows need to cross the route")
          .add(SLEIPNIR_PARAM(grass_bands), "", 0, 10,
               "bands of tall grass across the whole corridor, on straight stretches: the vehicle must drive through")
          .add(SLEIPNIR_PARAM(grass_depth_min_m), "m", 0.5, 20.0, "a grass band's least extent along the route")
          .add(SLEIPNIR_PARAM(grass_depth_max_m), "m", 0.5, 20.0, "a grass band's greatest extent along the route")
          .add(SLEIPNIR_PARAM(grass_height_min_m), "m", 0.05, 1.5, "the lowest grass drawn")
          .add(SLEIPNIR_PARAM(grass_height_max_m), "m", 0.05, 1.5, "the tallest grass drawn")
          .add(SLEIPNIR_PARAM(bushes), "", 0, 20,
               "bushes to steer around (0.3 to 0.6 m radius, 0.6 to 1.2 m tall), passable as the cans")
          .add(SLEIPNIR_PARAM(spacing_m), "m", 0.0, 1000.0,
               "along-route distance between any two of the cans, rocks, posts, bushes, the gate and the grass bands")
          .add(SLEIPNIR_PARAM(draw_sun), "draw the sun per trial: azimuth anywhere, elevation in [min, max]")
          .add(SLEIPNIR_PARAM(sun_elevation_min_rad), "rad", 0.05, std::numbers::pi / 2, "lowest sun drawn")
          .add(SLEIPNIR_PARAM(sun_elevation_max_rad), "rad", 0.05, std::numbers::pi / 2, "highest sun drawn")
          .add(SLEIPNIR_PARAM(draw_ground), "draw the ground's albedo and texture contrast per trial (gravel, dust)")
          .add(SLEIPNIR_PARAM(ground_albedo_min), "", 0.02, 0.95, "darkest ground drawn")
          .add(SLEIPNIR_PARAM(ground_albedo_max), "", 0.02, 0.95, "brightest ground drawn")
          .add(SLEIPNIR_PARAM(ground_contrast_min), "", 0.0, 1.5, "least texture contrast drawn (dust)")
          .add(SLEIPNIR_PARAM(ground_contrast_max), "", 0.0, 1.5, "most texture contrast drawn")
          .add(SLEIPNIR_PARAM(draw_can_albedo), "draw each can's body albedo per trial (cans of other colours)")
          .add(SLEIPNIR_PARAM(can_albedo_min), "", 0.02, 0.95, "darkest can drawn")
          .add(SLEIPNIR_PARAM(can_albedo_max), "", 0.02, 0.95, "brightest can drawn");
  return t;
}

const std::vector<std::string>& course_presets() {
  static const std::vector<std::string> words{"paper", "hard", "vegetation"};
  return words;
}

void apply_course_preset(const std::string& name, SiteVisitOptions& o, const std::string& source) {
  if (name == "paper") {
    o.course = CourseOptions{};
  } else if (name == "hard") {
    CourseOptions c;
    c.rocks = 3;
    c.posts = 2;
    c.gate = true;
    c.flat_rocks = 6;
    c.shade_poles = 4;
    c.draw_sun = true;
    c.draw_ground = true;
    c.draw_can_albedo = true;
    o.course = c;
    o.world.terrain.undulation_m = 0.3;  // rolling terrain: about 4 degrees at most over 40 m
  } else if (name == "vegetation") {
    // The paper's course with tall grass across it to drive through and bushes to steer around:
    // apart from the hard course, where a stand before the grass would hide every later finding.
    CourseOptions c;
    c.grass_bands = 2;
    c.bushes = 2;
    o.course = c;
    o.stand_limit_s = 30.0;  // a stand before the grass is the finding; 30 s of it say as much as the time limit
  } else {
    throw core::InputError(source, "", "'" + name + "' is not a course: paper, hard or vegetation");
  }
}

void check_course(const SiteVisitOptions& o) {
  const auto& c = o.course;
  CourseOptions::params().validate(c, "configuration", kSection);
  auto ordered = [](double lo, double hi, const char* lo_key, const char* hi_key) {
    if (lo > hi) {
      throw core::InputError(key(lo_key), "", fmt::format("{} is above {} = {}", lo, key(hi_key), hi));
    }
  };
  ordered(c.sun_elevation_min_rad, c.sun_elevation_max_rad, "sun_elevation_min_rad", "sun_elevation_max_rad");
  ordered(c.ground_albedo_min, c.ground_albedo_max, "ground_albedo_min", "ground_albedo_max");
  ordered(c.ground_contrast_min, c.ground_contrast_max, "ground_contrast_min", "ground_contrast_max");
  ordered(c.can_albedo_min, c.can_albedo_max, "can_albedo_min", "can_albedo_max");
  ordered(c.grass_depth_min_m, c.grass_depth_max_m, "grass_depth_min_m", "grass_depth_max_m");
  ordered(c.grass_height_min_m, c.grass_height_max_m, "grass_height_min_m", "grass_height_max_m");
  const double need = 2.0 * (o.footprint.half_width_m + kGateSideMargin_m);
  if (c.gate && c.gate_gap_m < need) {
    throw core::InputError(key("gate_gap_m"), "",
                           fmt::format("{} m is too narrow for the vehicle: at least {:.2f} m (sim.site_visit.footprint.half_width_m "
                                       "{} m each side, plus {} m)",
                                       c.gate_gap_m, need, o.footprint.half_width_m, kGateSideMargin_m));
  }
}

SiteVisitScene site_visit_scene(const navigation::Corridor& corridor, const SiteVisitOptions& o, std::uint32_t seed) {
  SiteVisitScene scene;
  scene.obstacles = place_cans(corridor, o.obstacles, seed);
  scene.world = o.world;
  const auto& c = o.course;
  if (c.is_paper()) return scene;  // the paper's course: nothing drawn
  check_course(o);
  // The course's own stream: its draws never move a seed's cans.
  std::seed_seq stream{seed, 0x636f7572u /* "cour" */};
  std::mt19937 rng(stream);
  auto& w = scene.world;
  if (c.draw_sun) {
    w.sun_azimuth_rad = uniform(rng, -std::numbers::pi, std::numbers::pi);
    w.sun_elevation_rad = uniform(rng, c.sun_elevation_min_rad, c.sun_elevation_max_rad);
  }
  if (c.draw_ground) {
    w.terrain.albedo = uniform(rng, c.ground_albedo_min, c.ground_albedo_max);
    w.terrain.texture_contrast = uniform(rng, c.ground_contrast_min, c.ground_contrast_max);
  }
  const std::size_t cans = scene.obstacles.size();
  if (c.draw_can_albedo) {
    for (std::size_t i = 0; i < cans; ++i) scene.obstacles[i].albedo = uniform(rng, c.can_albedo_min, c.can_albedo_max);
  }

  const double s0 = o.obstacles.first_station_m, s1 = corridor.length_m() - o.obstacles.last_margin_m;
  FreeStations free(s0, s1);
  for (std::size_t i = 0; i < cans; ++i) {
    free.take(corridor.query({scene.obstacles[i].east_m, scene.obstacles[i].north_m}).station_m, c.spacing_m);
  }
  // A free station (for the gate: where the segment runs straight past the fence's ends, so that
  // the fence lies across one band of the corridor).
  auto station = [&](const char* what, bool straight = false) {
    for (int attempt = 0; straight && attempt < 200 && free.length() > 0.0; ++attempt) {
      const double s = free.at(uniform(rng, 0.0, 1.0));
      const std::size_t seg = corridor.segment_at_station(s);
      const double reach = corridor.half_width_m(seg) + kFencePastEdge_m + 1.0;
      if (s - reach >= corridor.waypoint_station_m(seg) && s + reach <= corridor.waypoint_station_m(seg + 1)) {
        free.take(s, c.spacing_m);
        return s;
      }
    }
    if (!(free.length() > 0.0) || straight) {
      throw core::InputError(std::string(kSection), "",
                             fmt::format("no room for {} between stations {:.0f} and {:.0f} m of {}, {:.0f} m from the cans and the "
                                         "other obstacles (spacing_m): ask for fewer rocks or posts, or a smaller spacing_m",
                                         what, s0, s1, corridor.route().source, c.spacing_m));
    }
    const double s = free.at(uniform(rng, 0.0, 1.0));
    free.take(s, c.spacing_m);
    return s;
  };
  // A solid inside the corridor, passable as the cans are: the corridor beside it leaves min_gap_m.
  auto inside_offset = [&](double s, double radius_m, const char* what) {
    const double half = corridor.half_width_m(corridor.segment_at_station(s));
    const double max_offset = half - o.obstacles.edge_margin_m - radius_m;
    if (max_offset < 0.0 || half - radius_m < o.obstacles.min_gap_m) {
      throw core::InputError(corridor.route().source, "",
                             fmt::format("the corridor at station {:.0f} m ({:.1f} m half-width) is too narrow for a passable {}", s,
                                         half, what));
    }
    // Near a turn the next segment's band is nearer: keep the edge margin from the true boundary.
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double off = uniform(rng, -max_offset, max_offset);
      if (corridor.query(lateral(corridor, s, off)).boundary_distance_m >= radius_m + o.obstacles.edge_margin_m) return off;
    }
    return 0.0;
  };

  if (c.gate) {  // first: it needs the most room
    const double s = station("the gate on a straight stretch", true);
    const double half = corridor.half_width_m(corridor.segment_at_station(s));
    const double inner = 0.5 * c.gate_gap_m + kGatePostRadius_m;  // gate post centres at centre +- inner
    const double room = half - o.obstacles.edge_margin_m - inner - kGatePostRadius_m;
    if (room < 0.0) {
      throw core::InputError(key("gate_gap_m"), "",
                             fmt::format("{} m does not fit the corridor at station {:.0f} m ({:.1f} m half-width)", c.gate_gap_m, s, half));
    }
    const double centre = uniform(rng, -room, room);
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d p = lateral(corridor, s, centre + side * inner);
      auto g = sim::post(p.x(), p.y(), kGatePostRadius_m, kGatePostHeight_m);
      g.albedo = 0.35;
      scene.obstacles.push_back(g);
      // The fence, from the gate post to past the corridor's edge.
      for (double off = inner + c.fence_post_spacing_m; side * centre + off <= half + kFencePastEdge_m + 1e-9;
           off += c.fence_post_spacing_m) {
        const Eigen::Vector2d f = lateral(corridor, s, centre + side * off);
        scene.obstacles.push_back(sim::post(f.x(), f.y(), kPostRadius_m, kFencePostHeight_m));
      }
    }
  }
  for (int i = 0; i < c.rocks; ++i) {
    const double s = station("a rock");
    const double r = uniform(rng, kRockRadiusMin_m, kRockRadiusMax_m);
    const double h = uniform(rng, kRockHeightMin_m, kRockHeightMax_m);
    const Eigen::Vector2d p = lateral(corridor, s, inside_offset(s, r, "rock"));
    auto rock = sim::rock(p.x(), p.y(), r, h);
    rock.albedo = uniform(rng, 0.15, 0.4);
    scene.obstacles.push_back(rock);
  }
  for (int i = 0; i < c.posts; ++i) {
    const double s = station("a post");
    const double h = uniform(rng, kPostHeightMin_m, kPostHeightMax_m);
    const Eigen::Vector2d p = lateral(corridor, s, inside_offset(s, kPostRadius_m, "post"));
    scene.obstacles.push_back(sim::post(p.x(), p.y(), kPostRadius_m, h));
  }
  for (int i = 0; i < c.flat_rocks; ++i) {  // anywhere in the corridor, clear of the solids
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      const double s = uniform(rng, s0, s1);
      const double r = uniform(rng, kFlatRockRadiusMin_m, kFlatRockRadiusMax_m);
      const double half = corridor.half_width_m(corridor.segment_at_station(s));
      const double max_offset = half - o.obstacles.edge_margin_m - r;
      if (max_offset < 0.0) continue;
      const Eigen::Vector2d p = lateral(corridor, s, uniform(rng, -max_offset, max_offset));
      bool clear = true;
      for (std::size_t k = 0; k < scene.obstacles.size() && clear; ++k) {
        const auto& ob = scene.obstacles[k];
        clear = std::hypot(ob.east_m - p.x(), ob.north_m - p.y()) >= ob.radius_m + r + 0.3;
      }
      if (!clear) continue;
      auto flat = sim::rock(p.x(), p.y(), r, c.flat_rock_height_m);
      flat.albedo = uniform(rng, 0.15, 0.4);
      flat.traversable = true;
      scene.obstacles.push_back(flat);
      placed = true;
    }
    if (!placed) {
      throw core::InputError(key("flat_rocks"), "", fmt::format("no room in the corridor for {} flat rocks", c.flat_rocks));
    }
  }
  // Shade poles: outside the corridor on the sun's side, tall enough that the shadow reaches the far edge.
  const Eigen::Vector2d sun(std::cos(w.sun_azimuth_rad), std::sin(w.sun_azimuth_rad));
  for (int i = 0; i < c.shade_poles; ++i) {
    for (int attempt = 0; attempt < 100; ++attempt) {  // not where a turn brings another segment's band
      const double s = uniform(rng, s0, s1);
      const double yaw = corridor.heading_at_station_rad(s);
      const Eigen::Vector2d normal(-std::sin(yaw), std::cos(yaw));
      const double across = normal.dot(sun);  // > 0: the sun is to the route's left
      const double half = corridor.half_width_m(corridor.segment_at_station(s));
      const double side = across >= 0.0 ? 1.0 : -1.0;
      const Eigen::Vector2d p = lateral(corridor, s, side * (half + kShadePoleOutside_m));
      if (corridor.query(p).boundary_distance_m > -kShadePoleOutside_m + kShadePoleRadius_m + 0.2) continue;
      const double reach = (kShadePoleOutside_m + 2.0 * half) / std::max(std::abs(across), 0.3);
      const double h = std::clamp(std::tan(w.sun_elevation_rad) * reach, kShadePoleHeightMin_m, kShadePoleHeightMax_m);
      auto pole = sim::post(p.x(), p.y(), kShadePoleRadius_m, h);
      pole.albedo = 0.25;
      scene.obstacles.push_back(pole);
      break;
    }
  }
  // Grass and bushes last, so that a seed's other obstacles stand where they stood before either was asked for.
  for (int i = 0; i < c.grass_bands; ++i) {
    const double s = station("a grass band on a straight stretch", true);
    const double half = corridor.half_width_m(corridor.segment_at_station(s));
    const double depth = uniform(rng, c.grass_depth_min_m, c.grass_depth_max_m);
    const double height = uniform(rng, c.grass_height_min_m, c.grass_height_max_m);
    const Eigen::Vector2d p = corridor.point_at_station(s);
    scene.obstacles.push_back(sim::grass(p.x(), p.y(), 2.0 * (half + kFencePastEdge_m), depth, height,
                                         corridor.heading_at_station_rad(s) + 0.5 * std::numbers::pi));
  }
  for (int i = 0; i < c.bushes; ++i) {
    const double s = station("a bush");
    const double r = uniform(rng, kBushRadiusMin_m, kBushRadiusMax_m);
    const double h = uniform(rng, kBushHeightMin_m, kBushHeightMax_m);
    const Eigen::Vector2d p = lateral(corridor, s, inside_offset(s, r, "bush"));
    scene.obstacles.push_back(sim::bush(p.x(), p.y(), r, h));
  }
  return scene;
}

}  // namespace sleipnir::eval
