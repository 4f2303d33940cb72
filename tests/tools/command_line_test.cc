#include "tools/command_line.h"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fleetmap::tools {
namespace {

// A root app with a nested subcommand, as `fleetmap gnss eval` is built.
struct Apps {
  CLI::App root{"test", "fleetmap"};
  CLI::App* eval = nullptr;
  std::string scene;
  std::string out;
  int particles = 30;
  double prior = 0.5;
  std::optional<double> prior_top;
  bool smoother = false;
  bool hot_start = true;
  bool base_rate = true;
  std::string label;

  Apps() {
    CLI::App* gnss = root.add_subcommand("gnss");
    eval = gnss->add_subcommand("eval");
    eval->add_option("SCENE", scene)->required();
    eval->add_option("-o,--out", out);
    eval->add_option("--particles", particles);
    eval->add_option("--prior", prior);
    eval->add_option("--prior-top", prior_top);
    eval->add_flag("--smoother", smoother);
    eval->add_flag("!--no-hot-start", hot_start);
    eval->add_flag("--base-rate,!--no-base-rate", base_rate);
    eval->add_option("--label", label);
  }

  std::string Parse(std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());  // CLI11 takes them reversed
    root.parse(args);
    return GivenCommandLine(*eval, {"--out"});
  }
};

TEST(GivenCommandLineTest, NamesTheSubcommandPathAndOnlyTheOptionsGiven) {
  Apps apps;
  EXPECT_EQ(apps.Parse({"gnss", "eval", "scene.txtpb"}), "fleetmap gnss eval scene.txtpb");
}

TEST(GivenCommandLineTest, ListsOptionsInDeclarationOrderWithTheValuesAsTyped) {
  Apps apps;
  // Typed out of order, with -o and a default value given explicitly.
  EXPECT_EQ(apps.Parse({"gnss", "eval", "--prior-top", "0.48", "-o", "out/x", "s.txtpb", "--prior",
                        "0.50", "--smoother", "--particles", "30"}),
            "fleetmap gnss eval s.txtpb --particles 30 --prior 0.50 --prior-top 0.48 --smoother");
  EXPECT_EQ(apps.out, "out/x");
}

TEST(GivenCommandLineTest, NamesNegatedFlagsAndQuotesWhatAShellWouldRead) {
  Apps apps;
  EXPECT_EQ(apps.Parse({"gnss", "eval", "my scene.txtpb", "--no-hot-start", "--label", "it's"}),
            "fleetmap gnss eval 'my scene.txtpb' --no-hot-start --label 'it'\\''s'");
  EXPECT_FALSE(apps.hot_start);
}

TEST(GivenCommandLineTest, NamesAFlagPairByTheNameGiven) {
  Apps off;
  EXPECT_EQ(off.Parse({"gnss", "eval", "s.txtpb", "--no-base-rate"}),
            "fleetmap gnss eval s.txtpb --no-base-rate");
  EXPECT_FALSE(off.base_rate);
  Apps on;
  EXPECT_EQ(on.Parse({"gnss", "eval", "s.txtpb", "--base-rate"}),
            "fleetmap gnss eval s.txtpb --base-rate");
  EXPECT_TRUE(on.base_rate);
}

TEST(GivenCommandLineTest, LeavesOutOnlyTheOptionsNamed) {
  Apps apps;
  apps.Parse({"gnss", "eval", "s", "-o", "d"});
  EXPECT_EQ(GivenCommandLine(*apps.eval), "fleetmap gnss eval s --out d");
}

TEST(GivenCommandLineTest, NamesTheRootByItsFileNameWhenArgvZeroNamedIt) {
  CLI::App root{"test"};
  CLI::App* eval = root.add_subcommand("eval");
  int seed = 1;
  eval->add_option("--seed", seed);
  const char* argv[] = {"/work/build/tools/fleetmap", "eval", "--seed", "2"};
  root.parse(4, argv);
  EXPECT_EQ(GivenCommandLine(*eval), "fleetmap eval --seed 2");
}

}  // namespace
}  // namespace fleetmap::tools
