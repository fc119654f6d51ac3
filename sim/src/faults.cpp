#include "sleipnir/sim/faults.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::sim {

namespace {

struct TypeName {
  FaultType type;
  const char* name;
};
constexpr TypeName kTypes[] = {
    {FaultType::kGpsDropout, "gps_dropout"},       {FaultType::kGpsNoFix, "gps_no_fix"},
    {FaultType::kGpsJump, "gps_jump"},             {FaultType::kCameraFrozen, "camera_frozen"},
    {FaultType::kCameraBlack, "camera_black"},     {FaultType::kCameraDropped, "camera_dropped"},
    {FaultType::kCanLoss, "can_loss"},             {FaultType::kCanDelay, "can_delay"},
    {FaultType::kEcuFault, "ecu_fault"},           {FaultType::kEstopPause, "estop_pause"},
    {FaultType::kEstopRun, "estop_run"},           {FaultType::kEstopDisable, "estop_disable"},
};

std::string known_types() {
  std::string s;
  for (const auto& t : kTypes) s += (s.empty() ? "" : ", ") + std::string(t.name);
  return s;
}

bool needs_value(FaultType t) { return t == FaultType::kGpsJump || t == FaultType::kCanDelay; }
const char* value_unit(FaultType t) { return t == FaultType::kGpsJump ? "metres" : "seconds"; }

/// The rules every fault obeys, whichever form it came in; returns the reason it breaks one, or "".
std::string check(const Fault& f, bool has_duration, bool has_value) {
  const char* name = to_string(f.type);
  if (!std::isfinite(f.at_s) || f.at_s < 0.0) return fmt::format("{}: the time must be a number of seconds >= 0", name);
  if (f.is_estop() && has_duration) return fmt::format("{} is an instant and takes no duration", name);
  if (has_duration && (!std::isfinite(f.duration_s) || f.duration_s <= 0.0)) {
    return fmt::format("{}: the duration must be a number of seconds > 0", name);
  }
  if (needs_value(f.type) && !has_value) {
    return fmt::format("{} needs a value, ':{}' ({})", name, f.type == FaultType::kGpsJump ? "METRES" : "SECONDS",
                       value_unit(f.type));
  }
  if (!needs_value(f.type) && has_value) return fmt::format("{} takes no value", name);
  if (has_value && (!std::isfinite(f.value) || (f.type == FaultType::kCanDelay && f.value <= 0.0))) {
    return fmt::format("{}: the value must be a number of {}{}", name, value_unit(f.type),
                       f.type == FaultType::kCanDelay ? " > 0" : "");
  }
  return "";
}

std::optional<double> parse_number(std::string_view text) {
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

}  // namespace

const char* to_string(FaultType t) {
  for (const auto& n : kTypes) {
    if (n.type == t) return n.name;
  }
  return "?";
}

std::optional<FaultType> fault_type_from_string(std::string_view name) {
  for (const auto& n : kTypes) {
    if (name == n.name) return n.type;
  }
  return std::nullopt;
}

std::string Fault::to_string() const {
  std::string s = fmt::format("{}@{}", sim::to_string(type), at_s);
  if (!is_estop() && std::isfinite(duration_s)) s += fmt::format("+{}", duration_s);
  if (needs_value(type)) s += fmt::format(":{}", value);
  return s;
}

FaultSchedule::FaultSchedule(std::vector<Fault> faults) : faults_(std::move(faults)) {
  std::stable_sort(faults_.begin(), faults_.end(), [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
}

FaultSchedule FaultSchedule::parse(std::string_view spec, const std::string& source) {
  std::vector<Fault> faults;
  auto fail = [&](std::size_t index, const std::string& reason) -> core::InputError {
    return core::InputError(source, fmt::format("char {}", index + 1), reason);
  };
  std::size_t i = 0;
  const std::size_t n = spec.size();
  auto skip_spaces = [&] {
    while (i < n && is_space(spec[i])) ++i;
  };
  auto take_field = [&]() {  // up to the next separator
    const std::size_t b = i;
    while (i < n && spec[i] != '@' && spec[i] != '+' && spec[i] != ':' && spec[i] != ',' && !is_space(spec[i])) ++i;
    return spec.substr(b, i - b);
  };
  skip_spaces();
  if (i == n) return {};
  while (true) {
    skip_spaces();
    const std::size_t item = i;
    const auto name = take_field();
    if (name.empty()) throw fail(item, "expected a fault type; known: " + known_types());
    const auto type = fault_type_from_string(name);
    if (!type) throw fail(item, fmt::format("unknown fault type '{}'; known: {}", name, known_types()));
    Fault f;
    f.type = *type;
    if (i >= n || spec[i] != '@') throw fail(i, fmt::format("expected '@' and a time in seconds after '{}'", name));
    ++i;
    const std::size_t at_pos = i;
    const auto at_text = take_field();
    const auto at = parse_number(at_text);
    if (!at) throw fail(at_pos, fmt::format("'{}' is not a time in seconds", at_text));
    f.at_s = *at;
    bool has_duration = false, has_value = false;
    std::size_t rule_pos = item;
    if (i < n && spec[i] == '+') {
      rule_pos = i;
      ++i;
      const std::size_t p = i;
      const auto text = take_field();
      const auto d = parse_number(text);
      if (!d) throw fail(p, fmt::format("'{}' is not a duration in seconds", text));
      f.duration_s = *d;
      has_duration = true;
    }
    if (i < n && spec[i] == ':') {
      rule_pos = i;
      ++i;
      const std::size_t p = i;
      const auto text = take_field();
      const auto v = parse_number(text);
      if (!v) throw fail(p, fmt::format("'{}' is not a number of {}", text, value_unit(f.type)));
      f.value = *v;
      has_value = true;
    }
    if (f.is_estop()) f.duration_s = 0.0;
    if (const auto why = check(f, has_duration, has_value); !why.empty()) {
      throw fail(needs_value(f.type) && !has_value ? item : rule_pos, why);
    }
    faults.push_back(f);
    skip_spaces();
    if (i == n) break;
    if (spec[i] != ',') throw fail(i, fmt::format("expected ',' before the next fault, found '{}'", spec[i]));
    ++i;
  }
  return FaultSchedule(std::move(faults));
}

FaultSchedule FaultSchedule::from_yaml(const YAML::Node& list, const std::string& source) {
  if (!list || list.IsNull()) return {};
  auto line = [](const YAML::Node& n) {
    const auto m = n.Mark();
    return m.line >= 0 ? std::to_string(m.line + 1) : std::string();
  };
  if (!list.IsSequence()) throw core::InputError(source, line(list), "'faults' must be a list of faults");
  std::vector<Fault> faults;
  for (const auto& item : list) {
    if (item.IsScalar()) {
      const auto one = parse(item.Scalar(), source + ":" + line(item));
      faults.insert(faults.end(), one.faults().begin(), one.faults().end());
      continue;
    }
    if (!item.IsMap()) throw core::InputError(source, line(item), "a fault is a map {type, at_s, duration_s, value} or 'TYPE@AT+DURATION:VALUE'");
    Fault f;
    bool has_type = false, has_at = false, has_duration = false, has_value = false;
    for (const auto& kv : item) {
      if (!kv.first.IsScalar()) throw core::InputError(source, line(kv.first), "a fault's key must be a plain name");
      const auto key = kv.first.as<std::string>();
      const auto& v = kv.second;
      auto number = [&]() {
        const auto d = v.IsScalar() ? parse_number(v.Scalar()) : std::nullopt;
        if (!d) throw core::InputError(source, line(v), fmt::format("'{}' must be a number", key));
        return *d;
      };
      if (key == "type") {
        const auto t = v.IsScalar() ? fault_type_from_string(v.Scalar()) : std::nullopt;
        if (!t) {
          throw core::InputError(source, line(v), fmt::format("unknown fault type '{}'; known: {}",
                                                              v.IsScalar() ? v.Scalar() : "?", known_types()));
        }
        f.type = *t;
        has_type = true;
      } else if (key == "at_s") {
        f.at_s = number();
        has_at = true;
      } else if (key == "duration_s") {
        f.duration_s = number();
        has_duration = true;
      } else if (key == "value") {
        f.value = number();
        has_value = true;
      } else {
        throw core::InputError(source, line(kv.first), fmt::format("unknown fault key '{}'; known: type, at_s, duration_s, value", key));
      }
    }
    if (!has_type || !has_at) throw core::InputError(source, line(item), "a fault needs 'type' and 'at_s'");
    if (const auto why = check(f, has_duration, has_value); !why.empty()) throw core::InputError(source, line(item), why);
    if (f.is_estop()) f.duration_s = 0.0;
    faults.push_back(f);
  }
  return FaultSchedule(std::move(faults));
}

std::string FaultSchedule::to_string() const {
  std::string s;
  for (const auto& f : faults_) s += (s.empty() ? "" : ",") + f.to_string();
  return s;
}

bool FaultSchedule::gps_dropped(double t_s) const {
  return std::any_of(faults_.begin(), faults_.end(),
                     [&](const Fault& f) { return f.type == FaultType::kGpsDropout && f.active_at(t_s); });
}

double FaultSchedule::gps_offset_north_m(double t_s) const {
  double north = 0.0;
  for (const auto& f : faults_) {
    if (f.type == FaultType::kGpsJump && f.active_at(t_s)) north += f.value;
  }
  return north;
}

CameraFault FaultSchedule::camera_at(double t_s) const {
  CameraFault c = CameraFault::kNone;
  for (const auto& f : faults_) {
    if (!f.active_at(t_s)) continue;
    // The worst wins: no frame, then a black one, then a frozen one.
    if (f.type == FaultType::kCameraDropped) c = CameraFault::kDropped;
    if (f.type == FaultType::kCameraBlack && c != CameraFault::kDropped) c = CameraFault::kBlack;
    if (f.type == FaultType::kCameraFrozen && c == CameraFault::kNone) c = CameraFault::kFrozen;
  }
  return c;
}

drivers::CanImpairment FaultSchedule::can_at(double t_s) const {
  drivers::CanImpairment c;
  for (const auto& f : faults_) {
    if (!f.active_at(t_s)) continue;
    if (f.type == FaultType::kCanLoss) c.drop = true;
    if (f.type == FaultType::kCanDelay) c.delay_s = std::max(c.delay_s, f.value);
  }
  return c;
}

bool FaultSchedule::ecu_fault_at(double t_s) const {
  return std::any_of(faults_.begin(), faults_.end(),
                     [&](const Fault& f) { return f.type == FaultType::kEcuFault && f.active_at(t_s); });
}

drivers::EstopState FaultSchedule::estop_at(double t_s) const {
  auto state = drivers::EstopState::kRun;
  for (const auto& f : faults_) {
    if (f.at_s > t_s) break;
    if (f.type == FaultType::kEstopDisable) return drivers::EstopState::kDisable;
    if (f.type == FaultType::kEstopPause) state = drivers::EstopState::kPause;
    if (f.type == FaultType::kEstopRun) state = drivers::EstopState::kRun;
  }
  return state;
}

double FaultSchedule::input_returns_s(std::size_t i) const {
  const Fault& f = faults_.at(i);
  switch (f.type) {
    case FaultType::kEstopDisable: return std::numeric_limits<double>::infinity();
    case FaultType::kEstopRun: return f.at_s;
    case FaultType::kEstopPause:
      for (std::size_t k = i + 1; k < faults_.size(); ++k) {
        if (faults_[k].type == FaultType::kEstopDisable) return std::numeric_limits<double>::infinity();
        if (faults_[k].type == FaultType::kEstopRun) return faults_[k].at_s;
      }
      return std::numeric_limits<double>::infinity();
    default: return f.end_s();
  }
}

bool FaultSchedule::fault_in_force(double t_s) const {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].at_s <= t_s && t_s < input_returns_s(i)) return true;
  }
  return false;
}

bool FaultSchedule::permanent_fault_by(double t_s) const {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].at_s <= t_s && faults_[i].type != FaultType::kEstopRun && !std::isfinite(input_returns_s(i))) return true;
  }
  return false;
}

}  // namespace sleipnir::sim
