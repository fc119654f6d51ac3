#pragma once
// Parameters: each is declared once, in one table per options struct, with its YAML key, unit,
// allowed range and a line of documentation; the default is the struct's in-class initializer.
// A YAML section is applied onto the defaults and validated: an unknown key, a wrong type or an
// out-of-range value is refused with the file, line, full key and the allowed range.
//
//   struct PursuitOptions {
//     double lookahead_min_m = 2.0;
//     static const core::ParamTable<PursuitOptions>& params() {
//       static const auto t = core::ParamTable<PursuitOptions>()
//           .add("lookahead_min_m", &PursuitOptions::lookahead_min_m, "m", 0.5, 20.0, "shortest lookahead");
//       return t;
//     }
//   };

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::core {

/// What a person reads about one parameter (`sleipnir config` prints these).
struct ParamInfo {
  std::string key;
  std::string unit;
  std::string doc;
  std::string default_value;
  std::string range;  // "[min, max]" or the allowed words
};

namespace detail {
inline std::string node_position(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? std::to_string(m.line + 1) : std::string();
}
inline std::string number_text(double v) {
  nlohmann::json j = v;
  return j.dump();
}
}  // namespace detail

template <class Options>
class ParamTable {
 public:
  ParamTable& add(std::string key, double Options::*field, std::string unit, double min, double max, std::string doc) {
    entries_.push_back({std::move(key), std::move(unit), std::move(doc), min, max, {}, field});
    return *this;
  }
  ParamTable& add(std::string key, int Options::*field, std::string unit, int min, int max, std::string doc) {
    entries_.push_back({std::move(key), std::move(unit), std::move(doc), double(min), double(max), {}, field});
    return *this;
  }
  ParamTable& add(std::string key, bool Options::*field, std::string doc) {
    entries_.push_back({std::move(key), "", std::move(doc), 0, 1, {}, field});
    return *this;
  }
  /// A string parameter; when `allowed` is not empty the value must be one of its words.
  ParamTable& add(std::string key, std::string Options::*field, std::string doc, std::vector<std::string> allowed = {}) {
    entries_.push_back({std::move(key), "", std::move(doc), 0, 0, std::move(allowed), field});
    return *this;
  }
  /// A nested options struct under its own YAML key.
  template <class Sub>
  ParamTable& nest(std::string key, Sub Options::*field) {
    Nested n;
    n.key = key;
    n.apply = [field](const YAML::Node& node, Options& o, const std::string& src, const std::string& prefix) {
      Sub::params().apply(node, o.*field, src, prefix);
    };
    n.describe = [field](const Options& o, const std::string& prefix) { return Sub::params().describe(o.*field, prefix); };
    n.to_json = [field](const Options& o) { return Sub::params().to_json(o.*field); };
    nested_.push_back(std::move(n));
    return *this;
  }

  /// Overrides `opts` with the keys of `node` (a YAML map). `source` names the file, `prefix`
  /// the section ("control.pursuit") for messages.
  void apply(const YAML::Node& node, Options& opts, const std::string& source, const std::string& prefix = "") const {
    if (!node || node.IsNull()) return;
    if (!node.IsMap()) {
      throw InputError(source, detail::node_position(node), "'" + prefix + "' must be a map of parameters");
    }
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {  // "? a: b" makes a map a key; a parameter's name is plain text
        throw InputError(source, detail::node_position(kv.first), "a key under '" + prefix + "' must be a plain name");
      }
      const std::string key = kv.first.as<std::string>();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      const YAML::Node& value = kv.second;
      bool found = false;
      for (const auto& e : entries_) {
        if (e.key != key) continue;
        found = true;
        apply_entry(e, value, opts, source, full);
      }
      for (const auto& n : nested_) {
        if (n.key != key) continue;
        found = true;
        n.apply(value, opts, source, full);
      }
      if (!found) {
        throw InputError(source, detail::node_position(kv.first), "unknown parameter '" + full + "'; known: " + known_keys());
      }
    }
  }

  /// Checks the values in `opts` against their ranges (for options built in code).
  void validate(const Options& opts, const std::string& source, const std::string& prefix = "") const {
    for (const auto& e : entries_) {
      const std::string full = prefix.empty() ? e.key : prefix + "." + e.key;
      if (auto d = std::get_if<double Options::*>(&e.field)) check_range(e, opts.*(*d), source, "", full);
      if (auto i = std::get_if<int Options::*>(&e.field)) check_range(e, double(opts.*(*i)), source, "", full);
    }
  }

  std::vector<ParamInfo> describe(const Options& defaults, const std::string& prefix = "") const {
    std::vector<ParamInfo> out;
    for (const auto& e : entries_) {
      ParamInfo p{prefix.empty() ? e.key : prefix + "." + e.key, e.unit, e.doc, "", ""};
      std::visit([&](auto field) { p.default_value = nlohmann::json(defaults.*field).dump(); }, e.field);
      if (std::holds_alternative<std::string Options::*>(e.field)) {
        for (std::size_t i = 0; i < e.allowed.size(); ++i) {
          if (i) p.range += '|';
          p.range += e.allowed[i];
        }
      } else if (!std::holds_alternative<bool Options::*>(e.field)) {
        p.range = "[" + detail::number_text(e.min) + ", " + detail::number_text(e.max) + "]";
      }
      out.push_back(std::move(p));
    }
    for (const auto& n : nested_) {
      auto sub = n.describe(defaults, prefix.empty() ? n.key : prefix + "." + n.key);
      out.insert(out.end(), sub.begin(), sub.end());
    }
    return out;
  }

  nlohmann::json to_json(const Options& opts) const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : entries_) std::visit([&](auto field) { j[e.key] = opts.*field; }, e.field);
    for (const auto& n : nested_) j[n.key] = n.to_json(opts);
    return j;
  }

 private:
  using Field = std::variant<double Options::*, int Options::*, bool Options::*, std::string Options::*>;
  struct Entry {
    std::string key, unit, doc;
    double min, max;
    std::vector<std::string> allowed;
    Field field;
  };
  struct Nested {
    std::string key;
    std::function<void(const YAML::Node&, Options&, const std::string&, const std::string&)> apply;
    std::function<std::vector<ParamInfo>(const Options&, const std::string&)> describe;
    std::function<nlohmann::json(const Options&)> to_json;
  };

  std::string known_keys() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + e.key;
    for (const auto& n : nested_) s += (s.empty() ? "" : ", ") + n.key;
    return s;
  }

  static void check_range(const Entry& e, double v, const std::string& source, const std::string& pos, const std::string& full) {
    if (!std::isfinite(v) || v < e.min || v > e.max) {
      throw InputError(source, pos,
                       "'" + full + "' = " + detail::number_text(v) + (e.unit.empty() ? "" : " " + e.unit) +
                           " is out of range [" + detail::number_text(e.min) + ", " + detail::number_text(e.max) + "]");
    }
  }

  static void apply_entry(const Entry& e, const YAML::Node& value, Options& opts, const std::string& source,
                          const std::string& full) {
    const std::string pos = detail::node_position(value);
    if (!value.IsScalar()) throw InputError(source, pos, "'" + full + "' must be a single value");
    try {
      if (auto d = std::get_if<double Options::*>(&e.field)) {
        const double v = value.as<double>();
        check_range(e, v, source, pos, full);
        opts.*(*d) = v;
      } else if (auto i = std::get_if<int Options::*>(&e.field)) {
        const double v = value.as<double>();
        if (v != std::floor(v)) throw InputError(source, pos, "'" + full + "' must be a whole number");
        check_range(e, v, source, pos, full);
        opts.*(*i) = int(v);
      } else if (auto b = std::get_if<bool Options::*>(&e.field)) {
        opts.*(*b) = value.as<bool>();
      } else if (auto s = std::get_if<std::string Options::*>(&e.field)) {
        const std::string v = value.as<std::string>();
        if (!e.allowed.empty()) {
          bool ok = false;
          std::string words;
          for (const auto& a : e.allowed) {
            ok = ok || a == v;
            words += (words.empty() ? "" : ", ") + a;
          }
          if (!ok) throw InputError(source, pos, "'" + full + "' = '" + v + "' is not one of: " + words);
        }
        opts.*(*s) = v;
      }
    } catch (const YAML::BadConversion&) {
      const char* kind = std::holds_alternative<bool Options::*>(e.field) ? "true or false" : "a number";
      throw InputError(source, pos, "'" + full + "' = '" + value.Scalar() + "' is not " + kind);
    }
  }

  std::vector<Entry> entries_;
  std::vector<Nested> nested_;
};

/// One YAML configuration file; sections are read into options structs.
class ConfigFile {
 public:
  /// An empty configuration: every section takes its defaults.
  ConfigFile() : root_(YAML::Node(YAML::NodeType::Map)), source_("<defaults>") {}
  /// Loads `path`; throws InputError naming the file and line on a YAML syntax error.
  static ConfigFile load(const std::string& path);
  /// Parses YAML text; `source` names it in messages.
  static ConfigFile parse(const std::string& text, const std::string& source);

  /// The options struct for the dotted section `key` ("control.pursuit"), defaults overridden.
  template <class Options>
  Options section(const std::string& key) const {
    Options o{};
    Options::params().apply(find(key), o, source_, key);
    return o;
  }

  const std::string& source() const { return source_; }
  const YAML::Node& root() const { return root_; }

 private:
  ConfigFile(YAML::Node root, std::string source) : root_(std::move(root)), source_(std::move(source)) {}
  YAML::Node find(const std::string& dotted) const;
  YAML::Node root_;
  std::string source_;
};

}  // namespace sleipnir::core
