#pragma once
// The optics the mirror-box tests render through: distortion like an 8 mm lens on the half-view
// (about 15 px at the corners) and a few tenths of a degree of error in each mirror.

#include "sleipnir/sim/mirror_box_optics.hpp"

namespace sleipnir::testing {

inline sim::MirrorBoxOptics lens_and_mirrors() {
  sim::MirrorBoxOptics m;
  m.k1 = -0.12;
  m.k2 = 0.03;
  m.p1 = 0.0008;
  m.p2 = -0.0005;
  m.upper_rx_deg = 0.3;
  m.upper_ry_deg = -0.2;
  m.upper_rz_deg = 0.25;
  m.lower_rx_deg = -0.4;
  m.lower_ry_deg = 0.15;
  m.lower_rz_deg = -0.1;
  return m;
}

}  // namespace sleipnir::testing
