#include "sleipnir/navigation/rddf.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

class LineParser {
 public:
  LineParser(const std::string& source, std::size_t line) : source_(source), line_(line) {}

  double number(std::string_view field, const char* what) const {
    double v = 0.0;
    const char* first = field.data();
    const char* last = field.data() + field.size();
    if (!field.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (field.empty() || ec != std::errc() || ptr != last || !std::isfinite(v)) {
      fail(fmt::format("{} '{}' is not a number", what, field));
    }
    return v;
  }

  int integer(std::string_view field, const char* what) const {
    int v = 0;
    const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (field.empty() || ec != std::errc() || ptr != field.data() + field.size()) {
      fail(fmt::format("{} '{}' is not a whole number", what, field));
    }
    return v;
  }

  [[noreturn]] void fail(const std::string& reason) const { throw core::InputError::at_line(source_, line_, reason); }

 private:
  const std::string& source_;
  std::size_t line_;
};

std::optional<PhaseLine> parse_phase_line(const LineParser& p, std::string_view h, std::string_view m, std::string_view s) {
  const bool hp = h == "####", mp = m == "####", sp = s == "####";
  if (hp && mp && sp) return std::nullopt;
  if (hp || mp || sp) p.fail("phase line must be three numbers or three '####' placeholders");
  PhaseLine pl{p.integer(h, "phase-line hour"), p.integer(m, "phase-line minute"), p.integer(s, "phase-line second")};
  if (pl.hour < 0 || pl.hour > 23 || pl.minute < 0 || pl.minute > 59 || pl.second < 0 || pl.second > 59) {
    p.fail(fmt::format("phase line {}:{}:{} is not a time of day", pl.hour, pl.minute, pl.second));
  }
  return pl;
}

// Lines holding anything but blanks: the waypoints a text states, counted before parsing them.
std::size_t content_lines(const std::string& text) {
  std::size_t n = 0;
  bool content = false;
  for (const char c : text) {
    if (c == '\n') {
      n += content;
      content = false;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      content = true;
    }
  }
  return n + content;
}

}  // namespace

Route parse_rddf(const std::string& text, const std::string& source, int max_waypoints) {
  const std::size_t lines = content_lines(text);
  if (lines > std::size_t(max_waypoints)) {
    throw core::InputError(source, "",
                           fmt::format("{} lines, more than limits.max_route_waypoints = {} waypoints", lines, max_waypoints));
  }
  Route route;
  route.source = source;
  route.waypoints.reserve(lines);
  std::size_t line_no = 0;
  std::size_t pos = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // a UTF-8 byte-order mark is not content
  std::size_t last_content_line = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view raw(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty()) continue;  // blank lines (trailing ones in particular) carry nothing
    last_content_line = line_no;

    const LineParser p(source, line_no);
    const auto f = split_fields(line);
    if (f.size() != 5 && f.size() != 8) {
      p.fail(fmt::format("expected 5 fields (2005 layout) or 8 fields (2004 layout), found {}", f.size()));
    }
    Waypoint w;
    w.number = p.integer(f[0], "waypoint number");
    w.latitude_deg = p.number(f[1], "latitude");
    w.longitude_deg = p.number(f[2], "longitude");
    const double lbo_ft = p.number(f[3], "lateral boundary offset");
    const double speed_mph = p.number(f[4], "speed limit");
    const int expected = int(route.waypoints.size()) + 1;
    if (w.number != expected) {
      p.fail(fmt::format("waypoint number {} where {} was expected (numbers run consecutively from 1)", w.number, expected));
    }
    if (w.latitude_deg < -90.0 || w.latitude_deg > 90.0) {
      p.fail(fmt::format("latitude {} out of range [-90, 90]", f[1]));
    }
    if (w.longitude_deg < -180.0 || w.longitude_deg > 180.0) {
      p.fail(fmt::format("longitude {} out of range [-180, 180]", f[2]));
    }
    if (lbo_ft < 0.0) p.fail(fmt::format("lateral boundary offset {} ft is negative", f[3]));
    if (lbo_ft > kMaxLateralBoundaryOffsetFt) {
      p.fail(fmt::format("lateral boundary offset {} ft is more than {:.0f} ft", f[3], kMaxLateralBoundaryOffsetFt));
    }
    if (speed_mph < 0.0) p.fail(fmt::format("speed limit {} mph is negative", f[4]));
    if (speed_mph > kMaxSpeedLimitMph) {
      p.fail(fmt::format("speed limit {} mph is more than {:.0f} mph", f[4], kMaxSpeedLimitMph));
    }
    w.lateral_boundary_offset_m = core::feet_to_m(lbo_ft);
    w.speed_limit_mps = core::mph_to_mps(speed_mph);
    if (f.size() == 8) w.phase_line = parse_phase_line(p, f[5], f[6], f[7]);
    route.waypoints.push_back(w);
  }
  if (route.waypoints.size() < 2) {
    throw core::InputError::at_line(source, std::max<std::size_t>(last_content_line, 1),
                                    fmt::format("a route needs at least two waypoints, found {}", route.waypoints.size()));
  }
  return route;
}

std::string read_rddf_text(const std::string& path, int max_waypoints) {
  const std::uint64_t max_bytes = std::uint64_t(max_waypoints) * 256 + 4096;
  return core::read_text_file(
      path, max_bytes,
      fmt::format("the {} bytes (256 a waypoint) that limits.max_route_waypoints = {} allows", max_bytes, max_waypoints));
}

Route load_rddf(const std::string& path, int max_waypoints) {
  return parse_rddf(read_rddf_text(path, max_waypoints), path, max_waypoints);
}

std::string format_rddf(const Route& route) {
  std::string out;
  for (const auto& w : route.waypoints) {
    out += fmt::format("{},{:.7f},{:.7f},{:.2f},{:.2f}\n", w.number, w.latitude_deg, w.longitude_deg,
                       w.lateral_boundary_offset_m / core::kMetresPerFoot, core::mps_to_mph(w.speed_limit_mps));
  }
  return out;
}

}  // namespace sleipnir::navigation
