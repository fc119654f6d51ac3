#pragma once
// The CAN side of the configuration (config/sleipnir.yaml, section `can`): which bus, which DBC.

#include <string>

#include "sleipnir/core/params.hpp"

namespace sleipnir::drivers {

struct CanOptions {
  std::string bus = "slcan:/dev/ttyACM0@500000";
  std::string dbc = "config/atv.dbc";
  std::string log_interface = "can0";
  double slcan_status_period_s = 0.5;

  static const core::ParamTable<CanOptions>& params() {
    using O = CanOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(bus), "the vehicle's CAN bus: socketcan:IFACE or slcan:DEVICE@BITRATE")
                              .add(SLEIPNIR_PARAM(dbc), "DBC file defining the ATV protocol, relative to the project")
                              .add(SLEIPNIR_PARAM(log_interface), "interface name written in candump logs")
                              .add(SLEIPNIR_PARAM(slcan_status_period_s), "s", 0.0, 60.0,
                                   "an slcan adapter is asked for its status flags this often; its bus errors "
                                   "become error frames (0: never)");
    return t;
  }
};

}  // namespace sleipnir::drivers
