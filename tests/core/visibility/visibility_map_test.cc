#include "core/visibility/visibility_map.h"

#include <algorithm>
#include <array>
#include <map>
#include <numbers>
#include <optional>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/hexgrid/cell_mover.h"
#include "core/hexgrid/hex_overlap.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::ElementsAre;
using ::testing::FieldsAre;

TEST(VisibilityMapTest, AddAccumulatesCountersSortedById) {
  VisibilityMap map(1.0);
  map.Add({0, 0}, 5, 1.0, 0.0);
  map.Add({0, 0}, 2, 0.0, 1.0);
  map.Add({0, 0}, 5, 0.5, 0.25);
  map.Add({1, -1}, 2, 2.0, 0.0);
  ASSERT_EQ(map.num_cells(), 2u);
  const VisibilityMap::Cell* cell = map.Find({0, 0});
  ASSERT_NE(cell, nullptr);
  EXPECT_THAT(cell->counters, ElementsAre(FieldsAre(2u, 0.0, 1.0), FieldsAre(5u, 1.5, 0.25)));
  EXPECT_EQ(map.Find({9, 9}), nullptr);
  EXPECT_FALSE(map.Counter({0, 0}, 3).has_value());
  EXPECT_EQ(map.Counter({1, -1}, 2)->seen, 2.0);
  const auto totals = map.Totals();
  EXPECT_EQ(totals.at(2), std::make_pair(2.0, 1.0));
  EXPECT_EQ(totals.at(5), std::make_pair(1.5, 0.25));
}

TEST(VisibilityMapDeathTest, RejectsNegativeOrNonFiniteCounters) {
  VisibilityMap map(1.0);
  EXPECT_DEATH(map.Add({0, 0}, 1, -1.0, 0.0), "counters must be finite");
  EXPECT_DEATH(map.Add({0, 0}, 1, 0.0, std::nan("")), "counters must be finite");
}

TEST(VisibilityMapTest, SubtractMapTakesBackAnAddition) {
  std::mt19937 rng(21);
  const VisibilityMap a = testing::RandomWorldMap(rng, 6, 15.0, 3.0, 10.0, 1.0).visibility;
  const VisibilityMap b = testing::AgentView(testing::RandomWorldMap(rng, 6, 15.0, 3.0, 10.0, 1.0),
                                             testing::RandomRigid(rng, 5.0), "b", 1, 1.0)
                              .visibility;
  VisibilityMap sum(1.0);
  sum.AddMap(a);
  sum.AddMap(b);
  ASSERT_GT(sum.num_cells(), a.num_cells());  // b adds cells a lacks
  sum.SubtractMap(b);
  // Whole counts sum and subtract exactly; cells only b had are gone.
  EXPECT_TRUE(sum == a);
  sum.SubtractMap(a);
  EXPECT_TRUE(sum.empty());
}

TEST(VisibilityMapTest, SubtractMapClampsRoundingAndDropsEmptyCounters) {
  VisibilityMap sum(1.0);
  sum.Add({0, 0}, 1, 0.1, 0.0);
  sum.Add({0, 0}, 2, 1.0, 1.0);
  VisibilityMap part(1.0);
  part.Add({0, 0}, 1, 0.1, 0.0);
  part.Add({0, 0}, 2, 0.3, 0.0);
  sum.Add({0, 0}, 1, 0.2, 0.0);  // 0.1 + 0.2 - 0.1 is not 0.2 in binary
  sum.SubtractMap(part);
  ASSERT_EQ(sum.num_cells(), 1u);
  EXPECT_NEAR(sum.Counter({0, 0}, 1)->seen, 0.2, 1e-15);
  EXPECT_NEAR(sum.Counter({0, 0}, 2)->seen, 0.7, 1e-15);
  VisibilityMap rest(1.0);
  rest.Add({0, 0}, 1, sum.Counter({0, 0}, 1)->seen, 0.0);
  sum.SubtractMap(rest);
  EXPECT_FALSE(sum.Counter({0, 0}, 1).has_value());
  EXPECT_TRUE(sum.Counter({0, 0}, 2).has_value());
}

// A map of quarter counts (sums and differences of them are exact).
VisibilityMap QuarterCounts(std::mt19937& rng, int cells, const std::vector<TransmitterId>& ids) {
  // From 1/4: a counter at (0, 0) would be dropped by a subtraction that
  // leaves it there (it carries no evidence), and the sums compared differ.
  std::uniform_int_distribution<int> quarters(1, 40), coordinate(-12, 12);
  VisibilityMap map(1.0);
  for (int i = 0; i < cells; ++i) {
    const HexCell cell{coordinate(rng), coordinate(rng)};
    for (const TransmitterId id : ids) {
      if (quarters(rng) % 3 == 0) continue;
      map.Add(cell, id, quarters(rng) / 4.0, quarters(rng) / 4.0);
    }
  }
  return map;
}

// A moved part stands for the map TransformAndRename (or
// RenameTransmitters) would build: adding it, replacing it by another and
// taking it back give the sums of those maps. With quarter counts every
// sum is exact, so the results must be equal, cell for cell.
TEST(VisibilityMapTest, MovedPartsAddReplaceAndSubtractAsTheMapsTheyStandFor) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap base = QuarterCounts(rng, 150, {1, 2, 3, 4});
    const VisibilityMap a = QuarterCounts(rng, 200, {1, 2, 3, 5});
    const VisibilityMap b = QuarterCounts(rng, 220, {1, 2, 3});
    const Rigid2d ta = testing::RandomRigid(rng, 6.0), tb = testing::RandomRigid(rng, 6.0);
    // a's 3 is dropped, its 5 becomes 3; b's 2 becomes 4.
    const absl::flat_hash_map<TransmitterId, TransmitterId> ra{{1, 1}, {2, 2}, {5, 3}};
    const absl::flat_hash_map<TransmitterId, TransmitterId> rb{{1, 1}, {2, 4}, {3, 2}};
    const bool stay = trial % 3 == 0;  // a's cells where they are (the anchor's share)
    const VisibilityMap::Moved old_part{&a, stay ? nullptr : &ta, &ra};
    const VisibilityMap::Moved new_part{&b, &tb, &rb};
    const VisibilityMap a_built = stay ? a.RenameTransmitters(ra) : TransformAndRename(a, ta, ra);
    const VisibilityMap b_built = TransformAndRename(b, tb, rb);
    const std::string label = "trial " + std::to_string(trial);

    VisibilityMap moved(1.0), built(1.0);
    moved.AddMap(base);
    built.AddMap(base);
    moved.AddMoved(old_part);
    built.AddMap(a_built);
    EXPECT_TRUE(moved == built) << label;
    moved.ReplaceMoved(old_part, new_part);
    built.SubtractMap(a_built);
    built.AddMap(b_built);
    EXPECT_TRUE(moved == built) << label;
    // The agent's next revision: most cells of b again, in (q, r) order as
    // decoded maps hold them (paired with b's where they land alike), some
    // counters changed, cells added and dropped.
    VisibilityMap b_sorted(1.0), b_next(1.0);
    std::vector<const VisibilityMap::Cell*> cells;
    for (const VisibilityMap::Cell& cell : b.cells()) cells.push_back(&cell);
    std::sort(cells.begin(), cells.end(), [](const auto* x, const auto* y) {
      return x->cell.q < y->cell.q || (x->cell.q == y->cell.q && x->cell.r < y->cell.r);
    });
    std::uniform_int_distribution<int> quarters(1, 40);
    for (std::size_t k = 0; k < cells.size(); ++k) {
      b_sorted.AddCounters(cells[k]->cell, cells[k]->counters);
      if (k % 10 == 3) continue;  // dropped
      for (const TxCounters& c : cells[k]->counters) {
        b_next.Add(cells[k]->cell, c.id, k % 4 == 0 ? quarters(rng) / 4.0 : c.seen, c.not_seen);
      }
      if (k % 7 == 0) b_next.Add({cells[k]->cell.q, 40}, 1, 1.0, 0.5);  // added
    }
    const VisibilityMap::Moved sorted_part{&b_sorted, &tb, &rb};
    const VisibilityMap::Moved next_part{&b_next, &tb, &rb};
    moved.ReplaceMoved(new_part, sorted_part);  // the same counters, another order
    EXPECT_TRUE(moved == built) << label;
    moved.ReplaceMoved(sorted_part, next_part);
    built.SubtractMap(b_built);
    built.AddMap(TransformAndRename(b_next, tb, rb));
    EXPECT_TRUE(moved == built) << label;
    moved.SubtractMoved(next_part);
    EXPECT_TRUE(moved == base) << label;  // cells only the parts had are gone
  }
}

// Subtracting one by one what was added one by one: where two cells land
// in one hexagon, rounding can take a counter to zero before its last part
// is subtracted (1 + 1e-17 is 1). That part is skipped, not an error, and
// the cell goes.
TEST(VisibilityMapTest, SubtractMovedSkipsWhatRoundingAlreadyTookAway) {
  const HexGrid grid(1.0);
  const Rigid2d turn(0.5, Eigen::Vector2d(0.3, 0.1));
  const CellMover mover(grid, turn);
  // Two cells that land together.
  std::optional<std::pair<HexCell, HexCell>> pair;
  std::map<std::uint64_t, HexCell> first_at;
  for (int q = -6; q <= 6 && !pair; ++q) {
    for (int r = -6; r <= 6 && !pair; ++r) {
      const HexCell landed = mover.Land(grid.CellCenter({q, r}));
      const auto [it, fresh] = first_at.try_emplace(CellKey(landed), HexCell{q, r});
      if (!fresh) pair.emplace(it->second, HexCell{q, r});
    }
  }
  ASSERT_TRUE(pair.has_value());
  VisibilityMap source(1.0);
  source.Add(pair->first, 7, 1.0, 0.0);
  source.Add(pair->second, 7, 1e-17, 0.0);
  source.Add(pair->second, 8, 2.0, 0.0);  // keeps the cell after 7 went
  const absl::flat_hash_map<TransmitterId, TransmitterId> same{{7, 7}, {8, 8}};
  const VisibilityMap::Moved part{&source, &turn, &same};
  VisibilityMap sum(1.0);
  sum.AddMoved(part);
  ASSERT_EQ(sum.num_cells(), 1u);
  EXPECT_EQ(sum.Counter(sum.cells().front().cell, 7)->seen, 1.0);
  sum.SubtractMoved(part);
  EXPECT_TRUE(sum.empty());
}

TEST(VisibilityMapDeathTest, SubtractMapRefusesWhatWasNeverAdded) {
  VisibilityMap sum(1.0);
  sum.Add({0, 0}, 1, 1.0, 0.0);
  VisibilityMap other(1.0);
  other.Add({3, 3}, 1, 1.0, 0.0);
  EXPECT_DEATH(sum.SubtractMap(other), "never added");
}

TEST(VisibilityMapTest, TransformPreservesCounterTotals) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const VisibilityMap map =
        testing::RandomVisibilityMap(rng, 0.5 + trial * 0.1, 400, {1, 2, 7}, true);
    const VisibilityMap moved = TransformVisibilityMap(map, testing::RandomRigid(rng, 1e3));
    EXPECT_EQ(moved.Totals(), map.Totals());  // integer counts: exact
    EXPECT_LE(moved.num_cells(), map.num_cells());
    EXPECT_GT(moved.num_cells(), map.num_cells() * 7 / 10);  // collisions are the exception
  }
}

TEST(VisibilityMapTest, IdentityAndWholeCellShiftsAreExact) {
  std::mt19937 rng(6);
  const VisibilityMap map = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1}, false);
  EXPECT_EQ(TransformVisibilityMap(map, Rigid2d::Identity()), map);
  // A shift by the centre of cell (3, -2) moves every cell by (3, -2).
  const Rigid2d shift(0.0, map.grid().CellCenter({3, -2}));
  const VisibilityMap moved = TransformVisibilityMap(map, shift);
  ASSERT_EQ(moved.num_cells(), map.num_cells());
  for (const auto& cell : map.cells()) {
    const auto* m = moved.Find({cell.cell.q + 3, cell.cell.r - 2});
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->counters, cell.counters);
  }
}

TEST(VisibilityMapTest, RotationBySixtyDegreesAboutACenterIsAGridSymmetry) {
  std::mt19937 rng(8);
  const VisibilityMap map = testing::RandomVisibilityMap(rng, 1.0, 200, {4}, false);
  const VisibilityMap moved =
      TransformVisibilityMap(map, Rigid2d(std::numbers::pi / 3, Eigen::Vector2d::Zero()));
  EXPECT_EQ(moved.num_cells(), map.num_cells());  // a bijection: no collisions
  EXPECT_EQ(moved.Totals(), map.Totals());
}

TEST(VisibilityMapTest, AreaWeightedMoveOfAGridSymmetryIsTheMoveByCentre) {
  std::mt19937 rng(6);
  const VisibilityMap map = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1}, false);
  EXPECT_EQ(AreaWeightedMove(map, Rigid2d::Identity()), map);
  for (const Rigid2d& t : {Rigid2d(0.0, map.grid().CellCenter({3, -2})),
                           Rigid2d(std::numbers::pi / 3, Eigen::Vector2d::Zero())}) {
    EXPECT_EQ(AreaWeightedMove(map, t), TransformVisibilityMap(map, t));
  }
}

// Each output counter is the mean of the source counters over the target,
// weighted by the covered shares (AreaSharer), where they cover at least
// min_coverage of it.
TEST(VisibilityMapTest, AreaWeightedMoveIsTheCoverageWeightedMean) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap map = testing::RandomVisibilityMap(rng, 1.0, 150, {1, 2, 7}, true);
    const Rigid2d t = testing::RandomRigid(rng, 50.0);
    const double min_coverage = trial < 5 ? 0.5 : 0.2;
    const VisibilityMap moved = AreaWeightedMove(map, t, min_coverage);
    // The expected means, from the shares.
    std::map<std::pair<HexCell, TransmitterId>, std::array<double, 3>> sums;  // W_Y, W_N, share
    const AreaSharer sharer(map.grid(), t);
    for (const auto& cell : map.cells()) {
      for (const AreaShare& s : sharer.Shares(cell.cell)) {
        for (const TxCounters& c : cell.counters) {
          auto& sum = sums[{s.cell, c.id}];
          sum[0] += s.fraction * c.seen;
          sum[1] += s.fraction * c.not_seen;
          sum[2] += s.fraction;
        }
      }
    }
    std::size_t expected_counters = 0;
    for (const auto& [key, sum] : sums) {
      const std::optional<TxCounters> got = moved.Counter(key.first, key.second);
      if (sum[2] < min_coverage) {
        EXPECT_FALSE(got.has_value());
        continue;
      }
      ++expected_counters;
      ASSERT_TRUE(got.has_value());
      EXPECT_NEAR(got->seen, sum[0] / sum[2], 1e-12);
      EXPECT_NEAR(got->not_seen, sum[1] / sum[2], 1e-12);
    }
    std::size_t counters = 0;
    for (const auto& cell : moved.cells()) counters += cell.counters.size();
    EXPECT_EQ(counters, expected_counters);
  }
}

// Where every hexagon holds the same counters, the moved map holds them too,
// in as many hexagons as the move by centre fills, give or take its border.
TEST(VisibilityMapTest, AreaWeightedMoveKeepsUniformCountersAndTheFootprint) {
  VisibilityMap map(1.0);
  for (int q = -12; q <= 12; ++q) {
    for (int r = -12; r <= 12; ++r) {
      if (HexGrid::Distance({q, r}, {0, 0}) <= 12) map.Add({q, r}, 3, 4.0, 1.0);
    }
  }
  std::mt19937 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    const Rigid2d t = testing::RandomRigid(rng, 30.0);
    const VisibilityMap moved = AreaWeightedMove(map, t);
    for (const auto& cell : moved.cells()) {
      ASSERT_EQ(cell.counters.size(), 1u);
      EXPECT_NEAR(cell.counters[0].seen, 4.0, 1e-12);
      EXPECT_NEAR(cell.counters[0].not_seen, 1.0, 1e-12);
    }
    const double by_centre = static_cast<double>(TransformVisibilityMap(map, t).num_cells());
    EXPECT_NEAR(static_cast<double>(moved.num_cells()), by_centre, 0.1 * by_centre);
  }
}

TEST(VisibilityMapTest, AddMapSumsCommonCellsAndCopiesTheRest) {
  VisibilityMap a(1.0), b(1.0);
  a.Add({0, 0}, 1, 1.0, 2.0);
  a.Add({1, 0}, 1, 3.0, 0.0);
  b.Add({0, 0}, 1, 0.5, 0.5);  // eqs. 3.15, 3.16
  b.Add({0, 0}, 2, 1.0, 0.0);
  b.Add({5, 5}, 2, 0.0, 4.0);
  VisibilityMap c = a;
  c.AddMap(b);
  EXPECT_EQ(c.num_cells(), 3u);
  EXPECT_THAT(c.Find({0, 0})->counters,
              ElementsAre(FieldsAre(1u, 1.5, 2.5), FieldsAre(2u, 1.0, 0.0)));
  EXPECT_THAT(c.Find({1, 0})->counters, ElementsAre(FieldsAre(1u, 3.0, 0.0)));
  EXPECT_THAT(c.Find({5, 5})->counters, ElementsAre(FieldsAre(2u, 0.0, 4.0)));
}

TEST(VisibilityMapTest, CombinationIsCommutativeInTheCounts) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const VisibilityMap a = testing::RandomVisibilityMap(rng, 1.0, 300, {0, 1, 2}, true);
    const VisibilityMap b = testing::RandomVisibilityMap(rng, 1.0, 300, {1, 2, 3}, true);
    VisibilityMap ab = a;
    ab.AddMap(b);
    VisibilityMap ba = b;
    ba.AddMap(a);
    EXPECT_EQ(ab, ba);
  }
}

TEST(VisibilityMapTest, RenameTransmittersMapsAndDrops) {
  VisibilityMap map(1.0);
  map.Add({0, 0}, 1, 1.0, 0.0);
  map.Add({0, 0}, 2, 0.0, 1.0);
  map.Add({0, 1}, 3, 2.0, 2.0);
  const VisibilityMap renamed = map.RenameTransmitters({{1, 20}, {2, 10}});
  EXPECT_THAT(renamed.Find({0, 0})->counters,
              ElementsAre(FieldsAre(10u, 0.0, 1.0), FieldsAre(20u, 1.0, 0.0)));
  EXPECT_EQ(renamed.Find({0, 1}), nullptr);  // id 3 dropped, the cell with it
}

// TransformAndRename reuses a renaming while neighbouring cells hold the same
// transmitters: cells whose lists change, repeat, lose every id or land in
// one hexagon must come out as counter-by-counter Add would make them.
TEST(VisibilityMapTest, TransformAndRenameEqualsCounterByCounterAdds) {
  std::mt19937 rng(11);
  VisibilityMap source(1.0);
  std::uniform_real_distribution<double> count(0.0, 5.0);
  const std::vector<std::vector<TransmitterId>> lists = {
      {1, 2, 3}, {1, 2, 3}, {2, 3}, {4}, {1, 2, 3}, {1, 3, 4}, {1, 3, 4}, {4}, {2}};
  for (int c = 0; c < 90; ++c) {
    for (const TransmitterId id : lists[c % lists.size()]) {
      source.Add({c % 10, c / 10}, id, count(rng), count(rng));
    }
  }
  const absl::flat_hash_map<TransmitterId, TransmitterId> rename = {{1, 30}, {2, 10}, {3, 20}};
  // Not a grid symmetry: some cells land in one hexagon.
  const Rigid2d moved(0.3, Eigen::Vector2d(0.4, -0.7));
  const HexGrid& grid = source.grid();
  const CellMover mover(grid, moved);
  VisibilityMap expected(1.0);
  for (const VisibilityMap::Cell& cell : source.cells()) {
    const HexCell to = mover.Land(grid.CellCenter(cell.cell));
    for (const TxCounters& t : cell.counters) {
      if (rename.contains(t.id)) expected.Add(to, rename.at(t.id), t.seen, t.not_seen);
    }
  }
  ASSERT_LT(expected.num_cells(), 90u);  // some landed together
  const VisibilityMap target = TransformAndRename(source, moved, rename);
  EXPECT_EQ(target.hex_side_m(), 1.0);
  EXPECT_EQ(target, expected);
  EXPECT_EQ(target.Totals().count(4), 0u);  // id 4 dropped everywhere
  VisibilityMap renamed(1.0);
  for (const VisibilityMap::Cell& cell : source.cells()) {
    for (const TxCounters& t : cell.counters) {
      if (rename.contains(t.id)) renamed.Add(cell.cell, rename.at(t.id), t.seen, t.not_seen);
    }
  }
  EXPECT_EQ(source.RenameTransmitters(rename), renamed);
}

// 10^5 cells with 32 transmitters each (eq. 3.2 for a large map) fit
// comfortably: the dense cell store holds 32 counters of 24 bytes per cell.
TEST(VisibilityMapTest, HundredThousandCellsWithThirtyTwoTransmittersFit) {
  VisibilityMap map(0.5);
  map.Reserve(100000);
  for (int i = 0; i < 100000; ++i) {
    const HexCell cell{i % 400 - 200, i / 400 - 125};
    for (TransmitterId id = 0; id < 32; ++id) map.Add(cell, id, 1.0, 0.0);
  }
  EXPECT_EQ(map.num_cells(), 100000u);
  EXPECT_EQ(map.Totals().at(31).first, 100000.0);
  EXPECT_LT(map.ApproximateMemoryBytes(), 128u << 20);
}

}  // namespace
}  // namespace fleetmap
