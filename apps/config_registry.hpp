#pragma once
// Every options struct the program reads from config/*.yaml, listed once for `sleipnir config`.

#include <vector>

#include "sleipnir/core/params.hpp"

namespace sleipnir::apps {

std::vector<core::ParamInfo> all_parameters();

}  // namespace sleipnir::apps
