#include "sleipnir/navigation/corridor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <GeographicLib/LocalCartesian.hpp>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::navigation {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
using BSegment = bg::model::segment<BPoint>;

// Two R-trees (Boost.Geometry): the centerline segments, for the nearest segment, and each
// segment's band-plus-discs bounding box, for the segments whose band may hold a point.
struct Corridor::Index {
  bgi::rtree<std::pair<BSegment, std::size_t>, bgi::rstar<16>> centerline;
  bgi::rtree<std::pair<BBox, std::size_t>, bgi::rstar<16>> bands;
};

struct Corridor::Geo {
  GeographicLib::LocalCartesian local;
};

namespace {

struct SegmentHit {
  double distance_m;  // from the centerline segment
  double t;           // fraction along the segment of the nearest point
  double along_m;     // distance along the segment of the nearest point
  double side;        // +1 left of travel, -1 right, 0 on the line
  Eigen::Vector2d nearest;
};

SegmentHit hit_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = 0.0;
  if (len2 > 0.0) t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  const Eigen::Vector2d q = a + t * ab;
  const double cross = ab.x() * (p.y() - a.y()) - ab.y() * (p.x() - a.x());
  return {(p - q).norm(), t, t * std::sqrt(len2), cross > 0 ? 1.0 : (cross < 0 ? -1.0 : 0.0), q};
}

}  // namespace

Corridor::Corridor(Route route) : route_(std::move(route)), index_(std::make_unique<Index>()), geo_(std::make_unique<Geo>()) {
  if (route_.waypoints.size() < 2) {
    throw core::InputError(route_.source, "", "a corridor needs at least two waypoints");
  }
  const auto& w0 = route_.waypoints.front();
  geo_->local.Reset(w0.latitude_deg, w0.longitude_deg, 0.0);
  points_.reserve(route_.waypoints.size());
  stations_.reserve(route_.waypoints.size());
  double s = 0.0;
  for (std::size_t i = 0; i < route_.waypoints.size(); ++i) {
    const auto& w = route_.waypoints[i];
    points_.push_back(to_enu(w.latitude_deg, w.longitude_deg));
    if (i > 0) s += (points_[i] - points_[i - 1]).norm();
    stations_.push_back(s);
  }
  std::vector<std::pair<BSegment, std::size_t>> segs;
  std::vector<std::pair<BBox, std::size_t>> boxes;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const auto& a = points_[i];
    const auto& b = points_[i + 1];
    const double r = half_width_m(i);
    segs.emplace_back(BSegment(BPoint(a.x(), a.y()), BPoint(b.x(), b.y())), i);
    boxes.emplace_back(BBox(BPoint(std::min(a.x(), b.x()) - r, std::min(a.y(), b.y()) - r),
                            BPoint(std::max(a.x(), b.x()) + r, std::max(a.y(), b.y()) + r)),
                       i);
  }
  // Packing construction (bulk load) gives a better tree than one insertion at a time.
  index_->centerline = decltype(index_->centerline)(segs.begin(), segs.end());
  index_->bands = decltype(index_->bands)(boxes.begin(), boxes.end());
}

Corridor::~Corridor() = default;
Corridor::Corridor(Corridor&&) noexcept = default;
Corridor& Corridor::operator=(Corridor&&) noexcept = default;

Eigen::Vector2d Corridor::to_enu(double latitude_deg, double longitude_deg) const {
  double e = 0, n = 0, u = 0;
  geo_->local.Forward(latitude_deg, longitude_deg, 0.0, e, n, u);
  return {e, n};
}

GeodeticPoint Corridor::to_geodetic(const Eigen::Vector2d& enu_m) const {
  GeodeticPoint g;
  geo_->local.Reverse(enu_m.x(), enu_m.y(), 0.0, g.latitude_deg, g.longitude_deg, g.height_m);
  return g;
}

CorridorQuery Corridor::query(const Eigen::Vector2d& p) const {
  CorridorQuery q;
  double best = std::numeric_limits<double>::infinity();
  const BPoint bp(p.x(), p.y());
  // Ties (at a shared waypoint) go to the lower segment index so that stations stay monotone.
  auto consider = [&](std::size_t i, const SegmentHit& h) {
    if (h.distance_m < best - 1e-9 || (std::abs(h.distance_m - best) <= 1e-9 && i < q.segment)) {
      best = h.distance_m;
      q.segment = i;
      q.station_m = stations_[i] + h.along_m;
      q.lateral_offset_m = h.side * h.distance_m;
      q.nearest_centerline_point = h.nearest;
    }
  };
  // The bands whose boxes hold the point: depth into each, and a first nearest centerline.
  double depth = -std::numeric_limits<double>::infinity();
  for (auto it = index_->bands.qbegin(bgi::intersects(bp)); it != index_->bands.qend(); ++it) {
    const std::size_t i = it->second;
    const SegmentHit h = hit_segment(points_[i], points_[i + 1], p);
    depth = std::max(depth, half_width_m(i) - h.distance_m);
    consider(i, h);
  }
  if (std::isfinite(best)) {
    // Any nearer centerline lies within `best` of the point: a small box query finds them all.
    const BBox around(BPoint(p.x() - best, p.y() - best), BPoint(p.x() + best, p.y() + best));
    for (auto it = index_->centerline.qbegin(bgi::intersects(around)); it != index_->centerline.qend(); ++it) {
      const std::size_t i = it->second;
      consider(i, hit_segment(points_[i], points_[i + 1], p));
    }
  } else {
    for (auto it = index_->centerline.qbegin(bgi::nearest(bp, 1)); it != index_->centerline.qend(); ++it) {
      const std::size_t n = it->second;
      for (std::size_t i = n > 0 ? n - 1 : 0; i <= std::min(n + 1, segment_count() - 1); ++i) {
        consider(i, hit_segment(points_[i], points_[i + 1], p));
      }
    }
  }
  // Inside, depth is the largest depth into any band (a conservative bound on the distance to the
  // union's edge). Outside every band box, the distance to the corridor is the least distance to a
  // band: the few nearest centerlines hold it.
  depth = std::max(depth, half_width_m(q.segment) - best);
  if (depth < 0.0) {
    for (auto it = index_->centerline.qbegin(bgi::nearest(bp, 4)); it != index_->centerline.qend(); ++it) {
      const std::size_t i = it->second;
      depth = std::max(depth, half_width_m(i) - hit_segment(points_[i], points_[i + 1], p).distance_m);
    }
  }
  q.boundary_distance_m = depth;
  q.inside = depth >= 0.0;
  return q;
}

bool Corridor::contains(const Eigen::Vector2d& p) const {
  for (auto it = index_->bands.qbegin(bgi::intersects(BPoint(p.x(), p.y()))); it != index_->bands.qend(); ++it) {
    const std::size_t i = it->second;
    if (hit_segment(points_[i], points_[i + 1], p).distance_m <= half_width_m(i)) return true;
  }
  return false;
}

CorridorQuery Corridor::query_near_station(const Eigen::Vector2d& p, double min_station_m, double max_station_m) const {
  const std::size_t first = segment_at_station(min_station_m);
  const std::size_t last = segment_at_station(max_station_m);
  CorridorQuery q;
  double best = std::numeric_limits<double>::infinity();
  double depth = -std::numeric_limits<double>::infinity();
  for (std::size_t i = first; i <= last; ++i) {
    const SegmentHit h = hit_segment(points_[i], points_[i + 1], p);
    if (h.distance_m < best - 1e-9) {
      best = h.distance_m;
      q.segment = i;
      q.station_m = stations_[i] + h.along_m;
      q.lateral_offset_m = h.side * h.distance_m;
      q.nearest_centerline_point = h.nearest;
    }
    depth = std::max(depth, half_width_m(i) - h.distance_m);
  }
  q.boundary_distance_m = depth;
  q.inside = depth >= 0.0;
  return q;
}

std::size_t Corridor::segment_at_station(double s) const {
  if (s <= 0.0) return 0;
  // The first waypoint whose station exceeds s ends the segment that holds s.
  const auto it = std::upper_bound(stations_.begin(), stations_.end(), s);
  const std::size_t end = std::size_t(it - stations_.begin());
  return std::min(end == 0 ? 0 : end - 1, segment_count() - 1);
}

Eigen::Vector2d Corridor::point_at_station(double s) const {
  s = std::clamp(s, 0.0, length_m());
  const std::size_t i = segment_at_station(s);
  const double len = stations_[i + 1] - stations_[i];
  const double t = len > 0.0 ? (s - stations_[i]) / len : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Corridor::heading_at_station_rad(double s) const {
  std::size_t i = segment_at_station(std::clamp(s, 0.0, length_m()));
  // A zero-length segment has no direction: take the next one that has (or the previous at the end).
  std::size_t j = i;
  while (j + 1 < points_.size() && (points_[j + 1] - points_[j]).norm() < 1e-9) ++j;
  if (j + 1 >= points_.size()) {
    j = i;
    while (j > 0 && (points_[j + 1] - points_[j]).norm() < 1e-9) --j;
  }
  const Eigen::Vector2d d = points_[j + 1] - points_[j];
  return std::atan2(d.y(), d.x());
}

std::vector<Eigen::Vector2d> Corridor::segment_outline(std::size_t i, int points_per_semicircle) const {
  const int n = std::max(points_per_semicircle, 2);
  const Eigen::Vector2d a = points_[i], b = points_[i + 1];
  const double r = half_width_m(i);
  const Eigen::Vector2d d = b - a;
  const double yaw = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(2 * (n + 1));
  // Counter-clockwise: right side a->b, the semicircle around b, left side b->a, around a.
  for (int k = 0; k <= n; ++k) {
    const double ang = yaw - std::numbers::pi / 2 + std::numbers::pi * k / n;
    poly.push_back(b + r * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
  }
  for (int k = 0; k <= n; ++k) {
    const double ang = yaw + std::numbers::pi / 2 + std::numbers::pi * k / n;
    poly.push_back(a + r * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
  }
  return poly;
}

std::vector<std::vector<Eigen::Vector2d>> Corridor::segment_outlines(int points_per_semicircle) const {
  std::vector<std::vector<Eigen::Vector2d>> out;
  out.reserve(segment_count());
  for (std::size_t i = 0; i < segment_count(); ++i) out.push_back(segment_outline(i, points_per_semicircle));
  return out;
}

}  // namespace sleipnir::navigation
