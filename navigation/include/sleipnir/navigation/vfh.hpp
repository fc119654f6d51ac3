#pragma once
// VFH+ (I. Ulrich and J. Borenstein, "VFH+: Reliable Obstacle Avoidance for Fast Mobile Robots",
// ICRA 1998), on the polar histogram of the vector field histogram (Borenstein and Koren 1991):
//   1. primary histogram: obstacles enlarged by the vehicle's half-width plus a safety margin;
//   2. binary histogram with two-threshold hysteresis (tau_low, tau_high);
//   3. masked histogram: directions the vehicle cannot reach at its minimum turning radius are blocked;
//   4. valleys of free sectors; candidate directions from wide valleys (both borders + s_max/2, and
//      the target if inside) and narrow ones (the centre);
//   5. the cost g(c) = mu1 D(c, target) + mu2 D(c, heading) + mu3 D(c, previous), mu1 > mu2 + mu3.
// Directions are in whatever frame the obstacles and the target are given in (ENU yaw in the
// heading selector, body azimuth for a single image).

#include <string>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/polar_histogram.hpp"

namespace sleipnir::navigation {

struct VfhOptions {
  int sectors = 72;
  double threshold_low = 2.0;
  double threshold_high = 5.0;
  double vehicle_half_width_m = 0.7;
  double safety_margin_m = 0.5;
  double min_turn_radius_m = 3.0;
  double lateral_accel_mps2 = 2.0;
  double wide_valley_rad = 0.35;
  double mu_target = 5.0;
  double mu_heading = 2.0;
  double mu_previous = 2.0;

  static const core::ParamTable<VfhOptions>& params();
  /// Throws core::InputError when mu_target <= mu_heading + mu_previous or thresholds are inverted.
  void validate(const std::string& source = "vfh") const;
  double enlargement_m() const { return vehicle_half_width_m + safety_margin_m; }
  double turn_radius_m(double speed_mps) const;
};

/// A run of free sectors [start, start + width - 1] (indices wrap round).
struct Valley {
  int start = 0;
  int width = 0;
  bool contains(int sector, int sectors) const { return ((sector - start) % sectors + sectors) % sectors < width; }
  int end(int sectors) const { return (start + width - 1) % sectors; }
};

/// VFH+ step 2: hysteresis on `primary` into `binary` (1 blocked, 0 free; unknown sectors blocked).
void binary_histogram(const PolarHistogram& primary, double threshold_low, double threshold_high,
                      std::vector<unsigned char>& binary);

/// VFH+ step 3: limits (rad, relative to the heading; right negative, left positive) beyond which
/// the turning circles of radius `turn_radius_m` are blocked by an obstacle.
struct TurnLimits {
  double right_rad = -3.14159265358979;
  double left_rad = 3.14159265358979;
};
TurnLimits turning_limits(const std::vector<PolarObstacle>& obstacles, double heading_rad, double turn_radius_m,
                          double enlargement_m);
std::vector<unsigned char> masked_histogram(const PolarHistogram& h, const std::vector<unsigned char>& binary,
                                            double heading_rad, const TurnLimits& limits);

/// VFH+ step 4: the valleys of a masked histogram (one valley of all sectors when nothing is blocked).
std::vector<Valley> find_valleys(const std::vector<unsigned char>& masked);

/// VFH+ step 5 candidates: for each valley, its centre when narrow (width <= s_max sectors), else
/// the sectors s_max / 2 inside each border, and the target sector when the valley holds it.
std::vector<int> candidate_sectors(const std::vector<Valley>& valleys, int sectors, int target_sector, int s_max);

/// VFH+ cost, equation (13) of Ulrich and Borenstein.
double vfh_cost(int candidate, int target, int heading, int previous, int sectors, const VfhOptions& o);

struct VfhResult {
  bool found = false;
  int sector = -1;
  double direction_rad = 0.0;
  double cost = 0.0;
  Valley valley;                       // the valley holding the chosen direction
  double valley_width_rad = 0.0;
  double obstacle_distance_m = 0.0;    // nearest obstacle whose enlarged disc covers the chosen direction (inf: none)
  TurnLimits limits;
  std::vector<Valley> valleys;
  std::vector<int> candidates;
  std::vector<unsigned char> binary, masked;
};

/// The VFH+ steps with the state they carry between frames (binary histogram, previous choice).
class VfhPlus {
 public:
  explicit VfhPlus(VfhOptions options = {});

  /// One decision. `histogram` is filled here from `obstacles` (its known mask is kept).
  VfhResult step(const std::vector<PolarObstacle>& obstacles, PolarHistogram& histogram, double target_rad,
                 double heading_rad, double speed_mps);
  /// Forgets the hysteresis state and the previous direction.
  void reset();
  const VfhOptions& options() const { return options_; }

 private:
  VfhOptions options_;
  std::vector<unsigned char> binary_;
  int previous_ = -1;
};

}  // namespace sleipnir::navigation
