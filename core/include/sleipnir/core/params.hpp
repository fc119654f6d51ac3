#pragma once
// Parameters: each is declared once, in one table per options struct, with its YAML key, unit,
// allowed range and a line of documentation; the default is the struct's in-class initializer.
// A YAML section is applied onto the defaults and validated: an unknown key, a wrong type or an
// out-of-range value is refused with the file, line, full key and the allowed range.
//
//   struct PursuitOptions {
//     double lookahead_min_m = 2.0;
//     static const core::ParamTable<PursuitOptions>& params() {
//       using O = PursuitOptions;
//       static const auto t = core::ParamTable<O>()
//           .add(SLEIPNIR_PARAM(lookahead_min_m), "m", 0.5, 20.0, "shortest lookahead");
//       return t;
//     }
//   };
//
// SLEIPNIR_PARAM(field) writes the field's name once: the YAML key is the field's name (as
// Ceres's OPTION_GE does), and `O` names the options struct in the table's scope.

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "sleipnir/core/error.hpp"

/// A parameter's YAML key and its field, the name written once: `.add(SLEIPNIR_PARAM(gain_m), ...)`
/// is `.add("gain_m", &O::gain_m, ...)`; the table's function says `using O = TheOptions;`.
#define SLEIPNIR_PARAM(field) #field, &O::field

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
  if (std::isnan(v)) return ".nan";  // as YAML writes it (JSON would print null)
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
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
  /// An enum parameter written as one of its words (`words` pairs each word with its value).
  template <class E>
    requires std::is_enum_v<E>
  ParamTable& add(std::string key, E Options::*field, std::string doc, std::vector<std::pair<std::string, E>> words) {
    WordField w;
    std::vector<std::string> allowed;
    for (const auto& [word, value] : words) allowed.push_back(word);
    w.get = [field, words](const Options& o) {
      for (const auto& [word, value] : words)
        if (o.*field == value) return word;
      return std::string();
    };
    w.set = [field, words](Options& o, const std::string& word) {
      for (const auto& [w2, value] : words)
        if (w2 == word) o.*field = value;
    };
    entries_.push_back({std::move(key), "", std::move(doc), 0, 0, std::move(allowed), std::move(w)});
    return *this;
  }
  /// A nested options struct under its own YAML key (`table` defaults to Sub::params()).
  template <class Sub>
  ParamTable& nest(std::string key, Sub Options::*field, const ParamTable<Sub>* table = nullptr) {
    nested_.push_back(make_nested(std::move(key), field, table ? table : default_table<Sub>(), false));
    return *this;
  }
  /// A struct whose sections sit at this table's own level (a root table that includes another
  /// root's sections, as the simulator's configuration includes the vehicle's).
  template <class Sub>
  ParamTable& include(Sub Options::*field, const ParamTable<Sub>* table = nullptr) {
    nested_.push_back(make_nested("", field, table ? table : default_table<Sub>(), true));
    return *this;
  }
  /// A value a table cannot describe field by field (a list of faults, say): `parse` reads the
  /// YAML node (throwing core::InputError with the file and line) into the field.
  template <class T>
  ParamTable& add_node(std::string key, T Options::*field, std::string doc,
                       std::function<T(const YAML::Node&, const std::string& source)> parse) {
    Nested n;
    n.key = key;
    n.apply = [field, parse](const YAML::Node& node, Options& o, const std::string& src, const std::string&) {
      o.*field = parse(node, src);
    };
    n.describe = [key, doc](const Options&, const std::string& prefix) {
      return std::vector<ParamInfo>{{prefix, "", doc, "[]", "a list"}};
    };
    n.to_json = [](const Options&) { return nlohmann::json::array(); };
    n.has_key = [key](const std::string& k) { return k == key; };
    n.custom = true;
    nested_.push_back(std::move(n));
    return *this;
  }

  /// True when `key` is one of this table's parameters or sections (an included table's too).
  bool has_key(const std::string& key) const {
    for (const auto& e : entries_)
      if (e.key == key) return true;
    for (const auto& n : nested_)
      if (n.has_key(key)) return true;
    return false;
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
        if (!n.has_key(key)) continue;
        found = true;
        if (n.included) {
          YAML::Node one(YAML::NodeType::Map);
          one.force_insert(kv.first, value);
          n.apply(one, opts, source, prefix);
        } else {
          n.apply(value, opts, source, full);
        }
      }
      if (!found) {
        throw InputError(source, detail::node_position(kv.first), "unknown parameter '" + full + "'; known: " + known_keys());
      }
    }
  }

  /// Checks the values in `opts` against their ranges (for options built in code).
  void validate(const Options& opts, const std::string& source, const std::string& prefix = "") const {
    for (const auto& n : nested_)
      if (n.validate) n.validate(opts, source, n.included ? prefix : (prefix.empty() ? n.key : prefix + "." + n.key));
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
      p.default_value = value_json(e, defaults).dump();
      if (std::holds_alternative<std::string Options::*>(e.field) || std::holds_alternative<WordField>(e.field)) {
        for (std::size_t i = 0; i < e.allowed.size(); ++i) {
          if (i) p.range += '|';
          p.range += e.allowed[i];
        }
      } else if (!std::holds_alternative<bool Options::*>(e.field)) {  // a number
        p.range = "[" + detail::number_text(e.min) + ", " + detail::number_text(e.max) + "]";
      }
      out.push_back(std::move(p));
    }
    for (const auto& n : nested_) {
      auto sub = n.describe(defaults, n.included ? prefix : (prefix.empty() ? n.key : prefix + "." + n.key));
      out.insert(out.end(), sub.begin(), sub.end());
    }
    return out;
  }

  nlohmann::json to_json(const Options& opts) const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : entries_) j[e.key] = value_json(e, opts);
    for (const auto& n : nested_) {
      if (n.custom) continue;
      if (n.included) {
        j.update(n.to_json(opts));
      } else {
        j[n.key] = n.to_json(opts);
      }
    }
    return j;
  }

 private:
  struct WordField {  // an enum, read and written as one of its words
    std::function<std::string(const Options&)> get;
    std::function<void(Options&, const std::string&)> set;
  };
  using Field = std::variant<double Options::*, int Options::*, bool Options::*, std::string Options::*, WordField>;
  struct Entry {
    std::string key, unit, doc;
    double min, max;
    std::vector<std::string> allowed;
    Field field;
  };
  struct Nested {
    std::string key;  // "" for an included table
    bool included = false, custom = false;
    std::function<void(const YAML::Node&, Options&, const std::string&, const std::string&)> apply;
    std::function<std::vector<ParamInfo>(const Options&, const std::string&)> describe;
    std::function<nlohmann::json(const Options&)> to_json;
    std::function<void(const Options&, const std::string&, const std::string&)> validate;
    std::function<bool(const std::string&)> has_key;
    std::function<std::string()> known;  // an included table's keys
  };

  template <class Sub>
  static const ParamTable<Sub>* default_table() {
    if constexpr (requires { Sub::params(); }) {
      return &Sub::params();
    } else {
      return nullptr;  // a group without its own params(): the caller passes its table
    }
  }

  template <class Sub>
  static Nested make_nested(std::string key, Sub Options::*field, const ParamTable<Sub>* table, bool included) {
    Nested n;
    n.key = key;
    n.included = included;
    n.apply = [field, table](const YAML::Node& node, Options& o, const std::string& src, const std::string& prefix) {
      table->apply(node, o.*field, src, prefix);
    };
    n.describe = [field, table](const Options& o, const std::string& prefix) { return table->describe(o.*field, prefix); };
    n.to_json = [field, table](const Options& o) { return table->to_json(o.*field); };
    n.validate = [field, table](const Options& o, const std::string& src, const std::string& prefix) {
      table->validate(o.*field, src, prefix);
    };
    if (included) {
      n.has_key = [table](const std::string& k) { return table->has_key(k); };
      n.known = [table] { return table->known_keys(); };
    } else {
      n.has_key = [key](const std::string& k) { return k == key; };
    }
    return n;
  }

  static nlohmann::json value_json(const Entry& e, const Options& o) {
    if (auto w = std::get_if<WordField>(&e.field)) return w->get(o);
    nlohmann::json j;
    std::visit(
        [&](const auto& field) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(field)>, WordField>) j = o.*field;
        },
        e.field);
    return j;
  }

  template <class>
  friend class ParamTable;
  std::string known_keys() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + e.key;
    for (const auto& n : nested_) s += (s.empty() ? "" : ", ") + (n.included ? n.known() : n.key);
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
      } else {  // a string or an enum's word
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
        if (auto s = std::get_if<std::string Options::*>(&e.field)) opts.*(*s) = v;
        if (auto w = std::get_if<WordField>(&e.field)) w->set(opts, v);
      }
    } catch (const YAML::BadConversion&) {
      const char* kind = std::holds_alternative<bool Options::*>(e.field) ? "true or false" : "a number";
      throw InputError(source, pos, "'" + full + "' = '" + value.Scalar() + "' is not " + kind);
    }
  }

  std::vector<Entry> entries_;
  std::vector<Nested> nested_;
};

/// How large and how deep a configuration file may be (core/limits.hpp holds the defaults as the
/// `limits` parameters).
struct ConfigFileLimits {
  std::uint64_t max_bytes = 4 << 20;
  int max_depth = 32;
};

/// One YAML configuration file; sections are read into options structs.
class ConfigFile {
 public:
  /// An empty configuration: every section takes its defaults.
  ConfigFile() : root_(YAML::Node(YAML::NodeType::Map)), source_("<defaults>") {}
  /// Loads `path`; throws InputError naming the file (and line) for a file that is not there or is
  /// larger than the limit (before it is parsed), a YAML syntax error, nesting deeper than the
  /// limit, or a key given twice in one map (YAML keeps one of them silently; this refuses both).
  static ConfigFile load(const std::string& path, const ConfigFileLimits& limits = {});
  /// Parses YAML text; `source` names it in messages. The same checks as load().
  static ConfigFile parse(const std::string& text, const std::string& source, const ConfigFileLimits& limits = {});

  /// The options struct for the dotted section `key` ("control.pursuit"), defaults overridden.
  template <class Options>
  Options section(const std::string& key) const {
    Options o{};
    Options::params().apply(find(key), o, source_, key);
    return o;
  }

  /// The whole file read into a root table's struct (its sections nested in it): an unknown
  /// section or key is refused with the file and line. Top-level sections named in `skip` belong
  /// to another reader and are left alone.
  template <class Root>
  Root read(const ParamTable<Root>& table, const std::vector<std::string>& skip = {}) const {
    YAML::Node node(YAML::NodeType::Map);
    for (const auto& kv : root_) {
      bool skipped = false;
      for (const auto& k : skip) skipped = skipped || (kv.first.IsScalar() && kv.first.Scalar() == k);
      if (!skipped) node.force_insert(kv.first, kv.second);
    }
    Root r{};
    table.apply(node, r, source_, "");
    return r;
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
