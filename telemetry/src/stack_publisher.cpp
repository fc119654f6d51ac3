#include "sleipnir/telemetry/stack_publisher.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/telemetry/foxglove_schemas.hpp"

namespace sleipnir::telemetry {

using nlohmann::json;

namespace {

std::string base64(std::span<const std::uint8_t> in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = std::uint32_t(in[i]) << 16 | std::uint32_t(in[i + 1]) << 8 | in[i + 2];
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += kAlphabet[v & 63];
  }
  if (i + 1 == in.size()) {
    const std::uint32_t v = std::uint32_t(in[i]) << 16;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const std::uint32_t v = std::uint32_t(in[i]) << 16 | std::uint32_t(in[i + 1]) << 8;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += '=';
  }
  return out;
}

json quaternion_of_yaw(double yaw_rad) {
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(0.5 * yaw_rad)}, {"w", std::cos(0.5 * yaw_rad)}};
}

json pose_json(const navigation::Pose2D& p) {
  return {{"position", {{"x", p.east_m}, {"y", p.north_m}, {"z", 0.0}}}, {"orientation", quaternion_of_yaw(p.yaw_rad)}};
}

json transform(double t_s, const std::string& child, const navigation::Pose2D& p) {
  return {{"timestamp", foxglove_time(t_s)},
          {"parent_frame_id", "enu"},
          {"child_frame_id", child},
          {"translation", {{"x", p.east_m}, {"y", p.north_m}, {"z", 0.0}}},
          {"rotation", quaternion_of_yaw(p.yaw_rad)}};
}

// NaN and infinities are not JSON: -1 says "none" where a distance has none.
double finite_or(double v, double none) { return std::isfinite(v) ? v : none; }

}  // namespace

const std::vector<std::pair<std::string, ImageFormat>>& image_format_words() {
  static const std::vector<std::pair<std::string, ImageFormat>> w = {{"png", ImageFormat::kPng}, {"jpeg", ImageFormat::kJpeg}};
  return w;
}

const core::ParamTable<TelemetryOptions>& TelemetryOptions::params() {
  using O = TelemetryOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(camera_format), "how camera frames travel: png (lossless) or jpeg (smaller, for a remote view)",
           image_format_words())
      .add(SLEIPNIR_PARAM(jpeg_quality), "", 10, 100, "JPEG quality of camera frames (camera_format jpeg)")
      .add(SLEIPNIR_PARAM(disparity_max_px), "px", 1.0, 1024.0, "disparity drawn at the top of the false-colour scale")
      .add(SLEIPNIR_PARAM(grid_period_s), "s", 0.05, 60.0, "the obstacle grid is published this often")
      .add(SLEIPNIR_PARAM(grid_radius_m), "m", 2.0, 100.0, "half the side of the published grid, around the vehicle")
      .add(SLEIPNIR_PARAM(track_period_s), "s", 0.1, 60.0, "the estimated track (GeoJSON) is published this often")
      .add(SLEIPNIR_PARAM(track_spacing_m), "m", 0.01, 10.0, "a track point each time the estimate moved this far")
      .add(SLEIPNIR_PARAM(image_queue), "", 1, 64, "frames waiting for the image encoder on the vehicle; more are dropped")
      .nest(SLEIPNIR_PARAM(mcap))
      .nest(SLEIPNIR_PARAM(view));
  return t;
}

StackPublisher::StackPublisher(const navigation::Corridor& corridor, const drivers::Dbc& dbc, std::vector<MessageSink*> sinks,
                               TelemetryOptions options, bool real_time)
    : corridor_(corridor), dbc_(dbc), sinks_(std::move(sinks)), options_(options), real_time_(real_time) {
  camera_ = advertise({"/camera/image", "foxglove.CompressedImage", compressed_image_schema(), false});
  camera_right_ = advertise({"/camera/right", "foxglove.CompressedImage", compressed_image_schema(), false});
  disparity_ = advertise({"/perception/disparity", "foxglove.CompressedImage", compressed_image_schema(), false});
  fix_ = advertise({"/gps/fix", "foxglove.LocationFix", location_fix_schema(), false});
  pose_ = advertise({"/localization/pose", "foxglove.PoseInFrame", pose_in_frame_schema(), false});
  tf_ = advertise({"/tf", "foxglove.FrameTransform", frame_transform_schema(), false});
  grid_ = advertise({"/perception/grid", "foxglove.Grid", grid_schema(), false});
  histogram_ = advertise({"/navigation/histogram", "sleipnir.PolarHistogram", polar_histogram_schema(), false});
  decision_ = advertise({"/navigation/decision", "sleipnir.SteeringDecision", steering_decision_schema(), false});
  corridor_topic_ = advertise({"/route/corridor", "foxglove.GeoJSON", geojson_schema(), true});
  track_topic_ = advertise({"/route/track", "foxglove.GeoJSON", geojson_schema(), true});
  command_ = advertise({"/control/command", "sleipnir.ActuatorCommand", actuator_command_schema(), false});
  supervisor_ = advertise({"/supervisor/state", "sleipnir.SupervisorEvent", supervisor_event_schema(), true});
  for (const auto& m : dbc_.messages()) can_topics_[m.name] = advertise({"/can/" + m.name, "sleipnir.CanFrame", can_frame_schema(), false});
  can_unknown_ = advertise({"/can/unknown", "sleipnir.CanFrame", can_frame_schema(), false});
  if (real_time_) worker_ = std::thread([this] { run_worker(); });
}

StackPublisher::~StackPublisher() {
  {
    std::lock_guard lock(jobs_mutex_);
    stop_ = true;
  }
  jobs_changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::size_t StackPublisher::advertise(ChannelSpec spec) {
  Topic t;
  for (auto* s : sinks_) t.ids.push_back(s->advertise(spec));
  t.spec = std::move(spec);
  topics_.push_back(std::move(t));
  return topics_.size() - 1;
}

bool StackPublisher::wanted(std::size_t topic) const {
  const auto& t = topics_[topic];
  for (std::size_t i = 0; i < sinks_.size(); ++i)
    if (sinks_[i]->wants(t.ids[i])) return true;
  return false;
}

void StackPublisher::publish(std::size_t topic, double t_s, const json& message) {
  if (!wanted(topic)) return;
  const std::string text = message.dump(-1, ' ', false, json::error_handler_t::replace);
  const auto& t = topics_[topic];
  const auto ns = to_nanoseconds(t_s);
  for (std::size_t i = 0; i < sinks_.size(); ++i) sinks_[i]->write(t.ids[i], ns, text);
}

bool StackPublisher::post(std::function<void()> job) {
  if (!real_time_) {
    job();
    return true;
  }
  {
    std::lock_guard lock(jobs_mutex_);
    if (int(jobs_.size()) >= options_.image_queue) {
      ++images_dropped_;
      return false;
    }
    jobs_.push_back(std::move(job));
  }
  jobs_changed_.notify_all();
  return true;
}

void StackPublisher::run_worker() {
  std::unique_lock lock(jobs_mutex_);
  for (;;) {
    jobs_changed_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopping, nothing left
    auto job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    job();
    lock.lock();
    busy_ = false;
    jobs_changed_.notify_all();
  }
}

void StackPublisher::flush() {
  std::unique_lock lock(jobs_mutex_);
  jobs_changed_.wait(lock, [this] { return !real_time_ || (jobs_.empty() && !busy_); });
}

std::uint64_t StackPublisher::images_dropped() const {
  std::lock_guard lock(jobs_mutex_);
  return images_dropped_;
}

void StackPublisher::publish_image(std::size_t topic, double t_s, const cv::Mat& image, ImageFormat format) {
  std::vector<std::uint8_t> bytes;
  const bool jpeg = format == ImageFormat::kJpeg;
  const std::vector<int> params =
      jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality} : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!cv::imencode(jpeg ? ".jpg" : ".png", image, bytes, params)) return;
  publish(topic, t_s, {{"timestamp", foxglove_time(t_s)}, {"frame_id", "camera"}, {"data", base64(bytes)}, {"format", jpeg ? "jpeg" : "png"}});
}

void StackPublisher::publish_disparity(const perception::DisparityImage& d) {
  cv::Mat scaled, known;
  d.disparity.convertTo(scaled, CV_8U, 255.0 / options_.disparity_max_px);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  known = d.disparity == d.disparity;  // NaN is unknown: black
  colour.setTo(cv::Scalar::all(0), ~known);
  publish_image(disparity_, d.t_s, colour, ImageFormat::kPng);
}

void StackPublisher::on_camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right, const control::Autopilot& stack) {
  const bool new_disparity = !stack.last_disparity().disparity.empty() && stack.last_disparity().t_s == t_s && wanted(disparity_);
  const bool images = wanted(camera_) || (!right.empty() && wanted(camera_right_));
  if (!images && !new_disparity) return;
  // On the vehicle the images are the camera thread's own (fresh each frame); the disparity is cloned.
  perception::DisparityImage d;
  if (new_disparity) {
    d = stack.last_disparity();
    if (real_time_) d.disparity = d.disparity.clone();
  }
  post([this, t_s, left_or_raw, right, images, new_disparity, d = std::move(d)] {
    if (images) {
      publish_image(camera_, t_s, left_or_raw, options_.camera_format);
      if (!right.empty()) publish_image(camera_right_, t_s, right, options_.camera_format);
    }
    if (new_disparity) publish_disparity(d);
  });
}

void StackPublisher::on_can_frame(const drivers::CanFrame& frame, bool sent) {
  const drivers::DbcMessage* m = frame.error ? nullptr : dbc_.find(frame.id, frame.extended);
  const std::size_t topic = m ? can_topics_.at(m->name) : can_unknown_;
  if (!wanted(topic)) return;
  json signals = json::object();
  if (m && dbc_.decode(frame, decoded_)) {
    for (std::size_t i = 0; i < m->signals.size(); ++i)
      if (std::isfinite(decoded_[i])) signals[m->signals[i].name] = decoded_[i];
  }
  std::string hex;
  for (int i = 0; i < frame.dlc && i < 8; ++i) hex += fmt::format("{:02X}", frame.data[std::size_t(i)]);
  publish(topic, frame.timestamp_s,
          {{"timestamp", foxglove_time(frame.timestamp_s)},
           {"direction", sent ? "tx" : "rx"},
           {"id", frame.id},
           {"extended", frame.extended},
           {"data", hex},
           {"message", m ? m->name : std::string(frame.error ? "error frame" : "")},
           {"signals", signals}});
}

void StackPublisher::on_cycle(const control::Autopilot& stack, const control::CycleRecord& cycle) {
  const double t = cycle.command.t_s;
  const auto& st = stack.status();
  if (!corridor_published_) {
    corridor_published_ = true;
    publish(corridor_topic_, t, {{"geojson", navigation::to_geojson(corridor_)}});
  }
  for (const auto& f : stack.last_fixes()) {
    if (!f.fix.has_position()) continue;
    const auto& x = f.fix;
    json cov = json::array({0, 0, 0, 0, 0, 0, 0, 0, 0});
    int cov_type = 0;
    if (x.latitude_sigma_m && x.longitude_sigma_m) {
      cov[0] = *x.longitude_sigma_m * *x.longitude_sigma_m;
      cov[4] = *x.latitude_sigma_m * *x.latitude_sigma_m;
      cov[8] = x.altitude_sigma_m ? *x.altitude_sigma_m * *x.altitude_sigma_m : 0.0;
      cov_type = 2;
    } else if (x.hdop) {  // a metre of UERE per unit of HDOP: an approximation
      cov[0] = cov[4] = *x.hdop * *x.hdop;
      cov[8] = 4.0 * *x.hdop * *x.hdop;
      cov_type = 1;
    }
    publish(fix_, f.received_s,
            {{"timestamp", foxglove_time(f.received_s)},
             {"frame_id", "gps"},
             {"latitude", *x.latitude_deg},
             {"longitude", *x.longitude_deg},
             {"altitude", x.altitude_hae_m.value_or(x.altitude_msl_m.value_or(0.0))},
             {"position_covariance", cov},
             {"position_covariance_type", cov_type}});
  }
  if (cycle.pose) {
    const auto& p = *cycle.pose;
    publish(pose_, t, {{"timestamp", foxglove_time(t)}, {"frame_id", "enu"}, {"pose", pose_json(p)}});
    publish(tf_, t, transform(t, "base_link", p));
    const Eigen::Vector2d here(p.east_m, p.north_m);
    if (track_.empty() || (here - track_.back()).norm() >= options_.track_spacing_m) track_.push_back(here);
    if (t >= next_grid_s_ && stack.options().perception != control::Perception::kNone) {
      next_grid_s_ = t + options_.grid_period_s;
      publish_grid(stack, p, t);
    }
  }
  if (t >= next_track_s_ && !track_.empty()) {
    next_track_s_ = t + options_.track_period_s;
    publish_track(t);
  }
  if (st.decision) {
    const auto& d = *st.decision;
    const double yaw = cycle.pose ? cycle.pose->yaw_rad : 0.0;
    publish(decision_, t,
            {{"timestamp", foxglove_time(t)},
             {"mode", navigation::to_string(d.mode)},
             {"heading_rad", d.heading_rad},
             {"heading_offset_rad", std::remainder(d.heading_rad - yaw, 2.0 * M_PI)},
             {"target_heading_rad", d.target_heading_rad},
             {"speed_mps", d.speed_mps},
             {"speed_profile_mps", d.speed_profile_mps},
             {"speed_clearance_mps", finite_or(d.speed_clearance_mps, -1.0)},
             {"speed_turn_mps", finite_or(d.speed_turn_mps, -1.0)},
             {"obstacle_distance_m", finite_or(d.vfh.obstacle_distance_m, -1.0)},
             {"reason", d.reason}});
    const auto& h = stack.avoidance().histogram();
    json values = json::array();
    for (double v : h.values()) values.push_back(finite_or(v, 1e9));
    publish(histogram_, t,
            {{"timestamp", foxglove_time(t)},
             {"sector_width_rad", h.sector_width_rad()},
             {"values", values},
             {"binary", d.vfh.binary},
             {"masked", d.vfh.masked},
             {"chosen_sector", d.vfh.found ? d.vfh.sector : -1},
             {"chosen_direction_rad", d.vfh.direction_rad},
             {"vehicle_yaw_rad", yaw}});
  }
  publish(command_, t,
          {{"timestamp", foxglove_time(t)},
           {"steering_angle_rad", cycle.command.steering_angle_rad},
           {"throttle", cycle.command.throttle},
           {"brake", cycle.command.brake},
           {"mode", cycle.mode},
           {"reason", cycle.reason},
           {"station_m", st.follower.station_m},
           {"supervisor", control::to_string(st.supervisor.state)}});
  const auto& events = stack.supervisor().log();
  for (; supervisor_events_ < events.size(); ++supervisor_events_) {
    const auto& e = events[supervisor_events_];
    publish(supervisor_, e.t_s,
            {{"timestamp", foxglove_time(e.t_s)},
             {"from", control::to_string(e.from)},
             {"to", control::to_string(e.to)},
             {"cause", control::to_string(e.cause)},
             {"reason", e.reason}});
  }
}

void StackPublisher::publish_grid(const control::Autopilot& stack, const navigation::Pose2D& p, double t_s) {
  if (!wanted(grid_)) return;
  const auto& grid = stack.avoidance().grid();
  const double cell = grid.options().cell_m;
  const int n = std::max(1, int(std::lround(2.0 * options_.grid_radius_m / cell)));
  // The grid's own cells: the corner on a multiple of the cell size.
  const double x0 = std::floor((p.east_m - options_.grid_radius_m) / cell) * cell;
  const double y0 = std::floor((p.north_m - options_.grid_radius_m) / cell) * cell;
  std::vector<std::uint8_t> data(std::size_t(n) * std::size_t(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double c = grid.certainty({x0 + (i + 0.5) * cell, y0 + (j + 0.5) * cell});
      data[std::size_t(j) * std::size_t(n) + std::size_t(i)] = std::uint8_t(std::lround(std::clamp(c, 0.0, 1.0) * 255.0));
    }
  publish(grid_, t_s,
          {{"timestamp", foxglove_time(t_s)},
           {"frame_id", "enu"},
           {"pose", {{"position", {{"x", x0}, {"y", y0}, {"z", 0.0}}}, {"orientation", quaternion_of_yaw(0.0)}}},
           {"column_count", n},
           {"cell_size", {{"x", cell}, {"y", cell}}},
           {"row_stride", n},
           {"cell_stride", 1},
           {"fields", json::array({{{"name", "certainty"}, {"offset", 0}, {"type", 1}}})},
           {"data", base64(data)}});
}

void StackPublisher::publish_track(double t_s) {
  if (!wanted(track_topic_)) return;
  json coords = json::array();
  for (const auto& q : track_) {
    const auto g = corridor_.to_geodetic(q);
    coords.push_back({g.longitude_deg, g.latitude_deg});
  }
  if (coords.size() == 1) coords.push_back(coords[0]);  // a LineString needs two positions
  const json geo = {{"type", "FeatureCollection"},
                    {"features", json::array({{{"type", "Feature"},
                                               {"properties", {{"name", "estimated track"}, {"style", {{"color", "#ff0000"}}}}},
                                               {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}}})}};
  publish(track_topic_, t_s, {{"geojson", geo.dump()}});
}

void StackPublisher::on_truth(const navigation::Pose2D& truth) {
  if (truth_ == SIZE_MAX) truth_ = advertise({"/truth/pose", "foxglove.PoseInFrame", pose_in_frame_schema(), false});
  publish(truth_, truth.t_s, {{"timestamp", foxglove_time(truth.t_s)}, {"frame_id", "enu"}, {"pose", pose_json(truth)}});
  publish(tf_, truth.t_s, transform(truth.t_s, "truth", truth));
}

}  // namespace sleipnir::telemetry
