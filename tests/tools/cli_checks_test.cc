#include "tools/cli_checks.h"

#include <cstdint>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::tools {
namespace {

using ::testing::HasSubstr;

// What CLI11 says about `--value TEXT` checked by `check`; empty when the
// value passes. *seed gets the parsed value.
std::string Parse(const CLI::Validator& check, const std::string& text,
                  std::uint64_t* seed = nullptr) {
  std::uint64_t value = 0;
  CLI::App app{"test", "fleetmap"};
  app.add_option("--value", value)->check(check);
  std::vector<std::string> args = {text, "--value"};  // CLI11 takes them in reverse
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  if (seed != nullptr) *seed = value;
  return {};
}

TEST(CliChecksTest, ASeedIsAWholeNumberOfSixtyFourBitsWithoutSign) {
  std::uint64_t seed = 1;
  EXPECT_EQ(Parse(Seed(), "0", &seed), "");
  EXPECT_EQ(seed, 0u);
  EXPECT_EQ(Parse(Seed(), "18446744073709551615", &seed), "");
  EXPECT_EQ(seed, 18446744073709551615u);
  for (const char* bad : {"-3", "+3", "1.5", "1e3", "18446744073709551616", "3 ", "seven"}) {
    EXPECT_THAT(Parse(Seed(), bad),
                HasSubstr(std::string("--value: value ") + bad +
                          " is not a seed (a whole number from 0 to 18446744073709551615)"))
        << bad;
  }
}

TEST(CliChecksTest, AtLeastNamesTheValueTheBoundAndWhy) {
  EXPECT_EQ(Parse(AtLeast(2.0, true, "why"), "2"), "");
  EXPECT_THAT(Parse(AtLeast(2.0, false, "a reason"), "2"),
              HasSubstr("--value: value 2 must be > 2 (a reason)"));
  EXPECT_THAT(Parse(AtLeast(0.0, true, "a reason"), "-1"),
              HasSubstr("--value: value -1 must be >= 0 (a reason)"));
  EXPECT_THAT(Parse(AtLeast(0.0, true, "a reason"), "x"), HasSubstr("x is not a number"));
}

}  // namespace
}  // namespace fleetmap::tools
