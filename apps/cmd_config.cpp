// `sleipnir config`: every parameter the stack reads, with its unit, default and range; `--yaml`
// writes them as one documented configuration file (config/sleipnir.yaml is that output).

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"

namespace sleipnir::apps {

namespace {

// The dotted keys as a tree, children in the order they were first listed.
struct KeyNode {
  std::string name;
  const core::ParamInfo* leaf = nullptr;
  std::vector<std::unique_ptr<KeyNode>> children;

  KeyNode& child(const std::string& n) {
    for (auto& c : children)
      if (c->name == n) return *c;
    children.push_back(std::make_unique<KeyNode>());
    children.back()->name = n;
    return *children.back();
  }
};

std::string comment(const core::ParamInfo& p) {
  std::string c = p.unit;
  if (!p.range.empty()) c += (c.empty() ? "" : ", ") + p.range;
  return c.empty() ? p.doc : c + ": " + p.doc;
}

void write_yaml(const KeyNode& node, int depth, std::ostream& out) {
  const std::string indent(std::size_t(2 * depth), ' ');
  for (const auto& c : node.children) {
    if (depth == 0) out << "\n";
    if (c->leaf) {
      out << indent << c->name << ": " << c->leaf->default_value << "  # " << comment(*c->leaf) << "\n";
    } else {
      out << indent << c->name << ":\n";
      write_yaml(*c, depth + 1, out);
    }
  }
}

}  // namespace

void register_config(CLI::App& app, std::vector<core::ParamInfo> (*parameters)()) {
  auto* cmd = app.add_subcommand("config", "List every configuration parameter with its unit, default and range");
  static bool json = false, yaml = false;
  cmd->add_flag("--json", json, "One JSON object per parameter");
  cmd->add_flag("--yaml", yaml, "One documented YAML configuration file of the defaults (config/sleipnir.yaml)");
  cmd->callback([parameters] {
    const auto params = parameters();
    if (yaml) {
      KeyNode root;
      for (const auto& p : params) {
        KeyNode* n = &root;
        std::size_t from = 0;
        for (std::size_t dot; (dot = p.key.find('.', from)) != std::string::npos; from = dot + 1) {
          n = &n->child(p.key.substr(from, dot - from));
        }
        n->child(p.key.substr(from)).leaf = &p;
      }
      std::cout << "# sleipnir configuration: the shipped defaults (the same values as the defaults in code), one tree.\n"
                   "# Every parameter: value, then its unit, allowed range and meaning. `sleipnir config` lists them all;\n"
                   "# a value out of range or an unknown key is refused at load with this file's line number.\n"
                   "# Written by `sleipnir config --yaml`.\n\n";
      write_yaml(root, 0, std::cout);
      return;
    }
    for (const auto& p : params) {
      if (json) {
        std::cout << nlohmann::json{{"key", p.key}, {"unit", p.unit}, {"default", p.default_value},
                                    {"range", p.range}, {"doc", p.doc}}
                         .dump()
                  << "\n";
      } else {
        std::cout << p.key << " = " << p.default_value << (p.unit.empty() ? "" : " " + p.unit)
                  << (p.range.empty() ? "" : "  " + p.range) << "  # " << p.doc << "\n";
      }
    }
  });
}

}  // namespace sleipnir::apps
