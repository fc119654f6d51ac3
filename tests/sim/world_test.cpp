#include "sleipnir/sim/world.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world_file.hpp"
#include "sleipnir/core/paths.hpp"

namespace sleipnir::sim {
namespace {

TEST(World, TrashCanHasTheSiteVisitSize) {
  const Obstacle can = trash_can(3.0, 4.0);
  EXPECT_EQ(can.kind, ObstacleKind::kTrashCan);
  EXPECT_DOUBLE_EQ(2.0 * can.radius_m, 0.6);
  EXPECT_DOUBLE_EQ(can.height_m, 1.0);
  EXPECT_NEAR(box(0, 0, 0.8, 0.6, 0.5).radius_m, 0.5, 1e-12);  // half diagonal
}

TEST(World, ClearanceIsDistanceToTheNearestFootprint) {
  const World world({}, {trash_can(10.0, 0.0), post(0.0, 5.0, 0.1)});
  int nearest = -2;
  EXPECT_NEAR(world.clearance_m(10.0, 2.0, &nearest), 1.7, 1e-12);
  EXPECT_EQ(nearest, 0);
  EXPECT_NEAR(world.clearance_m(0.0, 4.0, &nearest), 0.9, 1e-12);
  EXPECT_EQ(nearest, 1);
  EXPECT_LT(world.clearance_m(10.1, 0.0), 0.0);  // inside the can
  EXPECT_TRUE(std::isinf(World().clearance_m(0.0, 0.0, &nearest)));
  EXPECT_EQ(nearest, -1);
}

TEST(World, GradedGroundTiltsTheVehicle) {
  WorldOptions o;
  o.terrain.grade_east = 0.1;
  o.terrain.grade_north = -0.05;
  const World world(o);
  EXPECT_NEAR(world.ground_height_m(10.0, 20.0), 1.0 - 1.0, 1e-12);
  const VehiclePose east = world.settle(5.0, 0.0, 0.0);
  EXPECT_NEAR(east.up_m, 0.5, 1e-12);
  EXPECT_NEAR(east.pitch_rad, -std::atan(0.1), 1e-9);  // uphill: nose up is negative pitch
  EXPECT_NEAR(east.roll_rad, std::atan(-0.05), 1e-9);  // left (north) side lower
  const VehiclePose north = world.settle(0.0, 0.0, std::numbers::pi / 2);
  EXPECT_NEAR(north.pitch_rad, std::atan(0.05), 1e-9);
  EXPECT_NEAR(north.roll_rad, -std::atan(0.1), 1e-9);  // left (west) side lower
}

TEST(World, RaysLandOnRollingHills) {
  // Every ground pixel's true depth puts the point on the terrain surface (the ray marcher and the
  // disparity agree with the height field), and a can stands on the ground at its footprint.
  WorldOptions o;
  o.terrain.undulation_m = 0.4;
  o.terrain.undulation_wavelength_m = 25.0;
  o.terrain.grade_north = 0.03;
  const World world(o, {trash_can(1.0, 9.0)});
  StereoCameraOptions cam;
  cam.layout = "pair";
  cam.width_px = 96;
  cam.height_px = 72;
  cam.focal_px = 90.0;
  cam.read_noise_dn = 0.0;
  cam.full_well_e = 0.0;
  VehiclePose pose;
  pose.north_m = 2.0;
  pose.yaw_rad = std::numbers::pi / 2;
  const StereoRenderer r(cam);
  const StereoFrame f = r.render(world, pose);
  const auto g = r.geometry();
  // Camera pose, as the renderer builds it.
  const auto& p = f.pose;
  const double cy = std::cos(p.yaw_rad), sy = std::sin(p.yaw_rad);
  Eigen::Matrix3d rz, ry, rx, cam_axes;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  ry << std::cos(p.pitch_rad), 0, std::sin(p.pitch_rad), 0, 1, 0, -std::sin(p.pitch_rad), 0, std::cos(p.pitch_rad);
  rx << 1, 0, 0, 0, std::cos(p.roll_rad), -std::sin(p.roll_rad), 0, std::sin(p.roll_rad), std::cos(p.roll_rad);
  const double cp = std::cos(cam.mount.pitch_rad), sp = std::sin(cam.mount.pitch_rad);
  Eigen::Matrix3d mount_pitch;
  mount_pitch << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  cam_axes << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d body = rz * ry * rx;
  const Eigen::Matrix3d enu_from_cam = body * mount_pitch * cam_axes;
  const Eigen::Vector3d origin =
      Eigen::Vector3d(p.east_m, p.north_m, p.up_m) + body * Eigen::Vector3d(cam.mount.x_m, cam.mount.y_m, cam.mount.height_m);
  int ground = 0;
  double worst = 0.0;
  for (int v = 0; v < g.height_px; ++v) {
    for (int u = 0; u < g.width_px; ++u) {
      if (f.labels.at<int>(v, u) != RaySample::kGround) continue;
      const Eigen::Vector3d q = origin + enu_from_cam * g.point_m(u, v, f.truth.disparity.at<float>(v, u));
      worst = std::max(worst, std::abs(q.z() - world.ground_height_m(q.x(), q.y())));
      ++ground;
    }
  }
  EXPECT_GT(ground, 2000);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(world.base_height_m(0), world.ground_height_m(1.0, 9.0), 1e-12);
}

// The renderer traces a row at a time; each pixel must be what trace() gives for its ray, bit for bit
// (the texture is sampled eight pixels at a time where the processor has AVX2). Rows of a camera
// looking down past obstacles, over flat, graded and rolling ground, near the origin and far from it.
TEST(World, TraceRowGivesTraceOfEachPixelBitForBit) {
  struct Case {
    const char* name;
    double grade_east, undulation_m, east_m, north_m;
  };
  const Case cases[] = {{"flat", 0.0, 0.0, 0.0, 0.0},
                        {"graded, west of the origin", 0.05, 0.0, -180.0, 35.0},
                        {"rolling hills", 0.0, 0.3, 3.0, -2.0},
                        {"far from the origin", 0.0, 0.0, 25000.0, -9000.0}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    WorldOptions o;
    o.terrain.grade_east = c.grade_east;
    o.terrain.undulation_m = c.undulation_m;
    const double e = c.east_m, n = c.north_m;
    const World world(o, {trash_can(e + 6.0, n + 0.5), rock(e + 4.0, n - 1.5), box(e + 9.0, n + 2.0), post(e + 12.0, n)});
    const Eigen::Vector3d origin(e, n, world.ground_height_m(e, n) + 1.2);
    const std::vector<int> all = {0, 1, 2, 3};
    const int width = 333;  // not a multiple of the chunks or of eight
    const int tile_px = 16;
    std::vector<std::vector<int>> tiles((width + tile_px - 1) / tile_px, all);
    tiles[2].clear();  // some tiles test no obstacle
    const double f = 300.0;
    for (int row = 0; row < 60; row += 7) {
      // Camera looking east, pitched down: x right (south), y down, z forward.
      const Eigen::Vector3d right(0, -1, 0), down(-0.3, 0, -0.95), forward(0.95, 0, -0.3);
      const Eigen::Vector3d step = right / f;
      const Eigen::Vector3d row0 = forward + down * ((row - 30.0) / f) - step * (0.5 * (width - 1));
      for (const TextureFilter filter : {TextureFilter::kAlongView, TextureFilter::kBalanced}) {
        std::vector<RaySample> got(width);
        world.trace_row(origin, row0, step, width, 1.0 / f, tiles.data(), tile_px, filter, got.data());
        int ground = 0;
        for (int u = 0; u < width; ++u) {
          const std::vector<int>& cand = tiles[u / tile_px];
          const RaySample want =
              world.trace(origin, row0 + step * double(u), 1.0 / f, cand.data(), int(cand.size()), filter);
          ASSERT_EQ(std::memcmp(&got[u].radiance, &want.radiance, sizeof(float)), 0) << "row " << row << " px " << u;
          ASSERT_EQ(std::memcmp(&got[u].t, &want.t, sizeof(float)), 0) << "row " << row << " px " << u;
          ASSERT_EQ(got[u].obstacle, want.obstacle) << "row " << row << " px " << u;
          ground += want.obstacle == RaySample::kGround;
        }
        EXPECT_GT(ground, width / 2) << "row " << row;
      }
    }
  }
}

// On rolling ground the renderer starts each row's search for the ground where the row below met
// it (World::rows_bound_each_other): the rays must meet the same surface points as a search from
// scratch, over hills steep enough to hide ground behind their crests, with obstacles in view.
TEST(World, ARowBoundedByTheRowBelowMeetsTheSameGround) {
  WorldOptions o;
  o.terrain.undulation_m = 0.4;
  o.terrain.undulation_wavelength_m = 25.0;
  o.terrain.grade_north = 0.03;
  const World world(o, {trash_can(8.0, 0.5), rock(5.0, -1.5), post(14.0, 1.0)});
  const Eigen::Vector3d origin(0.0, 0.0, world.ground_height_m(0.0, 0.0) + 1.4);
  // Camera looking east, pitched down 0.1 rad and rolled a little: x right, y down, z forward.
  const double pitch = 0.1, roll = 0.05;
  const Eigen::Vector3d forward(std::cos(pitch), 0.0, -std::sin(pitch));
  const Eigen::Vector3d right0(0.0, -1.0, 0.0), down0 = forward.cross(right0).normalized();
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0;
  const Eigen::Vector3d down = forward.cross(right).normalized();
  ASSERT_TRUE(world.rows_bound_each_other(down));
  EXPECT_FALSE(world.rows_bound_each_other(right));  // image-down along the ground: no bound
  EXPECT_FALSE(World({}, {}).rows_bound_each_other(down));  // flat ground needs none
  const int width = 400, height = 300, tile_px = 16;
  const double f = 350.0;
  std::vector<std::vector<int>> tiles((width + tile_px - 1) / tile_px, std::vector<int>{0, 1, 2});
  const Eigen::Vector3d step = right / f;
  std::vector<double> below(width), here(width);
  int compared = 0, moved = 0, relabelled = 0;
  for (int v = height - 1; v >= 0; --v) {
    const Eigen::Vector3d row0 = forward + down * ((v - 0.5 * height) / f) - step * (0.5 * (width - 1));
    std::vector<RaySample> bounded(width), free(width);
    world.trace_row(origin, row0, step, width, 1.0 / f, tiles.data(), tile_px, TextureFilter::kAlongView,
                    bounded.data(), v < height - 1 ? below.data() : nullptr, here.data());
    world.trace_row(origin, row0, step, width, 1.0 / f, tiles.data(), tile_px, TextureFilter::kAlongView, free.data());
    std::swap(below, here);
    for (int u = 0; u < width; ++u) {
      if (bounded[u].obstacle != free[u].obstacle) {
        ++relabelled;
        continue;
      }
      if (free[u].obstacle != RaySample::kGround) continue;
      ++compared;
      if (std::abs(bounded[u].t - free[u].t) > 1e-5f * free[u].t) ++moved;
    }
  }
  EXPECT_GT(compared, width * height / 3);
  EXPECT_EQ(moved, 0);
  EXPECT_LE(relabelled, width * height / 10000) << "of " << width * height;
}

TEST(World, SceneFileBuildsTheWorld) {
  const World w = parse_world(R"(world:
  sun_elevation_rad: 0.4
  terrain: {grade_east: 0.02}
obstacles:
  - {kind: trash_can, east_m: 12.0, north_m: 1.0}
  - {kind: rock, east_m: 8.0, north_m: -2.0, radius_m: 0.5}
  - {kind: box, east_m: 15.0, north_m: 3.0, length_m: 1.2, width_m: 0.5}
  - {kind: post, east_m: 20.0, north_m: -1.0, height_m: 2.0}
  - {kind: grass, east_m: 30.0, north_m: 0.0, width_m: 3.0, yaw_rad: 1.5}
  - {kind: bush, east_m: 35.0, north_m: 2.0, height_m: 1.1}
)",
                              "scene.yaml");
  EXPECT_DOUBLE_EQ(w.options().sun_elevation_rad, 0.4);
  EXPECT_DOUBLE_EQ(w.options().terrain.grade_east, 0.02);
  ASSERT_EQ(w.obstacles().size(), 6u);
  EXPECT_EQ(w.obstacles()[0].kind, ObstacleKind::kTrashCan);
  EXPECT_DOUBLE_EQ(w.obstacles()[1].radius_m, 0.5);
  EXPECT_DOUBLE_EQ(w.obstacles()[1].height_m, 0.35);  // the rock's default
  EXPECT_NEAR(w.obstacles()[2].radius_m, 0.5 * std::hypot(1.2, 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(w.obstacles()[3].height_m, 2.0);
  const Obstacle& g = w.obstacles()[4];
  EXPECT_EQ(g.kind, ObstacleKind::kGrass);
  EXPECT_TRUE(g.traversable);
  EXPECT_DOUBLE_EQ(g.length_m, 3.0);  // the default
  EXPECT_DOUBLE_EQ(g.width_m, 3.0);
  EXPECT_DOUBLE_EQ(g.height_m, 0.5);
  EXPECT_EQ(w.obstacles()[5].kind, ObstacleKind::kBush);
  EXPECT_FALSE(w.obstacles()[5].traversable);
  EXPECT_DOUBLE_EQ(w.obstacles()[5].radius_m, 0.5);  // the default
  EXPECT_DOUBLE_EQ(w.obstacles()[5].height_m, 1.1);
}

// The first blade along a ray by brute force: every blade of the patch, each a sheared cylinder
// (side and top cap), none skipped.
double first_blade_t(const std::vector<Blade>& blades, double base_m, const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& b : blades) {
    // The offset from the axis at height z is linear in t: p + t q.
    const Eigen::Vector2d lean(b.lean_east, b.lean_north);
    const Eigen::Vector2d p = Eigen::Vector2d(o.x() - b.east_m, o.y() - b.north_m) - lean * (o.z() - base_m);
    const Eigen::Vector2d q = Eigen::Vector2d(d.x(), d.y()) - lean * d.z();
    const double a = q.squaredNorm(), bb = p.dot(q), c = p.squaredNorm() - b.radius_m * b.radius_m;
    const double disc = bb * bb - a * c;
    if (a > 0.0 && disc >= 0.0) {
      const double t = (-bb - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 0.0 && z >= b.bottom_m && z <= b.top_m) best = std::min(best, t);
    }
    if (d.z() < 0.0 && o.z() > b.top_m) {  // onto the top
      const double t = (b.top_m - o.z()) / d.z();
      const Eigen::Vector2d at = p + t * q;
      if (at.norm() <= b.radius_m) best = std::min(best, t);
    }
  }
  return best;
}

TEST(World, TheFirstBladeAlongARayIsTheNearestOfThemAll) {
  // A grass patch turned off the axes and a bush, on graded ground: the walk through a stand's
  // lattice must meet the very blade a search of all its blades finds, from any side and height.
  WorldOptions wo;
  wo.terrain.grade_east = 0.05;
  const World w(wo, {grass(10.0, 2.0, 3.0, 2.0, 0.5, 0.4), bush(20.0, -3.0, 0.6, 1.0)});
  EXPECT_TRUE(w.obstacles()[0].traversable);  // grass is driven through, a bush steered around
  EXPECT_FALSE(w.obstacles()[1].traversable);
  for (int stand = 0; stand < 2; ++stand) {
    const auto blades = w.blades(stand);
    ASSERT_FALSE(blades.empty());
    const Obstacle& ob = w.obstacles()[std::size_t(stand)];
    const double cells = stand == 0 ? 3.0 * 2.0 / 0.0025 : std::numbers::pi * 0.6 * 0.6 / 0.0025;
    EXPECT_GT(double(blades.size()), (stand == 0 ? 0.75 : 0.85) * cells) << to_string(ob.kind);  // 85 % / every cell, less the edges
    EXPECT_LT(double(blades.size()), (stand == 0 ? 0.9 : 1.0) * cells) << to_string(ob.kind);
    const double base = w.base_height_m(stand);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int hits = 0, misses = 0;
    for (int k = 0; k < 3000; ++k) {
      // From a ring around the stand, 0.2 to 3 m up, towards a point in or near it.
      const double az = std::numbers::pi * unit(rng);
      const Eigen::Vector3d o(ob.east_m + 6.0 * std::cos(az), ob.north_m + 6.0 * std::sin(az), base + 1.6 + 1.4 * unit(rng));
      const Eigen::Vector3d aim(ob.east_m + 1.1 * ob.radius_m * unit(rng), ob.north_m + 1.1 * ob.radius_m * unit(rng),
                                base + ob.height_m * (0.6 + 0.6 * unit(rng)));
      const Eigen::Vector3d d = (aim - o) * (1.0 + 0.5 * unit(rng));
      int which = -5;
      const double t = w.intersect_obstacles(o, d, &which);
      const double expect = first_blade_t(blades, base, o, d);
      const double other = first_blade_t(w.blades(1 - stand), w.base_height_m(1 - stand), o, d);
      if (other < expect) continue;  // the other stand stands in front
      if (std::isinf(expect)) {
        EXPECT_TRUE(std::isinf(t)) << to_string(ob.kind) << " ray " << k << " hit " << which << " at " << t << " where no blade is";
        ++misses;
      } else {
        ASSERT_EQ(which, stand) << "ray " << k;
        EXPECT_NEAR(t, expect, 1e-9 * expect) << to_string(ob.kind) << " ray " << k;
        ++hits;
      }
    }
    // Both kinds were tried: rays that find a gap and rays that meet a blade.
    EXPECT_GT(hits, 3000 / 4) << to_string(ob.kind);
    EXPECT_GT(misses, 3000 / 50) << to_string(ob.kind);
  }
}

TEST(World, TallGrassHidesTheGroundBehindItAndShadesTheGroundUnderIt) {
  // Looked at level from the side, 2 m of grass leaves little ground showing, along its sides or
  // across them; from above most of the ground between the blades shows. The sun straight up
  // lights the ground under the blades as much as shows from above.
  WorldOptions wo;
  wo.sun_elevation_rad = std::numbers::pi / 2;
  const World w(wo, {grass(0.0, 0.0, 2.0, 2.0, 0.5, 0.0)});
  int through_x = 0, through_y = 0, through_top = 0, n = 0;
  double lit = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double y = -0.9 + 1.8 * (k + 0.5) / 400.0;
    through_x += std::isinf(w.intersect_obstacles({-5.0, y, 0.2}, {1.0, 0.0, 0.0})) ? 1 : 0;
    through_y += std::isinf(w.intersect_obstacles({y, -5.0, 0.2}, {0.0, 1.0, 0.0})) ? 1 : 0;
    for (int j = 0; j < 10; ++j) {
      const double x = -0.9 + 1.8 * (j + 0.5) / 10.0;
      const double t = w.intersect_obstacles({x, y, 3.0}, {0.0, 0.0, -1.0});
      through_top += t > 3.0 ? 1 : 0;  // reaches the ground (the blades' roots are sunk below it)
      lit += w.ground_sunlight(x, y);
      ++n;
    }
  }
  EXPECT_LT(through_x, 400 / 50) << "of 400 level rays along the patch's length";
  EXPECT_LT(through_y, 400 / 50) << "of 400 level rays across it";
  EXPECT_GT(through_top, n / 2) << "of " << n << " rays straight down";
  EXPECT_LT(through_top, n * 9 / 10);
  // The ground inside a blade's root counts lit (its shadow ray starts inside the blade); no ray
  // from above sees it: about 4 % of the ground.
  EXPECT_NEAR(lit / n, double(through_top) / n + 0.04, 0.03);
  EXPECT_DOUBLE_EQ(w.ground_sunlight(3.0, 0.0), 1.0);  // outside the patch, full sun
}

TEST(World, SceneFileErrorsNameTheFileLineAndKey) {
  auto error_of = [](const std::string& text) {
    try {
      parse_world(text, "scene.yaml");
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("obstacles:\n  - {kind: tree, east_m: 1}\n"),
            "scene.yaml:2: 'obstacles[0].kind' = 'tree' is not one of: trash_can, rock, box, post, grass, bush");
  EXPECT_NE(error_of("obstacles:\n  - {kind: rock}\n  - {kind: rock, radius_m: -1}\n").find("scene.yaml:3:"),
            std::string::npos);
  EXPECT_NE(error_of("world:\n  sun_elevation_rad: 3\n").find("'world.sun_elevation_rad' = 3.0 rad is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("trees: []\n").find("scene.yaml:1: unknown key 'trees'"), std::string::npos);
  EXPECT_NE(error_of("obstacles: [\n").find("scene.yaml:"), std::string::npos);
}

}  // namespace
}  // namespace sleipnir::sim

namespace sleipnir::sim {
namespace {

TEST(World, ShippedConfigDocumentsTheDefaults) {
  // config/sleipnir.yaml states every default; its sim.camera and sim.world must not drift from the code.
  const auto config = core::ConfigFile::load(sleipnir::core::source_dir().string() + "/config/sleipnir.yaml");
  const auto cam = config.section<StereoCameraOptions>("sim.camera");
  const auto world = config.section<WorldOptions>("sim.world");
  EXPECT_EQ(StereoCameraOptions::params().to_json(cam), StereoCameraOptions::params().to_json(StereoCameraOptions{}));
  EXPECT_EQ(WorldOptions::params().to_json(world), WorldOptions::params().to_json(WorldOptions{}));
}

}  // namespace
}  // namespace sleipnir::sim
