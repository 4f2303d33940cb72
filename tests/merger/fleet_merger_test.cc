#include "merger/fleet_merger.h"

#include <algorithm>
#include <random>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/map_file.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::ElementsAre;
using testing::IsNearlyRigid;
using ::testing::Pair;

// Serialized merged map without its revision: equal content, equal bytes.
std::string Content(const HybridMap& merged) {
  HybridMap copy = merged;
  copy.revision = 0;
  return ToProto(copy).SerializeAsString();
}

class FleetMergerTest : public ::testing::Test {
 protected:
  FleetMergerTest() {
    std::mt19937 rng(7);
    world_ = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
    for (int a = 0; a < 3; ++a) agent_from_world_.push_back(testing::RandomRigid(rng, 50.0));
    options_.anchor_agent_id = "a0";
  }
  HybridMap View(int agent, std::uint64_t revision, double fraction = 1.0) const {
    return testing::AgentView(world_, agent_from_world_[agent], "a" + std::to_string(agent),
                              revision, fraction);
  }
  // The per-global-transmitter totals the merged map must hold: the sum over
  // the reports' merged revisions of each agent's totals, renamed.
  static std::map<TransmitterId, std::pair<double, double>> ExpectedTotals(
      const FleetMerger& merger, const std::map<std::string, HybridMap>& merged_maps) {
    std::map<TransmitterId, std::pair<double, double>> totals;
    for (const auto& [id, map] : merged_maps) {
      const AlignmentReport& r = merger.reports().at(id);
      for (const auto& [local, sums] : map.visibility.Totals()) {
        const auto a = std::find_if(r.associations.begin(), r.associations.end(),
                                    [local](const Association& x) { return x.user_id == local; });
        EXPECT_NE(a, r.associations.end()) << "transmitter " << local << " of " << id;
        if (a == r.associations.end()) continue;
        totals[a->prior_id].first += sums.first;
        totals[a->prior_id].second += sums.second;
      }
    }
    return totals;
  }
  static void ExpectTotalsNear(const std::map<TransmitterId, std::pair<double, double>>& actual,
                               const std::map<TransmitterId, std::pair<double, double>>& expected) {
    ASSERT_EQ(actual.size(), expected.size());
    for (const auto& [id, sums] : expected) {
      ASSERT_TRUE(actual.contains(id)) << id;
      EXPECT_NEAR(actual.at(id).first, sums.first, 1e-9) << id;
      EXPECT_NEAR(actual.at(id).second, sums.second, 1e-9) << id;
    }
  }

  HybridMap world_;
  std::vector<Rigid2d> agent_from_world_;
  MergerOptions options_;
};

TEST_F(FleetMergerTest, AlignsEveryAgentIntoTheAnchorFrame) {
  FleetMerger merger(options_);
  const auto reports = merger.Submit({View(0, 1), View(1, 1), View(2, 1)});
  ASSERT_EQ(reports.size(), 3u);
  EXPECT_EQ(merger.anchor(), "a0");
  EXPECT_EQ(merger.reports().at("a0").verdict, AgentVerdict::kAnchor);
  for (int a = 1; a < 3; ++a) {
    const AlignmentReport& r = merger.reports().at("a" + std::to_string(a));
    ASSERT_EQ(r.verdict, AgentVerdict::kMerged) << r.reason;
    const Rigid2d truth = agent_from_world_[0] * agent_from_world_[a].inverse();
    EXPECT_THAT(r.global_from_agent, IsNearlyRigid(truth, 1e-6, 1e-6));
    EXPECT_EQ(r.merged_revision, 1u);
    EXPECT_EQ(r.associations.size(), world_.transmitters.size());
  }
  // Every agent's transmitters fuse into one global transmitter each.
  EXPECT_EQ(merger.merged().transmitters.size(), world_.transmitters.size());
  ExpectTotalsNear(
      merger.merged().visibility.Totals(),
      ExpectedTotals(merger, {{"a0", View(0, 1)}, {"a1", View(1, 1)}, {"a2", View(2, 1)}}));
  EXPECT_EQ(merger.merged_revision(), 1u);
}

// The map with only the transmitters in `ids`, counters included, each
// reliable (std 0.1 m).
HybridMap KeepOnly(const HybridMap& map, const std::set<TransmitterId>& ids) {
  HybridMap out = map;
  std::erase_if(out.transmitters, [&](const Transmitter& t) { return !ids.contains(t.id); });
  for (Transmitter& t : out.transmitters) t.covariance = 0.01 * Eigen::Matrix2d::Identity();
  out.visibility = VisibilityMap(map.visibility.hex_side_m());
  for (const VisibilityMap::Cell& cell : map.visibility.cells()) {
    for (const TxCounters& c : cell.counters) {
      if (ids.contains(c.id)) out.visibility.Add(cell.cell, c.id, c.seen, c.not_seen);
    }
  }
  return out;
}

// The global id an agent's transmitter was given (its report's map).
TransmitterId GlobalIdOf(const AlignmentReport& report, TransmitterId local) {
  for (const Association& a : report.associations) {
    if (a.user_id == local) return a.prior_id;
  }
  ADD_FAILURE() << report.agent_id << " has no transmitter " << local;
  return 0;
}

// a2 shares only the world's transmitter 4 with the anchor, too few to match
// it, and is placed through a1, which never saw 4. Its estimate of 4 lies at
// the anchor's in the global frame, so it joins the anchor's (global
// transmitters, step 3): one global transmitter per world transmitter.
// Moved 3 m away, beyond the association distance, it stays one of its own.
TEST_F(FleetMergerTest, ATransmitterItsReferenceLacksJoinsAnotherAgentsEstimate) {
  const auto ids = [&](std::initializer_list<int> indexes) {
    std::set<TransmitterId> out;
    for (const int k : indexes) out.insert(world_.transmitters[k].id);
    return out;
  };
  const TransmitterId shared = world_.transmitters[4].id;
  for (const double shift : {0.0, 3.0}) {
    SCOPED_TRACE(shift);
    const HybridMap a0 = KeepOnly(View(0, 1), ids({0, 1, 2, 3, 4}));
    const HybridMap a1 = KeepOnly(View(1, 1), ids({0, 1, 2, 3, 5, 6, 7}));
    HybridMap a2 = KeepOnly(View(2, 1), ids({4, 5, 6, 7}));
    for (Transmitter& t : a2.transmitters) {
      if (t.id == shared) t.position += Eigen::Vector2d(shift, 0.0);
    }
    FleetMerger merger(options_);
    merger.Submit({a0, a1, a2});
    const AlignmentReport& r0 = merger.reports().at("a0");
    const AlignmentReport& r1 = merger.reports().at("a1");
    const AlignmentReport& r2 = merger.reports().at("a2");
    ASSERT_EQ(r1.verdict, AgentVerdict::kMerged) << r1.reason;
    ASSERT_EQ(r2.verdict, AgentVerdict::kMerged) << r2.reason;
    EXPECT_EQ(r2.reference_agent_id, "a1");
    if (shift == 0.0) {
      EXPECT_EQ(merger.merged().transmitters.size(), 8u);
      EXPECT_EQ(GlobalIdOf(r2, shared), GlobalIdOf(r0, shared));
    } else {
      EXPECT_EQ(merger.merged().transmitters.size(), 9u);
      EXPECT_NE(GlobalIdOf(r2, shared), GlobalIdOf(r0, shared));
    }
    // The transmitters shared with a reference keep one global id.
    for (const TransmitterId id : ids({5, 6, 7})) EXPECT_EQ(GlobalIdOf(r2, id), GlobalIdOf(r1, id));
    for (const TransmitterId id : ids({0, 1, 2, 3})) {
      EXPECT_EQ(GlobalIdOf(r1, id), GlobalIdOf(r0, id));
    }
  }
}

TEST_F(FleetMergerTest, CumulativeRevisionsReplaceRatherThanAdd) {
  FleetMerger merger(options_);
  merger.Submit({View(0, 1, 0.5), View(1, 1, 0.5)});
  merger.Submit({View(1, 2, 0.8)});
  merger.Submit({View(0, 2, 1.0), View(1, 3, 1.0)});
  ASSERT_EQ(merger.reports().at("a1").verdict, AgentVerdict::kMerged);
  EXPECT_EQ(merger.reports().at("a1").merged_revision, 3u);
  ExpectTotalsNear(merger.merged().visibility.Totals(),
                   ExpectedTotals(merger, {{"a0", View(0, 2)}, {"a1", View(1, 3)}}));
  // The same as a merger that only ever saw the latest revisions.
  FleetMerger fresh(options_);
  fresh.Submit({View(0, 2, 1.0), View(1, 3, 1.0)});
  EXPECT_TRUE(Content(merger.merged()) == Content(fresh.merged()));
}

TEST_F(FleetMergerTest, OrderDuplicationAndDelayDoNotChangeTheResult) {
  std::vector<HybridMap> samples;
  for (int a = 0; a < 3; ++a) {
    for (std::uint64_t rev = 1; rev <= 3; ++rev)
      samples.push_back(View(a, rev, 0.4 + 0.2 * static_cast<double>(rev)));
  }
  FleetMerger reference(options_);
  reference.Submit(samples);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<HybridMap> shuffled = samples;
    shuffled.insert(shuffled.end(), samples.begin(), samples.end());  // duplicates
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    FleetMerger merger(options_);
    for (HybridMap& m : shuffled) merger.Submit({m});  // one at a time, delayed ones late
    EXPECT_TRUE(Content(merger.merged()) == Content(reference.merged())) << "trial " << trial;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(merger.latest_revision("a" + std::to_string(a)), 3u);
    }
  }
}

TEST_F(FleetMergerTest, InvalidSamplesAreReportedAndChangeNothing) {
  FleetMerger merger(options_);
  merger.Submit({View(0, 1), View(1, 1)});
  const std::string before = Content(merger.merged());
  const std::uint64_t revision_before = merger.merged_revision();

  HybridMap other_hex = View(1, 2);
  other_hex.visibility = VisibilityMap(2.0);
  other_hex.visibility.Add({0, 0}, other_hex.transmitters.front().id, 1.0, 0.0);
  HybridMap no_revision = View(2, 0);
  HybridMap too_big = View(2, 1);
  options_.max_cells = 10;
  FleetMerger small(options_);
  const auto small_reports = small.Submit({too_big});
  ASSERT_EQ(small_reports.size(), 1u);
  EXPECT_EQ(small_reports[0].verdict, AgentVerdict::kInvalid);
  EXPECT_THAT(small_reports[0].reason, ::testing::HasSubstr("more than max_cells = 10"));

  const auto reports = merger.Submit({other_hex, no_revision});
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].verdict, AgentVerdict::kInvalid);
  EXPECT_THAT(reports[0].reason, ::testing::HasSubstr("visibility.hex_side_m: value 2 differs"));
  EXPECT_THAT(reports[0].reason, ::testing::HasSubstr("revision 1 stays merged"));
  EXPECT_EQ(reports[0].merged_revision, 1u);
  EXPECT_EQ(reports[1].verdict, AgentVerdict::kInvalid);
  EXPECT_THAT(reports[1].reason, ::testing::HasSubstr("revision: value 0"));
  const AlignmentReport decode = merger.Invalid("a1", 9, "visibility.seen: value nan");
  EXPECT_EQ(decode.verdict, AgentVerdict::kInvalid);

  EXPECT_TRUE(Content(merger.merged()) == before);
  EXPECT_EQ(merger.merged_revision(), revision_before);
  EXPECT_EQ(merger.latest_revision("a1"), 1u);
  EXPECT_EQ(merger.latest_revision("a2"), 0u);
  EXPECT_EQ(merger.reports().at("a1").verdict, AgentVerdict::kMerged);
}

TEST_F(FleetMergerTest, ARejectedAgentStaysUnmergedUntilARevisionPasses) {
  options_.matching.accept_first_without_overlap = false;
  FleetMerger merger(options_);
  // a2 maps a different world: nothing it holds agrees with the anchor's.
  std::mt19937 rng(99);
  HybridMap stranger = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
  stranger.agent_id = "a2";
  stranger.revision = 1;
  merger.Submit({View(0, 1), View(1, 1), stranger});
  const AlignmentReport& r = merger.reports().at("a2");
  EXPECT_THAT(r.verdict,
              ::testing::AnyOf(AgentVerdict::kRejected, AgentVerdict::kNotEnoughTransmitters));
  EXPECT_EQ(r.merged_revision, 0u);
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 1u), Pair("a1", 1u)));
  // Its next revision maps the same world as the others: merged.
  merger.Submit({View(2, 2)});
  EXPECT_EQ(merger.reports().at("a2").verdict, AgentVerdict::kMerged);
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 1u), Pair("a1", 1u), Pair("a2", 2u)));
  // A later revision that matches nothing takes it out again: the merged map
  // is that of the latest revisions, whatever came before.
  stranger.revision = 3;
  merger.Submit({stranger});
  const AlignmentReport& after = merger.reports().at("a2");
  EXPECT_NE(after.verdict, AgentVerdict::kMerged);
  EXPECT_EQ(after.revision, 3u);
  EXPECT_EQ(after.merged_revision, 0u);
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 1u), Pair("a1", 1u)));
  FleetMerger fresh(options_);
  fresh.Submit({View(0, 1), View(1, 1), stranger});
  EXPECT_TRUE(Content(fresh.merged()) == Content(merger.merged()));
}

TEST_F(FleetMergerTest, WithoutAConfiguredAnchorTheFirstQualifyingAgentIsTheAnchor) {
  options_.anchor_agent_id.clear();
  FleetMerger merger(options_);
  HybridMap poor = View(0, 1);
  poor.transmitters.resize(2);  // fewer than nt = 3
  poor.visibility =
      poor.visibility.RenameTransmitters({{poor.transmitters[0].id, poor.transmitters[0].id},
                                          {poor.transmitters[1].id, poor.transmitters[1].id}});
  merger.Submit({poor});
  EXPECT_EQ(merger.anchor(), "");
  EXPECT_EQ(merger.reports().at("a0").verdict, AgentVerdict::kWaitingForAnchor);
  merger.Submit({View(2, 1)});
  EXPECT_EQ(merger.anchor(), "a2");
  merger.Submit({View(1, 1)});
  EXPECT_EQ(merger.anchor(), "a2");  // sticky
  EXPECT_EQ(merger.reports().at("a1").verdict, AgentVerdict::kMerged);
}

TEST_F(FleetMergerTest, StateRoundTripRebuildsTheSameMergedMap) {
  FleetMerger merger(options_);
  merger.Submit({View(0, 1), View(1, 2, 0.7), View(2, 1, 0.9)});
  const proto::MergerState state = merger.ToState();
  proto::MergerState parsed;
  ASSERT_TRUE(parsed.ParseFromString(state.SerializeAsString()));
  Result<FleetMerger> restored = FleetMerger::FromState(parsed, options_);
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_TRUE(Content(restored->merged()) == Content(merger.merged()));
  EXPECT_EQ(restored->merged_revision(), merger.merged_revision());
  EXPECT_EQ(restored->reports(), merger.reports());
  // A duplicate after the restart changes nothing.
  EXPECT_TRUE(restored->Submit({View(1, 2, 0.7)}).empty());

  proto::MergerState corrupt = state;
  corrupt.mutable_agents(1)->mutable_latest()->mutable_visibility()->mutable_cells(0)->set_seen(
      0, -1.0);
  const Result<FleetMerger> bad = FleetMerger::FromState(corrupt, options_);
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), ::testing::StartsWith("agents[1].latest."));
  MergerOptions other = options_;
  other.merger_id = "other";
  EXPECT_FALSE(FleetMerger::FromState(state, other));
}

TEST_F(FleetMergerTest, FastUpdatesKeepVerifiedAlignmentsAndSettleOnTheCanonicalMap) {
  FleetMerger merger(options_);
  merger.Submit({View(0, 1, 0.5), View(1, 1, 0.5), View(2, 1, 0.5)});
  ASSERT_EQ(merger.placement().size(), 3u);
  EXPECT_FALSE(merger.provisional());
  const std::uint64_t canonical_revision = merger.merged_revision();

  // A merged agent's new revision: verified, not searched.
  const auto reports = merger.Submit({View(1, 2, 0.8)}, SubmitMode::kFast);
  EXPECT_TRUE(merger.provisional());
  const AlignmentReport& a1 = merger.reports().at("a1");
  ASSERT_EQ(a1.verdict, AgentVerdict::kMerged) << a1.reason;
  EXPECT_EQ(a1.merged_revision, 2u);
  EXPECT_TRUE(a1.provisional);
  EXPECT_EQ(a1.candidates_tried, 1);
  EXPECT_THAT(a1.reason, ::testing::HasSubstr("re-verified"));
  EXPECT_THAT(a1.global_from_agent,
              IsNearlyRigid(agent_from_world_[0] * agent_from_world_[1].inverse(), 1e-6, 1e-6));
  EXPECT_TRUE(std::any_of(reports.begin(), reports.end(),
                          [](const AlignmentReport& r) { return r.agent_id == "a1"; }));
  EXPECT_GT(merger.merged_revision(), canonical_revision);
  // The anchor's and another agent's new revisions, the same way.
  merger.Submit({View(0, 2, 0.9)}, SubmitMode::kFast);
  merger.Submit({View(2, 2, 1.0)}, SubmitMode::kFast);
  EXPECT_TRUE(merger.provisional());
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 2u), Pair("a1", 2u), Pair("a2", 2u)));
  // The provisional sum holds the latest revisions, not their history.
  const std::map<std::string, HybridMap> latest = {
      {"a0", View(0, 2, 0.9)}, {"a1", View(1, 2, 0.8)}, {"a2", View(2, 2, 1.0)}};
  ExpectTotalsNear(merger.merged().visibility.Totals(), ExpectedTotals(merger, latest));

  // Settling gives exactly the map of a merger that saw only the latest maps.
  const std::uint64_t provisional_revision = merger.merged_revision();
  const auto settled = merger.Settle();
  EXPECT_FALSE(merger.provisional());
  EXPECT_EQ(settled.size(), 3u);  // every report loses its provisional mark
  for (const auto& [id, r] : merger.reports()) EXPECT_FALSE(r.provisional) << id;
  EXPECT_GT(merger.merged_revision(), provisional_revision);
  FleetMerger fresh(options_);
  fresh.Submit({View(0, 2, 0.9), View(1, 2, 0.8), View(2, 2, 1.0)});
  EXPECT_TRUE(Content(merger.merged()) == Content(fresh.merged()));
  EXPECT_TRUE(merger.Settle().empty());  // nothing left to settle
}

// The counters of transmitter `id` in every cell of `map` set to (seen,
// not_seen), or dropped with the transmitter when `drop` is true.
HybridMap WithCounters(HybridMap map, TransmitterId id, double seen, double not_seen,
                       bool drop = false) {
  VisibilityMap visibility(map.visibility.hex_side_m());
  for (const VisibilityMap::Cell& cell : map.visibility.cells()) {
    for (const TxCounters& c : cell.counters) {
      if (c.id != id) {
        visibility.Add(cell.cell, c.id, c.seen, c.not_seen);
      } else if (!drop) {
        visibility.Add(cell.cell, c.id, seen, not_seen);
      }
    }
  }
  map.visibility = std::move(visibility);
  if (drop) std::erase_if(map.transmitters, [id](const Transmitter& t) { return t.id == id; });
  return map;
}

// On the fast path changed shares are taken out of the provisional sum and
// put back; where every share of a global transmitter is renamed, taking
// them out leaves what floating point could not cancel ((0.1 + 0.2) - 0.1 -
// 0.2 = 5.6e-17). Here the anchor's new revision drops the transmitter that
// a1 was associated with, so the global id of the pair is gone: the merged
// map must not keep a counter under it (a merged map naming a transmitter it
// does not hold is invalid, and subscribers reject it).
TEST_F(FleetMergerTest, AFastUpdateKeepsNoCounterUnderAGlobalIdThatIsGone) {
  const TransmitterId shared = world_.transmitters.front().id;
  FleetMerger merger(options_);
  merger.Submit(
      {WithCounters(View(0, 1), shared, 0.1, 0.1), WithCounters(View(1, 1), shared, 0.2, 0.2)});
  ASSERT_EQ(merger.placement().size(), 2u);
  const auto holds = [](const HybridMap& m, TransmitterId id) {
    return std::any_of(m.transmitters.begin(), m.transmitters.end(),
                       [id](const Transmitter& t) { return t.id == id; });
  };
  const AlignmentReport& before = merger.reports().at("a1");
  const auto pair = std::find_if(before.associations.begin(), before.associations.end(),
                                 [shared](const Association& a) { return a.user_id == shared; });
  ASSERT_NE(pair, before.associations.end());
  const TransmitterId gone = pair->prior_id;
  ASSERT_TRUE(holds(merger.merged(), gone));

  merger.Submit({WithCounters(View(0, 2), shared, 0, 0, /*drop=*/true)}, SubmitMode::kFast);
  ASSERT_TRUE(merger.provisional()) << "the fast path was not taken";
  EXPECT_EQ(merger.reports().at("a1").verdict, AgentVerdict::kMerged);
  EXPECT_FALSE(holds(merger.merged(), gone));
  for (const VisibilityMap::Cell& cell : merger.merged().visibility.cells()) {
    for (const TxCounters& c : cell.counters) {
      EXPECT_TRUE(holds(merger.merged(), c.id))
          << "counter (" << c.seen << ", " << c.not_seen << ") under transmitter " << c.id
          << ", which the merged map does not hold";
    }
  }
}

// The service's decoding thread makes each map's prior table
// (PrepareAgentMap); a merger given them decides, reports and sums exactly
// as one that makes them itself, on the fast path, the full match and
// settling. With SubmitInput::kAny, which may reorder a map's cells, the
// tables are dropped, and the result is the same too. Also with visibility
// inferred along rays, whose tables are the maps' ray sides (with the
// merger's reference side made once per revision).
TEST_F(FleetMergerTest, PreparedMapsGiveTheResultOfPlainOnes) {
  const auto decoded = [](HybridMap map) {
    Result<HybridMap> canonical = FromProto(ToProto(map));  // as dds::FromIdl makes it
    EXPECT_TRUE(canonical.has_value());
    return std::move(*canonical);
  };
  const auto plain = [&](std::vector<HybridMap> maps) {
    for (HybridMap& m : maps) m = decoded(std::move(m));
    return maps;
  };
  const std::vector<std::pair<std::vector<HybridMap>, SubmitMode>> steps = {
      {{View(0, 1, 0.5), View(1, 1, 0.5)}, SubmitMode::kCanonical},
      {{View(2, 1, 0.6)}, SubmitMode::kFast},  // a new agent: the full match
      {{View(1, 2, 0.8)}, SubmitMode::kFast},
      {{View(0, 2, 0.9), View(2, 2, 1.0)}, SubmitMode::kFast},
  };
  for (const bool rays : {false, true}) {
    MergerOptions options = options_;
    if (rays) {
      options.matching.ray_reach_m = 2.0;
      options.matching.ray_not_seen_only = true;
    }
    const auto prepared = [&](std::vector<HybridMap> maps, bool decode) {
      std::vector<PreparedAgentMap> out;
      for (HybridMap& m : maps) {
        out.push_back(PrepareAgentMap(decode ? decoded(std::move(m)) : m, options.matching));
        EXPECT_EQ(out.back().prior_table == nullptr, rays);
        EXPECT_EQ(out.back().ray_prior != nullptr, rays);
      }
      return out;
    };
    FleetMerger with_tables(options), without(options), any_input(options);
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const auto& [maps, mode] = steps[k];
      const std::string label = "step " + std::to_string(k) + (rays ? " with rays" : "");
      const auto a = with_tables.Submit(prepared(maps, true), mode, SubmitInput::kDecoded);
      const auto b = without.Submit(plain(maps), mode, SubmitInput::kDecoded);
      // Tables of the maps in the order they were made, not canonical.
      const auto c = any_input.Submit(prepared(maps, false), mode, SubmitInput::kAny);
      EXPECT_EQ(a, b) << label;
      EXPECT_EQ(a, c) << label;
      EXPECT_EQ(with_tables.provisional(), mode == SubmitMode::kFast && k >= 2) << label;
      EXPECT_TRUE(Content(with_tables.merged()) == Content(without.merged())) << label;
      EXPECT_TRUE(Content(with_tables.merged()) == Content(any_input.merged())) << label;
    }
    EXPECT_EQ(with_tables.placement().size(), 3u) << rays;
    EXPECT_EQ(with_tables.Settle(), without.Settle()) << rays;
    EXPECT_TRUE(Content(with_tables.merged()) == Content(without.merged())) << rays;
  }
}

TEST_F(FleetMergerTest, FastUpdatesFallBackToTheFullMatchWhenTheyDoNotApply) {
  options_.matching.accept_first_without_overlap = false;
  FleetMerger merger(options_);
  merger.Submit({View(0, 1), View(1, 1)});
  // A new agent is searched for with the full method: canonical at once.
  merger.Submit({View(2, 1)}, SubmitMode::kFast);
  EXPECT_FALSE(merger.provisional());
  EXPECT_EQ(merger.reports().at("a2").verdict, AgentVerdict::kMerged);
  // A revision that no longer agrees with the reference fails verification;
  // the full match then rejects it, as a fresh merger would.
  std::mt19937 rng(99);
  HybridMap stranger = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
  stranger.agent_id = "a2";
  stranger.revision = 2;
  merger.Submit({stranger}, SubmitMode::kFast);
  EXPECT_FALSE(merger.provisional());
  EXPECT_NE(merger.reports().at("a2").verdict, AgentVerdict::kMerged);
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 1u), Pair("a1", 1u)));
  FleetMerger fresh(options_);
  fresh.Submit({View(0, 1), View(1, 1), stranger});
  EXPECT_TRUE(Content(merger.merged()) == Content(fresh.merged()));
}

// A provisional map that a fallback to the full match makes canonical again
// gets a new revision, as Settle() gives it, even when the full match moves
// nothing: the service publishes the merged map when its revision changes,
// so subscribers would otherwise keep the provisional one (and wait for a
// settled map that never comes).
TEST_F(FleetMergerTest, AFallbackToTheFullMatchSettlesAProvisionalMapUnderANewRevision) {
  options_.matching.accept_first_without_overlap = false;
  FleetMerger merger(options_);
  // The anchor alone, then its next revision on the fast path: provisional.
  merger.Submit({View(0, 1)});
  merger.Submit({View(0, 2, 0.8)}, SubmitMode::kFast);
  ASSERT_TRUE(merger.provisional());
  const std::uint64_t provisional_revision = merger.merged_revision();
  // An agent that matches nothing: the fast path does not apply, the full
  // match rejects it and the placement stays as it was.
  std::mt19937 rng(99);
  HybridMap stranger = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
  stranger.agent_id = "a2";
  stranger.revision = 1;
  const auto reports = merger.Submit({stranger}, SubmitMode::kFast);
  ASSERT_NE(merger.reports().at("a2").verdict, AgentVerdict::kMerged);
  EXPECT_THAT(merger.placement(), ElementsAre(Pair("a0", 2u)));
  EXPECT_FALSE(merger.provisional());
  EXPECT_GT(merger.merged_revision(), provisional_revision);
  EXPECT_EQ(merger.merged().revision, merger.merged_revision());
  for (const auto& [id, r] : merger.reports()) EXPECT_FALSE(r.provisional) << id;
  // The anchor's report loses its provisional mark, and says so.
  EXPECT_TRUE(std::any_of(reports.begin(), reports.end(),
                          [](const AlignmentReport& r) { return r.agent_id == "a0"; }));
  EXPECT_TRUE(merger.Settle().empty());
  // From a canonical map a submission that moves nothing keeps the revision.
  const std::uint64_t settled = merger.merged_revision();
  stranger.revision = 2;
  merger.Submit({stranger}, SubmitMode::kFast);
  EXPECT_EQ(merger.merged_revision(), settled);
}

TEST(MergerOptionsTest, ValidatesEveryField) {
  proto::MergerConfig config;
  config.set_hex_side_m(-1.0);
  const auto r = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "m.txtpb: hex_side_m: value -1 must be finite and > 0");
  config.set_hex_side_m(0.5);
  config.mutable_matching()->set_nt(9);
  const auto r2 = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r2);
  EXPECT_THAT(r2.error(), ::testing::StartsWith("m.txtpb: matching."));
  config.mutable_matching()->clear_nt();
  // An enum number that names no value is an error, not the default.
  config.mutable_matching()->set_mismatch_test(static_cast<proto::MismatchTest>(9));
  const auto bad_enum = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(bad_enum);
  EXPECT_EQ(bad_enum.error(), "m.txtpb: matching.mismatch_test: value 9 is not a MismatchTest");
  config.mutable_matching()->clear_mismatch_test();
  config.set_snapshot_period_s(0.0);
  EXPECT_FALSE(MergerOptionsFromProto(config, "m.txtpb"));
  config.set_snapshot_period_s(2.0);
  config.set_settle_after_s(-0.1);
  const auto r3 = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r3);
  EXPECT_EQ(r3.error(), "m.txtpb: settle_after_s: value -0.1 must be finite and >= 0");
  config.set_settle_after_s(0.0);  // canonical only
  config.mutable_joint_occupancy()->set_damping(1.0);
  const auto r4 = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r4);
  EXPECT_EQ(r4.error(), "m.txtpb: joint_occupancy.damping: value 1 must be in [0, 1)");
  config.mutable_joint_occupancy()->set_damping(0.4);  // the paper's rho
  config.mutable_joint_occupancy()->set_prior_top(1.0);
  const auto r5 = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r5);
  EXPECT_EQ(r5.error(), "m.txtpb: joint_occupancy.prior_top: value 1 must be in (0, 1)");
  config.mutable_joint_occupancy()->set_prior_top(0.48);
  config.mutable_joint_occupancy()->set_neighbour_coupling(-0.5);
  const auto r6 = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_FALSE(r6);
  EXPECT_EQ(r6.error(),
            "m.txtpb: joint_occupancy.neighbour_coupling: value -0.5 must be finite and >= 0");
  config.mutable_joint_occupancy()->set_neighbour_coupling(0.3);
  const auto ok = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_EQ(ok->hex_side_m, 0.5);
  EXPECT_EQ(ok->snapshot_period_s, 2.0);
  EXPECT_EQ(ok->settle_after_s, 0.0);
  EXPECT_EQ(ok->joint_occupancy.bp.damping, 0.4);
  EXPECT_EQ(ok->joint_occupancy.prior_top, 0.48);
  EXPECT_EQ(ok->joint_occupancy.bp.neighbour_coupling, 0.3);
}

// reject_ambiguous (the default) needs every candidate checked: any
// selection becomes best visibility, except separated, which is kept.
TEST(MergerOptionsTest, RejectAmbiguousKeepsTheSeparatedSelection) {
  proto::MergerConfig config;
  config.mutable_matching()->set_selection(proto::CANDIDATE_SELECTION_FIRST_PASSING);
  const auto first = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_TRUE(first) << first.error();
  ASSERT_TRUE(first->reject_ambiguous);
  EXPECT_EQ(first->matching.selection, MatchingOptions::Selection::kBestVisibility);
  config.mutable_matching()->set_selection(proto::CANDIDATE_SELECTION_SEPARATED);
  const auto separated = MergerOptionsFromProto(config, "m.txtpb");
  ASSERT_TRUE(separated) << separated.error();
  EXPECT_EQ(separated->matching.selection, MatchingOptions::Selection::kSeparated);
  MergerOptions direct = *separated;
  direct.matching.selection = MatchingOptions::Selection::kFirstPassing;
  EXPECT_FALSE(direct.Validate());
}

}  // namespace
}  // namespace fleetmap
