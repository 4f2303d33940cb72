#include "core/scenario/scenario.h"

#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/scenario/scenario_geometry.h"
#include "tests/testing/temp_dir.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

const char* kRoom = FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb";

const SceneTransmitter& ByName(const ScenarioGeometry& g, const std::string& name) {
  for (const SceneTransmitter& t : g.transmitters()) {
    if (t.name == name) return t;
  }
  ADD_FAILURE() << "no transmitter " << name;
  return g.transmitters().front();
}

TEST(MirrorAtLineTest, ReflectsAcrossArbitraryLines) {
  const Eigen::Vector2d m = MirrorAtLine({8, 8}, {16, 0}, {16, 16});
  EXPECT_NEAR((m - Eigen::Vector2d(24, 8)).norm(), 0.0, 1e-12);
  const Eigen::Vector2d d = MirrorAtLine({1, 0}, {0, 0}, {1, 1});  // the line y = x
  EXPECT_NEAR((d - Eigen::Vector2d(0, 1)).norm(), 0.0, 1e-12);
}

class SymmetricRoomTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = ReadScenarioFile(kRoom);
    ASSERT_TRUE(s) << s.error();
    scenario_ = *s;
  }
  // Share of walkable hexagon centres (side 0.5 m) that see the transmitter.
  double SeenShare(const ScenarioGeometry& g, const std::string& name) {
    const HybridMap truth = g.TrueMap(0.5);
    const auto totals = truth.visibility.Totals();
    const auto it = totals.find(ByName(g, name).id);
    if (it == totals.end()) return 0.0;
    return it->second.first / (it->second.first + it->second.second);
  }
  Scenario scenario_;
};

TEST_F(SymmetricRoomTest, HasTheLayoutOfFig41) {
  EXPECT_EQ(scenario_.tracks.size(), 14u);
  const ScenarioGeometry g(scenario_);
  ASSERT_EQ(g.transmitters().size(), 7u);      // Tx0 and vTx1..vTx6
  for (TransmitterId id = 1; id <= 6; ++id) {  // numbered by reflector id
    EXPECT_EQ(g.transmitters()[id].name, "vTx" + std::to_string(id));
    EXPECT_EQ(g.transmitters()[id].id, id);
  }
  EXPECT_NEAR((ByName(g, "vTx1").position - Eigen::Vector2d(8, -8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ByName(g, "vTx2").position - Eigen::Vector2d(24, 8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ByName(g, "vTx3").position - Eigen::Vector2d(8, 24)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ByName(g, "vTx4").position - Eigen::Vector2d(-8, 8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ByName(g, "vTx5").position - Eigen::Vector2d(15, 8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ByName(g, "vTx6").position - Eigen::Vector2d(8, 15)).norm(), 0.0, 1e-12);
  // Tx0 at equal distance from walls 1-4: vTx1..vTx4 are symmetric about it.
  for (const char* v : {"vTx1", "vTx2", "vTx3", "vTx4"}) {
    EXPECT_NEAR((ByName(g, v).position - Eigen::Vector2d(8, 8)).norm(), 16.0, 1e-12);
  }
}

TEST_F(SymmetricRoomTest, VisibilityAreasDifferAsInFig42) {
  const ScenarioGeometry g(scenario_);
  const double tx0 = SeenShare(g, "Tx0"), v1 = SeenShare(g, "vTx1"), v2 = SeenShare(g, "vTx2"),
               v3 = SeenShare(g, "vTx3"), v4 = SeenShare(g, "vTx4"), v5 = SeenShare(g, "vTx5"),
               v6 = SeenShare(g, "vTx6");
  // Tx0, vTx1 and vTx4 are seen almost everywhere; vTx2 and vTx3 lose the
  // region the box shadows; vTx5 and vTx6 are seen in small regions only.
  EXPECT_GT(tx0, 0.9);
  EXPECT_GT(v1, 0.9);
  EXPECT_GT(v4, 0.9);
  EXPECT_LT(v2, v1 - 0.03);
  EXPECT_LT(v3, v4 - 0.03);
  EXPECT_GT(v5, 0.0);
  EXPECT_GT(v6, 0.0);
  EXPECT_LT(v5, 0.2);
  EXPECT_LT(v6, 0.2);
  // vTx2 and vTx3 are seen in different places, not just different amounts.
  const HybridMap truth = g.TrueMap(0.5);
  int differ = 0;
  for (const auto& cell : truth.visibility.cells()) {
    const auto a = truth.visibility.Counter(cell.cell, ByName(g, "vTx2").id);
    const auto b = truth.visibility.Counter(cell.cell, ByName(g, "vTx3").id);
    differ += a->seen != b->seen;
  }
  EXPECT_GT(differ, 20);
}

TEST_F(SymmetricRoomTest, BoxBlocksTheDirectPath) {
  const ScenarioGeometry g(scenario_);
  EXPECT_FALSE(g.IsVisible(ByName(g, "Tx0"), {14.5, 14.5}));  // behind the box
  EXPECT_TRUE(g.IsVisible(ByName(g, "Tx0"), {2, 2}));
  EXPECT_FALSE(g.IsWalkable({12.5, 12.5}));  // inside the box
  EXPECT_FALSE(g.IsWalkable({0.2, 5}));      // outside the walkable area
  EXPECT_TRUE(g.IsWalkable({5, 5}));
}

TEST_F(SymmetricRoomTest, TrueMapHasOneIdealObservationPerTransmitterAndCell) {
  const ScenarioGeometry g(scenario_);
  const HybridMap truth = g.TrueMap(1.0);
  EXPECT_EQ(truth.transmitters.size(), 7u);
  EXPECT_GT(truth.visibility.num_cells(), 70u);  // 225 m^2 of 2.6 m^2 hexagons
  for (const auto& cell : truth.visibility.cells()) {
    ASSERT_EQ(cell.counters.size(), 7u);
    for (const TxCounters& t : cell.counters) EXPECT_EQ(t.seen + t.not_seen, 1.0);
  }
  EXPECT_EQ(truth.FindTransmitter(ByName(g, "vTx3").id)->kind, TransmitterKind::kVirtual);
  EXPECT_EQ(truth.FindTransmitter(0)->kind, TransmitterKind::kPhysical);
}

// A short wall: a virtual transmitter is seen only where the reflection
// point falls on the wall segment, not on its line beyond the ends.
TEST(ScenarioGeometryTest, ReflectionPointMustLieOnTheWall) {
  Scenario s;
  s.segments.push_back({{4, 0}, {6, 0}, true, 1, "wall 1"});
  s.transmitters.push_back({0, "Tx0", {5, 2}});
  s.walkable_area = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  const ScenarioGeometry g(s);
  const SceneTransmitter& v = g.transmitters()[1];
  EXPECT_TRUE(v.is_virtual);
  EXPECT_NEAR((v.position - Eigen::Vector2d(5, -2)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(g.IsVisible(v, {5, 4}));    // reflection at (5, 0)
  EXPECT_FALSE(g.IsVisible(v, {9, 2}));   // reflection at (7, 0): beyond the wall's end
  EXPECT_FALSE(g.IsVisible(v, {5, -4}));  // behind the wall
  // A blocking segment on the second leg hides it.
  s.segments.push_back({{3, 3}, {7, 3}, false, 0, "screen"});
  const ScenarioGeometry blocked(s);
  EXPECT_FALSE(blocked.IsVisible(blocked.transmitters()[1], {5, 4}));
}

struct BadScenario {
  std::string name;
  std::string edit;  // appended to a valid scenario, or a full replacement
  std::string expected;
  bool replace = false;
};
void PrintTo(const BadScenario& b, std::ostream* os) { *os << b.name; }

const char* kValid = R"(
name: "t"
walls { id: 1 a { x: 0 y: 0 } b { x: 10 y: 0 } }
obstacles { name: "box" vertices { x: 4 y: 4 } vertices { x: 6 y: 4 } vertices { x: 6 y: 6 }
            vertices { x: 4 y: 6 } reflecting_edges { edge: 0 id: 2 } }
transmitters { id: 0 position { x: 2 y: 2 } }
walkable_area { x: 0.5 y: 0.5 } walkable_area { x: 9.5 y: 0.5 } walkable_area { x: 9.5 y: 9.5 }
walkable_area { x: 0.5 y: 9.5 }
tracks { id: 1 waypoints { x: 1 y: 1 } waypoints { x: 9 y: 1 } }
)";

class ScenarioValidationTest : public ::testing::TestWithParam<BadScenario> {
 protected:
  testing::ScopedTempDir dir_;
};

TEST_P(ScenarioValidationTest, IsRejectedNamingFileFieldAndValue) {
  const auto path = dir_ / "scenario.txtpb";
  std::ofstream(path) << (GetParam().replace ? GetParam().edit : kValid + GetParam().edit);
  const Result<Scenario> s = ReadScenarioFile(path);
  ASSERT_FALSE(s);
  EXPECT_THAT(s.error(), StartsWith(path.string() + ":"));
  EXPECT_THAT(s.error(), HasSubstr(GetParam().expected));
}

TEST(ScenarioValidationBaseTest, TheBaseScenarioIsValid) {
  testing::ScopedTempDir dir;
  std::ofstream(dir / "ok.txtpb") << kValid;
  const auto s = ReadScenarioFile(dir / "ok.txtpb");
  ASSERT_TRUE(s) << s.error();
  EXPECT_EQ(s->segments.size(), 5u);
  EXPECT_EQ(s->tracks.front().speed_mps, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    EveryRule, ScenarioValidationTest,
    ::testing::Values(
        BadScenario{"UnknownKey", "colour: 3\n", "colour"},
        BadScenario{"NonFinite", "walls { id: 7 a { x: nan y: 0 } b { x: 1 y: 1 } }",
                    "walls[1].a: (nan, 0) is not finite"},
        BadScenario{"ZeroLengthWall", "walls { id: 7 a { x: 1 y: 1 } b { x: 1 y: 1 } }",
                    "walls[1]: a and b coincide"},
        BadScenario{"ReflectorIdTwice", "walls { id: 2 a { x: 0 y: 9 } b { x: 9 y: 9 } }",
                    "obstacles[0].reflecting_edges[0].id: value 2 is already used by walls[1]"},
        BadScenario{"ObstacleTooSmall",
                    "obstacles { vertices { x: 1 y: 1 } vertices { x: 2 y: 1 } }",
                    "obstacles[1].vertices: 2 vertices, a polygon needs 3"},
        BadScenario{
            "ObstacleNotSimple",
            "obstacles { vertices { x: 1 y: 7 } vertices { x: 3 y: 9 } vertices { x: 3 y: 7 }"
            " vertices { x: 1 y: 9 } }",
            "obstacles[1].vertices: the polygon is not simple"},
        BadScenario{
            "ReflectingEdgeOutOfRange",
            "obstacles { vertices { x: 7 y: 7 } vertices { x: 8 y: 7 } vertices { x: 8 y: 8 }"
            " reflecting_edges { edge: 3 id: 9 } }",
            "obstacles[1].reflecting_edges[0].edge: value 3 is not below 3"},
        BadScenario{"DuplicateTransmitter", "transmitters { id: 0 position { x: 3 y: 3 } }",
                    "transmitters[1].id: value 0 duplicates transmitters[0].id"},
        BadScenario{"TrackTooShort", "tracks { id: 2 waypoints { x: 1 y: 1 } }",
                    "tracks[1].waypoints: 1 waypoints, a track needs 2"},
        BadScenario{"WaypointOutside",
                    "tracks { id: 2 waypoints { x: 1 y: 1 } waypoints { x: 20 y: 1 } }",
                    "tracks[1].waypoints[1]: (20, 1) is not in the walkable area"},
        BadScenario{"WaypointInObstacle",
                    "tracks { id: 2 waypoints { x: 1 y: 1 } waypoints { x: 5 y: 5 } }",
                    "tracks[1].waypoints[1]: (5, 5) is not in the walkable area"},
        BadScenario{"LegThroughObstacle",
                    "tracks { id: 2 waypoints { x: 5 y: 2 } waypoints { x: 5 y: 8 } }",
                    "tracks[1].waypoints[1]: the leg from waypoint 0 crosses obstacle box edge 0"},
        BadScenario{
            "BadSpeed",
            "tracks { id: 2 speed_mps: -1 waypoints { x: 1 y: 1 } waypoints { x: 2 y: 2 } }",
            "tracks[1].speed_mps: value -1 must be finite and > 0"},
        BadScenario{"DuplicateTrack",
                    "tracks { id: 1 waypoints { x: 1 y: 1 } waypoints { x: 2 y: 2 } }",
                    "tracks[1].id: value 1 duplicates tracks[0].id"},
        BadScenario{"NoWalkableArea", "name: \"x\"\n", "walkable_area: 0 vertices", true}),
    [](const auto& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace fleetmap
