#pragma once
// Shared test data lives in ../shared/data beside the project root (see its README). Tests that
// need it skip with the reason when it is absent; the build never depends on it.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sleipnir/core/paths.hpp"

namespace sleipnir::testing {

inline std::filesystem::path project_root() { return ::sleipnir::core::source_dir(); }

inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("SLEIPNIR_SHARED_DATA"); env && *env) return env;
  return project_root().parent_path() / "shared" / "data";
}

/// The path of `relative` under the shared data folder, or "" when it is missing.
inline std::filesystem::path shared_data(const std::string& relative) {
  const auto p = shared_data_dir() / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

}  // namespace sleipnir::testing

/// Skips the current test, saying which file is missing, when shared data is not present.
#define SLEIPNIR_REQUIRE_SHARED_DATA(var, relative)                                              \
  const std::filesystem::path var = ::sleipnir::testing::shared_data(relative);                 \
  if (var.empty()) {                                                                             \
    GTEST_SKIP() << "shared test data not found: " << (::sleipnir::testing::shared_data_dir() / \
                                                       (relative)).string()                      \
                 << " (set SLEIPNIR_SHARED_DATA or place ../shared/data beside the project)";    \
  }
