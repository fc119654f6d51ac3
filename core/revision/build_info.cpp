#include "sleipnir/core/build_info.hpp"

#include "sleipnir_source_revision.h"

namespace sleipnir::core {

std::string version() { return SLEIPNIR_VERSION; }
std::string source_revision() { return SLEIPNIR_SOURCE_REVISION; }

}  // namespace sleipnir::core
