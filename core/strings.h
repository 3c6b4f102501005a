#pragma once
// Small string helpers every layer shares. Joining is fmt::join's (fmt/ranges.h).

#include <string>
#include <string_view>

namespace cohex {

/// `s` without leading and trailing whitespace (std::isspace in the "C" locale).
std::string trim(std::string_view s);

/// `s` in ASCII lower case; other bytes unchanged.
std::string lower(std::string_view s);

}  // namespace cohex
