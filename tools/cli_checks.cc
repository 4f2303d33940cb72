#include "tools/cli_checks.h"

#include <charconv>
#include <cstdint>
#include <limits>
#include <utility>

#include <fmt/format.h>

namespace fleetmap::tools {

CLI::Validator AtLeast(double low, bool inclusive, std::string why) {
  return CLI::Validator(
      [low, inclusive, why = std::move(why)](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return fmt::format("{} is not a number", text);
        if (inclusive ? value >= low : value > low) return {};
        return fmt::format("value {} must be {} {:g} ({})", text, inclusive ? ">=" : ">", low, why);
      },
      "", "AtLeast");
}

CLI::Validator Seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        // from_chars takes no sign for an unsigned type, nor spaces.
        if (ec == std::errc() && ptr == end) return {};
        return fmt::format("value {} is not a seed (a whole number from 0 to {})", text,
                           std::numeric_limits<std::uint64_t>::max());
      },
      "", "Seed");
}

}  // namespace fleetmap::tools
