# The ATV's CAN side: the bus the stack drives on and the emulated actuator ECU of the simulator.
# The wire format itself (ids, bits, scaling, ranges) is config/atv.dbc, the single source of truth.
# `sleipnir config` lists every key with its unit, default and allowed range.

can:
  # The vehicle's bus: socketcan:IFACE (can0, vcan0) or slcan:DEVICE@BITRATE for a USB-CAN
  # adapter speaking slcan (bitrates 10000 20000 50000 100000 125000 250000 500000 800000 1000000).
  bus: slcan:/dev/ttyACM0@500000
  # DBC file of the ATV protocol, relative to the project folder.
  dbc: config/atv.dbc
  # Interface name written in candump logs (`sleipnir can record`).
  log_interface: can0

sim:
  actuator_ecu:
    # Fail-safe deadlines (s): a command older than command_timeout_s, a heartbeat gap longer than
    # heartbeat_timeout_s or an e-stop report gap longer than estop_timeout_s latches a fault:
    # throttle closed, fault_brake applied, steering held.
    command_timeout_s: 0.2
    heartbeat_timeout_s: 0.2
    estop_timeout_s: 0.5
    # ActuatorFeedback and WheelSpeed are sent every feedback_period_s (50 Hz).
    feedback_period_s: 0.02
    # Brake force fractions: on a fault or DISABLE, and held in standby and PAUSE.
    fault_brake: 1.0
    hold_brake: 0.6
    # Actuator dynamics: first order with a time constant (s), speed limited.
    steering_limit_rad: 0.6
    steering_time_constant_s: 0.08
    steering_rate_max_radps: 1.2
    throttle_time_constant_s: 0.05
    throttle_rate_max_per_s: 4.0
    brake_time_constant_s: 0.05
    brake_rate_max_per_s: 6.0
