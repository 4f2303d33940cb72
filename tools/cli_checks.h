#ifndef FLEETMAP_TOOLS_CLI_CHECKS_H_
#define FLEETMAP_TOOLS_CLI_CHECKS_H_

#include <string>

#include <CLI/CLI.hpp>

namespace fleetmap::tools {

// Checks of command-line values for every fleetmap binary (fleetmap,
// fleetmap-agent), each naming the value given and what it must be. CLI11's
// own PositiveNumber and NonNegativeNumber print their range up to DBL_MAX,
// and its conversion to an unsigned 64-bit integer takes "-3" as 2^64 - 3.

// A number >= low (inclusive) or > low; `why` ends the message:
// "value -1 must be >= 0 (a noise cannot be negative)".
CLI::Validator AtLeast(double low, bool inclusive, std::string why);

// A seed: a whole number from 0 to 2^64 - 1, written in decimal digits only
// (no sign, no exponent): "--seed: value -3 is not a seed (a whole number
// from 0 to 18446744073709551615)".
CLI::Validator Seed();

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_CLI_CHECKS_H_
