#include "tools/sensor_flags.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::tools {
namespace {

// Parses args (without the program name) into fresh options; the error of
// CLI11, if any, in *error.
SimulationOptions Parse(std::vector<std::string> args, std::string* error = nullptr) {
  SimulationOptions options;
  CLI::App app{"test", "fleetmap"};
  AddSensorNoiseFlags(app, options);
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    if (error != nullptr) *error = e.what();
  }
  return options;
}

TEST(SensorFlagsTest, NoiseScaleMultipliesTheDefaultsAndTheGivenNoises) {
  const SimulationOptions defaults;
  const SimulationOptions half = Parse({"--noise-scale", "0.5"});
  EXPECT_EQ(half.toa_std_m, 0.5 * defaults.toa_std_m);
  EXPECT_EQ(half.aoa_std_rad, 0.5 * defaults.aoa_std_rad);
  EXPECT_EQ(half.speed_std_mps, 0.5 * defaults.speed_std_mps);
  EXPECT_EQ(half.heading_std_rad, 0.5 * defaults.heading_std_rad);
  // A sensor's own flag is scaled too, before or after the factor.
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"--noise-scale", "0.5", "--toa-std", "0.3"},
                                             {"--toa-std", "0.3", "--noise-scale", "0.5"}}) {
    const SimulationOptions o = Parse(args);
    EXPECT_EQ(o.toa_std_m, 0.15) << args[0];
    EXPECT_EQ(o.aoa_std_rad, 0.5 * defaults.aoa_std_rad) << args[0];
  }
  const SimulationOptions none = Parse({"--noise-scale", "0"});
  EXPECT_EQ(none.toa_std_m, 0.0);
  EXPECT_EQ(none.heading_std_rad, 0.0);
  // Without the flag, nothing is scaled.
  EXPECT_EQ(Parse({"--aoa-std", "0.02"}).aoa_std_rad, 0.02);
  EXPECT_EQ(Parse({}).speed_std_mps, defaults.speed_std_mps);
}

TEST(SensorFlagsTest, ANegativeNoiseScaleIsRefusedWithItsValue) {
  std::string error;
  const SimulationOptions o = Parse({"--noise-scale", "-1"}, &error);
  EXPECT_THAT(error, ::testing::HasSubstr("--noise-scale: value -1 must be >= 0"));
  EXPECT_EQ(o.toa_std_m, SimulationOptions{}.toa_std_m);
}

// The filter's on/off flags (AddTrackRunFlags), parsed alone.
ChannelSlamOptions ParseTrackRunFlags(const std::vector<std::string>& args) {
  ThesisEvaluationOptions options;
  CLI::App app{"test", "fleetmap"};
  AddTrackRunFlags(app, options);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);
  return options.slam;
}

// An on/off flag: its default without it, on with --FLAG, off with --no-FLAG.
void ExpectOnOffFlag(const std::string& flag, bool ChannelSlamOptions::*field, bool by_default) {
  EXPECT_EQ(ParseTrackRunFlags({}).*field, by_default) << "(no flag)";
  EXPECT_TRUE(ParseTrackRunFlags({"--" + flag}).*field) << "--" << flag;
  EXPECT_FALSE(ParseTrackRunFlags({"--no-" + flag}).*field) << "--no-" << flag;
}

// Counting before a transmitter's first sighting is on (since 2026-12-24)
// unless turned off.
TEST(TrackRunFlagsTest, CountingBeforeFirstSightingIsOnUnlessTurnedOff) {
  ExpectOnOffFlag("count-before-first-sighting", &ChannelSlamOptions::count_before_first_sighting,
                  true);
}

// Clock offsets are kept >= 0 only when asked (measured worse, docs/slam.md).
TEST(TrackRunFlagsTest, NonnegativeClockOffsetIsOffUnlessAsked) {
  ExpectOnOffFlag("nonnegative-clock-offset", &ChannelSlamOptions::nonnegative_clock_offset, false);
}

// Regularized resampling is on by default (0.5, since 2026-12-24), 0 turns
// it off, and a negative factor is refused with its value.
TEST(TrackRunFlagsTest, RegularizationIsOnUnlessTurnedOff) {
  const auto parse = [](std::vector<std::string> args, std::string* error) {
    ThesisEvaluationOptions options;
    CLI::App app{"test", "fleetmap"};
    AddTrackRunFlags(app, options);
    std::reverse(args.begin(), args.end());
    try {
      app.parse(args);
    } catch (const CLI::ParseError& e) {
      *error = e.what();
    }
    return options.slam.regularization;
  };
  std::string error;
  EXPECT_EQ(parse({}, &error), 0.5);
  EXPECT_EQ(parse({"--regularization", "0"}, &error), 0.0);
  EXPECT_EQ(parse({"--regularization", "0.25"}, &error), 0.25);
  EXPECT_EQ(error, "");
  EXPECT_EQ(parse({"--regularization", "-1"}, &error), 0.5);
  EXPECT_THAT(error, ::testing::HasSubstr("--regularization: value -1 must be >= 0"));
}

}  // namespace
}  // namespace fleetmap::tools
