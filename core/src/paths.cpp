#include "sleipnir/core/paths.hpp"

#include <cstdlib>

namespace sleipnir::core {

std::filesystem::path source_dir() { return SLEIPNIR_SOURCE_DIR; }

std::filesystem::path project_dir() {
  if (const char* home = std::getenv("SLEIPNIR_HOME"); home && *home) return home;
  if (std::filesystem::exists(source_dir() / "routes")) return source_dir();
  return std::filesystem::current_path();
}

std::filesystem::path resolve_project_file(const std::string& relative) {
  const std::filesystem::path given(relative);
  if (given.is_absolute() || std::filesystem::exists(given)) return given;
  const auto under = project_dir() / given;
  return std::filesystem::exists(under) ? under : given;
}

}  // namespace sleipnir::core
