#pragma once
// Where the project's shipped files (routes/, config/) are found at run time.

#include <filesystem>
#include <string>

namespace sleipnir::core {

/// The source tree the program was built from (tests and benchmarks find their data beside it).
std::filesystem::path source_dir();

/// The folder holding `routes/` and `config/`: $SLEIPNIR_HOME if set, else the source tree the
/// program was built from, else the current directory.
std::filesystem::path project_dir();

/// `relative` under project_dir() if it exists there, else `relative` as given.
std::filesystem::path resolve_project_file(const std::string& relative);

}  // namespace sleipnir::core
