#include "sleipnir/core/params.hpp"

#include <fstream>
#include <sstream>

namespace sleipnir::core {

ConfigFile ConfigFile::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

ConfigFile ConfigFile::parse(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(source, "1", "configuration must be a YAML map of sections");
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
