#include "tools/render/chart.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace fleetmap::render {
namespace {

using ::testing::HasSubstr;

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(LineChartTest, WritesPngAndSvgWithTheLabels) {
  const fleetmap::testing::ScopedTempDir dir;
  LineChart chart{"Speed", "N_hex", "microseconds", true, true, {}};
  chart.series.push_back({"ours", {10, 100, 1000}, {0.3, 2.5, 30.0}, true});
  chart.series.push_back({"baseline", {10, 100}, {5.0, 400.0}, false});
  ASSERT_TRUE(WriteLineChart(dir.path() / "c.png", chart));
  EXPECT_EQ(Read(dir.path() / "c.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  chart.legend_bottom_right = true;
  ASSERT_TRUE(WriteLineChart(dir.path() / "c.svg", chart));
  const std::string svg = Read(dir.path() / "c.svg");
  EXPECT_THAT(svg, HasSubstr("<svg"));
  // cairo draws text as glyphs; the picture differs with the legend moved.
  ASSERT_TRUE(WriteLineChart(
      dir.path() / "d.svg",
      LineChart{chart.title, chart.x_label, chart.y_label, true, true, chart.series, false}));
  EXPECT_NE(Read(dir.path() / "d.svg"), svg);
}

TEST(LineChartTest, BadPointsAreRefusedNamingSeriesAndValueAndNothingIsWritten) {
  const fleetmap::testing::ScopedTempDir dir;
  const auto path = dir.path() / "c.png";
  std::ofstream(path) << "kept";
  LineChart chart{"t", "x", "y", true, false, {}};
  const auto error = [&] {
    const Status s = WriteLineChart(path, chart);
    EXPECT_FALSE(s);
    return s ? std::string() : s.error();
  };
  EXPECT_THAT(error(), HasSubstr("no point"));
  chart.series.push_back({"ours", {1, 2}, {1.0}, true});
  EXPECT_THAT(error(), HasSubstr("series 'ours' has 2 x and 1 y values"));
  chart.series[0].y = {1.0, 2.0};
  chart.series[0].x = {0.0, 2.0};
  EXPECT_THAT(error(), HasSubstr("series 'ours' point 0: x = 0 is not positive"));
  chart.log_x = false;
  chart.series[0].y = {1.0, std::nan("")};
  EXPECT_THAT(error(), HasSubstr("series 'ours' point 1: y = nan is not finite"));
  EXPECT_EQ(Read(path), "kept");
  chart.series[0].y = {1.0, 1.0};  // a flat line is drawn
  EXPECT_TRUE(WriteLineChart(path, chart));
  EXPECT_NE(Read(path), "kept");
}

}  // namespace
}  // namespace fleetmap::render
