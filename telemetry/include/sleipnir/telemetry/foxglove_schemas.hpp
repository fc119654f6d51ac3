#pragma once
// The JSON Schemas of the messages sleipnir publishes: the Foxglove ones it uses (their fields and
// required fields as Foxglove publishes them in @foxglove/schemas, so Foxglove's panels draw them:
// Image, Map, 3D, Plot, Raw Messages) and sleipnir's own for what Foxglove has no type for.
// tools/foxglove-check/read_mcap.js checks every Foxglove-typed message against Foxglove's schema.

#include <string>

#include <nlohmann/json.hpp>

namespace sleipnir::telemetry {

// Foxglove's types.
std::string compressed_image_schema();  // foxglove.CompressedImage
std::string location_fix_schema();      // foxglove.LocationFix
std::string pose_in_frame_schema();     // foxglove.PoseInFrame
std::string frame_transform_schema();   // foxglove.FrameTransform
std::string grid_schema();              // foxglove.Grid
std::string geojson_schema();           // foxglove.GeoJSON

// sleipnir's own.
std::string can_frame_schema();          // sleipnir.CanFrame: a frame and its DBC decoding
std::string actuator_command_schema();   // sleipnir.ActuatorCommand: a control cycle's command
std::string steering_decision_schema();  // sleipnir.SteeringDecision: the chosen heading and speed
std::string polar_histogram_schema();    // sleipnir.PolarHistogram: VFH+'s histogram of the step
std::string supervisor_event_schema();   // sleipnir.SupervisorEvent: a state change of the supervisor

/// A Foxglove time {sec, nsec} of a time on the log's clock (whole microseconds).
nlohmann::json foxglove_time(double t_s);

}  // namespace sleipnir::telemetry
