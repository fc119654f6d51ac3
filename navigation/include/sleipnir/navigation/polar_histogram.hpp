#pragma once
// The polar histogram of the vector field histogram (Borenstein and Koren 1991): k regular angular
// sectors around the vehicle, each holding the obstacle density in its direction. VFH+ (Ulrich and
// Borenstein 1998) adds every obstacle to all the sectors its enlarged disc covers.

#include <vector>

namespace sleipnir::navigation {

/// An obstacle seen from the vehicle: direction (rad, the histogram's frame), distance from the
/// vehicle's reference point (m), magnitude (the sector value it adds) and its own enlargement
/// radius (m; negative: the VFH's half-width plus safety margin).
struct PolarObstacle {
  double direction_rad = 0.0;
  double distance_m = 0.0;
  double magnitude = 0.0;
  double enlargement_m = -1.0;
};

class PolarHistogram {
 public:
  explicit PolarHistogram(int sectors = 72);

  int sectors() const { return int(values_.size()); }
  double sector_width_rad() const { return width_rad_; }
  /// The sector holding direction a (sector k is centred on k * width).
  int sector_of(double direction_rad) const;
  /// The centre direction of sector k, in [0, 2 pi).
  double direction_of(int sector) const { return sector * width_rad_; }
  /// Sector distance between a and b, the shorter way round.
  int sector_distance(int a, int b) const;

  /// VFH+ enlargement: adds `o.magnitude` to every sector within +-asin(r / distance) of its
  /// direction, r = o.enlargement_m or else `enlargement_m` (a half circle when the vehicle is
  /// inside the enlarged disc).
  void add_enlarged(const PolarObstacle& o, double enlargement_m);
  /// The half-width (rad) of the sectors an obstacle covers.
  static double enlarged_half_angle_rad(const PolarObstacle& o, double enlargement_m);
  void clear();

  double value(int sector) const { return values_[std::size_t(sector)]; }
  const std::vector<double>& values() const { return values_; }
  /// Sectors the sensors cover; an unknown sector is never free.
  bool known(int sector) const { return known_[std::size_t(sector)] != 0; }
  void set_known(int sector, bool k) { known_[std::size_t(sector)] = k ? 1 : 0; }
  void set_all_known(bool k);

 private:
  double width_rad_;
  std::vector<double> values_;
  std::vector<unsigned char> known_;
};

}  // namespace sleipnir::navigation
