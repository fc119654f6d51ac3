#include "sleipnir/telemetry/foxglove_schemas.hpp"

#include <cmath>
#include <cstdint>

namespace sleipnir::telemetry {

using nlohmann::json;

namespace {

json time_schema() {
  return {{"type", "object"},
          {"title", "time"},
          {"properties", {{"sec", {{"type", "integer"}, {"minimum", 0}}}, {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}
json number(const std::string& doc) { return {{"type", "number"}, {"description", doc}}; }
json integer(const std::string& doc) { return {{"type", "integer"}, {"description", doc}}; }
json string(const std::string& doc) { return {{"type", "string"}, {"description", doc}}; }
json vector3() {
  return {{"title", "foxglove.Vector3"}, {"type", "object"},
          {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}, {"z", {{"type", "number"}}}}},
          {"required", {"x", "y", "z"}}};
}
json quaternion() {
  return {{"title", "foxglove.Quaternion"}, {"type", "object"},
          {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}, {"z", {{"type", "number"}}}, {"w", {{"type", "number"}}}}},
          {"required", {"x", "y", "z", "w"}}};
}
json pose() {
  return {{"title", "foxglove.Pose"}, {"type", "object"},
          {"properties", {{"position", vector3()}, {"orientation", quaternion()}}},
          {"required", {"position", "orientation"}}};
}
std::string object(const std::string& title, const std::string& doc, json properties, json required) {
  return json{{"title", title}, {"description", doc}, {"type", "object"}, {"properties", std::move(properties)},
              {"required", std::move(required)}}
      .dump();
}

}  // namespace

json foxglove_time(double t_s) {
  const auto us = std::int64_t(std::llround(std::max(0.0, t_s) * 1e6));
  return {{"sec", us / 1000000}, {"nsec", (us % 1000000) * 1000}};
}

std::string compressed_image_schema() {
  return object("foxglove.CompressedImage", "A compressed image",
                {{"timestamp", time_schema()},
                 {"frame_id", string("frame of the camera")},
                 {"data", {{"type", "string"}, {"contentEncoding", "base64"}}},
                 {"format", string("png or jpeg")}},
                {"timestamp", "frame_id", "data", "format"});
}

std::string location_fix_schema() {
  return object("foxglove.LocationFix", "A GPS fix as the stack's receiver decoded it",
                {{"timestamp", time_schema()},
                 {"frame_id", string("gps")},
                 {"latitude", number("deg")},
                 {"longitude", number("deg")},
                 {"altitude", number("m above the WGS84 ellipsoid (else mean sea level)")},
                 {"position_covariance", {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 9}, {"maxItems", 9}}},
                 {"position_covariance_type", {{"oneOf", json::array({{{"const", 0}}, {{"const", 1}}, {{"const", 2}}, {{"const", 3}}})}}}},
                {"timestamp", "frame_id", "latitude", "longitude", "altitude", "position_covariance", "position_covariance_type"});
}

std::string pose_in_frame_schema() {
  return object("foxglove.PoseInFrame", "A pose in the route's ENU frame",
                {{"timestamp", time_schema()}, {"frame_id", string("enu")}, {"pose", pose()}},
                {"timestamp", "frame_id", "pose"});
}

std::string frame_transform_schema() {
  return object("foxglove.FrameTransform", "A transform from the route's ENU frame to the vehicle",
                {{"timestamp", time_schema()},
                 {"parent_frame_id", string("enu")},
                 {"child_frame_id", string("base_link (the estimate) or truth (simulation)")},
                 {"translation", vector3()},
                 {"rotation", quaternion()}},
                {"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"});
}

std::string grid_schema() {
  return object("foxglove.Grid", "The obstacle grid's certainty (0..255) around the vehicle, ENU",
                {{"timestamp", time_schema()},
                 {"frame_id", string("enu")},
                 {"pose", pose()},
                 {"column_count", integer("cells per row")},
                 {"cell_size", {{"type", "object"}, {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}}}, {"required", {"x", "y"}}}},
                 {"row_stride", integer("bytes per row")},
                 {"cell_stride", integer("bytes per cell")},
                 {"fields", {{"type", "array"}, {"items", {{"type", "object"}, {"required", {"name", "offset", "type"}}}}}},
                 {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}},
                {"timestamp", "frame_id", "pose", "column_count", "cell_size", "row_stride", "cell_stride", "fields", "data"});
}

std::string geojson_schema() {
  return object("foxglove.GeoJSON", "GeoJSON for the Map panel", {{"geojson", string("GeoJSON text")}}, {"geojson"});
}

std::string can_frame_schema() {
  return object("sleipnir.CanFrame", "A CAN frame and its decoding through config/atv.dbc",
                {{"timestamp", time_schema()},
                 {"direction", string("rx (the stack received it) or tx (the stack sent it)")},
                 {"id", integer("11 or 29 bits")},
                 {"extended", {{"type", "boolean"}}},
                 {"data", string("payload, hex")},
                 {"message", string("the DBC message, empty when unknown")},
                 {"signals", {{"type", "object"}, {"description", "physical value of each signal, in its DBC unit"}}}},
                {"timestamp", "direction", "id", "extended", "data", "message", "signals"});
}

std::string actuator_command_schema() {
  return object("sleipnir.ActuatorCommand", "What a control cycle commanded",
                {{"timestamp", time_schema()},
                 {"steering_angle_rad", number("front wheel angle, left positive")},
                 {"throttle", number("0..1")},
                 {"brake", number("0..1")},
                 {"mode", string("no pose, crawl, route, vfh, ompl_path or stop")},
                 {"reason", string("the avoidance decision's reason")},
                 {"station_m", number("along the route")},
                 {"supervisor", string("the safety supervisor's state")}},
                {"timestamp", "steering_angle_rad", "throttle", "brake", "mode"});
}

std::string steering_decision_schema() {
  return object("sleipnir.SteeringDecision", "The heading and speed chosen by VFH+ with the corridor (or OMPL)",
                {{"timestamp", time_schema()},
                 {"mode", string("vfh, ompl_path or stop")},
                 {"heading_rad", number("chosen heading, ENU yaw")},
                 {"heading_offset_rad", number("chosen heading minus the vehicle's yaw, left positive")},
                 {"target_heading_rad", number("direction of the corridor's lookahead point, ENU yaw")},
                 {"speed_mps", number("target speed")},
                 {"speed_profile_mps", number("speed profile's limit")},
                 {"speed_clearance_mps", number("limit for the valley's clearance")},
                 {"speed_turn_mps", number("limit for the turn")},
                 {"obstacle_distance_m", number("nearest obstacle covering the chosen direction (-1: none)")},
                 {"reason", string("why this mode and which limit is active")}},
                {"timestamp", "mode", "heading_rad", "speed_mps", "reason"});
}

std::string polar_histogram_schema() {
  return object("sleipnir.PolarHistogram", "VFH+'s polar histogram of the step (sector k centred on k * width, ENU yaw)",
                {{"timestamp", time_schema()},
                 {"sector_width_rad", number("")},
                 {"values", {{"type", "array"}, {"items", {{"type", "number"}}}}},
                 {"binary", {{"type", "array"}, {"items", {{"type", "integer"}}}, {"description", "1: blocked"}}},
                 {"masked", {{"type", "array"}, {"items", {{"type", "integer"}}}, {"description", "1: blocked or out of turning reach"}}},
                 {"chosen_sector", integer("-1: none")},
                 {"chosen_direction_rad", number("ENU yaw")},
                 {"vehicle_yaw_rad", number("ENU yaw")}},
                {"timestamp", "sector_width_rad", "values", "chosen_sector"});
}

std::string supervisor_event_schema() {
  return object("sleipnir.SupervisorEvent", "A state change of the safety supervisor",
                {{"timestamp", time_schema()},
                 {"from", string("running, degraded, stopping, stopped, disabled")},
                 {"to", string("")},
                 {"cause", string("")},
                 {"reason", string("")}},
                {"timestamp", "from", "to", "cause", "reason"});
}

}  // namespace sleipnir::telemetry
