#include "sleipnir/core/params.hpp"

#include <map>

#include <yaml-cpp/depthguard.h>

#include "sleipnir/core/files.hpp"

namespace sleipnir::core {

namespace {

// Keys given twice in one map, nesting deeper than the limit; aliases are followed, but no
// further than a bounded number of nodes (a YAML "billion laughs" stops there).
class TreeCheck {
 public:
  TreeCheck(const std::string& source, const ConfigFileLimits& limits, std::size_t max_nodes)
      : source_(source), limits_(limits), max_nodes_(max_nodes) {}

  void walk(const YAML::Node& node, int depth) {
    if (++nodes_ > max_nodes_) {
      throw InputError(source_, detail::node_position(node),
                       "expands to more than " + std::to_string(max_nodes_) + " nodes (aliases repeated within each other)");
    }
    if (!node.IsMap() && !node.IsSequence()) return;
    if (depth >= limits_.max_depth) {
      throw InputError(source_, detail::node_position(node),
                       "nested deeper than limits.max_config_depth = " + std::to_string(limits_.max_depth) + " levels");
    }
    if (node.IsSequence()) {
      for (const auto& item : node) walk(item, depth + 1);
      return;
    }
    std::map<std::string, std::string> seen;  // key -> line of its first appearance
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) {
        const std::string& key = kv.first.Scalar();
        const std::string line = detail::node_position(kv.first);
        const auto [it, fresh] = seen.emplace(key, line);
        if (!fresh) {
          throw InputError(source_, line, "duplicate key '" + key + "' (first given on line " + it->second + ")");
        }
      } else {
        walk(kv.first, depth + 1);
      }
      walk(kv.second, depth + 1);
    }
  }

 private:
  const std::string& source_;
  const ConfigFileLimits& limits_;
  std::size_t max_nodes_, nodes_ = 0;
};

}  // namespace

ConfigFile ConfigFile::load(const std::string& path, const ConfigFileLimits& limits) {
  return parse(read_text_file(path, limits.max_bytes, "limits.max_config_bytes = " + std::to_string(limits.max_bytes) + " bytes"),
               path, limits);
}

ConfigFile ConfigFile::parse(const std::string& text, const std::string& source, const ConfigFileLimits& limits) {
  if (text.size() > limits.max_bytes) {
    throw InputError(source, "", "is " + std::to_string(text.size()) + " bytes, more than limits.max_config_bytes = " +
                                     std::to_string(limits.max_bytes) + " bytes");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(source, std::to_string(e.mark.line + 1),
                     "nested deeper than limits.max_config_depth = " + std::to_string(limits.max_depth) + " levels");
  } catch (const YAML::ParserException& e) {
    throw InputError(source, std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(source, "1", "configuration must be a YAML map of sections");
  // A file of N bytes holds at most about N / 2 nodes written out; more is alias expansion.
  TreeCheck(source, limits, text.size() + 1024).walk(root, 0);
  return ConfigFile(root, source);
}

YAML::Node ConfigFile::find(const std::string& dotted) const {
  // yaml-cpp nodes are references: walk with reset() (assignment would overwrite the tree)
  // and look up through a const node (non-const operator[] inserts missing keys).
  YAML::Node node;
  node.reset(root_);
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node.IsMap()) return YAML::Node();
    const YAML::Node& cnode = node;
    const YAML::Node child = cnode[part];
    if (!child) return YAML::Node();
    node.reset(child);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return node;
}

}  // namespace sleipnir::core
