#pragma once
// What build a program is: its version and the source it was built from. Campaigns refuse to mix
// trials of different builds, and logs record it.

#include <string>

namespace sleipnir::core {

/// The project's version ("0.1.0").
std::string version();
/// The git commit the build was made from, with "+dirty.HASH" when the tree had uncommitted
/// changes (HASH: of the difference), or "unknown" without git.
std::string source_revision();

}  // namespace sleipnir::core
