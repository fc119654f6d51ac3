#pragma once
// The independent Foxglove peers of tools/foxglove-check (npm, installed from its lock file by
// scripts/install-node-deps.sh): @mcap/core reads an MCAP file (read_mcap.js), and
// @foxglove/ws-protocol connects to the live view (view_client.js). A test that needs them calls
// foxglove_check_missing() and skips with its reason when it is not empty.

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "test_data.hpp"

namespace sleipnir::testing {

inline std::filesystem::path foxglove_check_dir() { return project_root() / "tools/foxglove-check"; }

/// Why the peers cannot run here ("" when they can).
inline std::string foxglove_check_missing() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node not installed (Debian package nodejs)";
  for (const char* pkg : {"@mcap/core", "@foxglove/ws-protocol", "@foxglove/schemas", "ws"}) {
    if (!std::filesystem::exists(foxglove_check_dir() / "node_modules" / pkg / "package.json")) {
      return std::string(pkg) + " not installed in " + foxglove_check_dir().string() +
             " (scripts/install-node-deps.sh runs npm ci there)";
    }
  }
  return "";
}

struct NodeResult {
  int exit_code = -1;
  std::string output;  // stdout
  nlohmann::json json;  // stdout's last line as JSON (null when it is not)
};

/// Runs `node tools/foxglove-check/SCRIPT ARGS` and parses the last line it prints.
inline NodeResult run_foxglove_check(const std::string& script, const std::string& args) {
  NodeResult r;
  const std::string cmd = "node " + (foxglove_check_dir() / script).string() + " " + args;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 65536> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto end = r.output.find_last_not_of('\n');
  if (end != std::string::npos) {
    const auto start = r.output.rfind('\n', end);
    r.json = nlohmann::json::parse(r.output.substr(start == std::string::npos ? 0 : start + 1, end + 1 - (start == std::string::npos ? 0 : start + 1)),
                                   nullptr, false);
    if (r.json.is_discarded()) r.json = nullptr;
  }
  return r;
}

}  // namespace sleipnir::testing
