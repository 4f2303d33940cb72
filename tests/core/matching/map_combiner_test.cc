#include "core/matching/map_combiner.h"

#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

Transmitter Gaussian(TransmitterId id, Eigen::Vector2d position, double variance) {
  Transmitter t;
  t.id = id;
  t.position = position;
  t.covariance = Eigen::Matrix2d::Identity() * variance;
  return t;
}

TEST(MergeTransmittersTest, FusesGaussiansByTheirCovariances) {
  const Transmitter a = Gaussian(1, {0.0, 0.0}, 1.0);
  const Transmitter b = Gaussian(9, {3.0, 0.0}, 2.0);
  const Transmitter m = MergeTransmitters(a, b, 0.1);
  EXPECT_EQ(m.id, 1u);
  EXPECT_NEAR(m.position.x(), 1.0, 1e-12);  // weights 2/3 and 1/3
  EXPECT_NEAR(m.covariance(0, 0), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.covariance(0, 1), 0.0, 1e-12);
}

TEST(MergeTransmittersTest, FusesPerfectlyKnownPositions) {
  const Transmitter m = MergeTransmitters(Gaussian(1, {0, 0}, 0.0), Gaussian(2, {1, 1}, 0.0), 0.1);
  EXPECT_NEAR((m.position - Eigen::Vector2d(0.5, 0.5)).norm(), 0.0, 1e-12);
  const Transmitter known =
      MergeTransmitters(Gaussian(1, {0, 0}, 0.0), Gaussian(2, {4, 4}, 1.0), 0.1);
  EXPECT_NEAR(known.position.norm(), 0.0, 1e-12);  // the known one wins
}

TEST(MergeTransmittersTest, UnitesAndThinsParticleClouds) {
  Transmitter a, b;
  a.particles = {{{0.00, 0.0}, 1.0}, {{0.02, 0.0}, 1.0}, {{1.0, 0.0}, 2.0}};
  b.particles = {{{0.01, 0.0}, 5.0}};
  a.kind = TransmitterKind::kUnknown;
  b.kind = TransmitterKind::kVirtual;
  b.clock_offset_m = 2.5;
  const Transmitter m = MergeTransmitters(a, b, 0.1);
  // Cloud a keeps half the mass (0.125, 0.125, 0.25), cloud b the other half;
  // the three particles near 0 share one 0.1 m cell.
  ASSERT_EQ(m.particles.size(), 2u);
  EXPECT_NEAR(m.particles[0].weight, 0.75, 1e-12);
  EXPECT_NEAR(m.particles[1].weight, 0.25, 1e-12);
  EXPECT_NEAR(m.position.x(), 0.125 * 0.0 + 0.125 * 0.02 + 0.25 * 1.0 + 0.5 * 0.01, 1e-12);
  EXPECT_EQ(m.kind, TransmitterKind::kVirtual);
  EXPECT_EQ(m.clock_offset_m, 2.5);
}

TEST(ThinParticlesTest, PreservesTotalWeightAndMean) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> w(0.0, 1.0);
  std::vector<Particle> cloud;
  for (int i = 0; i < 2000; ++i) cloud.push_back({{n(rng), n(rng)}, w(rng)});
  const auto thinned = ThinParticles(cloud, 0.25);
  EXPECT_LT(thinned.size(), cloud.size());
  double w0 = 0, w1 = 0;
  Eigen::Vector2d m0 = Eigen::Vector2d::Zero(), m1 = Eigen::Vector2d::Zero();
  for (const Particle& p : cloud) w0 += p.weight, m0 += p.weight * p.position;
  for (const Particle& p : thinned) w1 += p.weight, m1 += p.weight * p.position;
  EXPECT_NEAR(w0, w1, 1e-9);
  EXPECT_NEAR((m0 - m1).norm(), 0.0, 1e-9);
}

class CombineMapsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(3);
    world_ = testing::RandomWorldMap(rng, 5, 20.0, 3.0, 10.0, 1.0);
    user_ = world_;
    user_.agent_id = "alice";
    user_.transmitters.pop_back();  // user: ids 1, 4, 7, 10
    prior_from_user_ = Rigid2d(std::numbers::pi / 3, world_.visibility.grid().CellCenter({7, 2}));
    prior_ = TransformHybridMap(world_, prior_from_user_);
    prior_.agent_id = "bob";
    // Prior: renumbered 100 + id, so that only the associations relate them.
    for (Transmitter& t : prior_.transmitters) t.id += 100;
    absl::flat_hash_map<TransmitterId, TransmitterId> renumber;
    for (const Transmitter& t : world_.transmitters) renumber[t.id] = t.id + 100;
    prior_.visibility = prior_.visibility.RenameTransmitters(renumber);
    for (const Transmitter& t : user_.transmitters) associations_.push_back({t.id, t.id + 100});
  }

  HybridMap world_, user_, prior_;
  Rigid2d prior_from_user_;
  std::vector<Association> associations_;
};

TEST_F(CombineMapsTest, MergesAssociatedAndAddsTheRestInTheUserFrame) {
  const HybridMap c = CombineMaps(user_, prior_, prior_from_user_.inverse(), associations_, 0.1);
  EXPECT_EQ(c.agent_id, "alice");
  ASSERT_EQ(c.transmitters.size(), 5u);
  // The unassociated prior transmitter (world id 13) gets the next user id.
  const Transmitter* added = c.FindTransmitter(user_.NextFreeId());
  ASSERT_NE(added, nullptr);
  EXPECT_NEAR((added->position - world_.transmitters.back().position).norm(), 0.0, 1e-9);
  for (const Transmitter& t : user_.transmitters) {
    EXPECT_NEAR((c.FindTransmitter(t.id)->position - t.position).norm(), 0.0, 1e-9);
    // Two equal estimates: variance halves.
    EXPECT_NEAR(c.FindTransmitter(t.id)->covariance(0, 0), t.covariance(0, 0) / 2, 1e-12);
  }
}

TEST_F(CombineMapsTest, VisibilityCountsAreSummed) {
  const HybridMap c = CombineMaps(user_, prior_, prior_from_user_.inverse(), associations_, 0.1);
  const auto user_totals = user_.visibility.Totals();
  const auto prior_totals = prior_.visibility.Totals();
  const auto combined = c.visibility.Totals();
  for (const Association& a : associations_) {
    EXPECT_EQ(combined.at(a.user_id).first,
              user_totals.at(a.user_id).first + prior_totals.at(a.prior_id).first);
    EXPECT_EQ(combined.at(a.user_id).second,
              user_totals.at(a.user_id).second + prior_totals.at(a.prior_id).second);
  }
  // The added transmitter's counters come along under its new id.
  EXPECT_EQ(combined.at(user_.NextFreeId()), prior_totals.at(world_.transmitters.back().id + 100));
}

TEST_F(CombineMapsTest, CombinationIsCommutativeInTheCounts) {
  // Combining prior onto user, or user onto prior, gives the same counter
  // totals for every physical transmitter.
  const HybridMap up = CombineMaps(user_, prior_, prior_from_user_.inverse(), associations_, 0.1);
  std::vector<Association> reversed;
  for (const Association& a : associations_) reversed.push_back({a.prior_id, a.user_id});
  const HybridMap pu = CombineMaps(prior_, user_, prior_from_user_, reversed, 0.1);
  const auto t_up = up.visibility.Totals();
  const auto t_pu = pu.visibility.Totals();
  for (const Association& a : associations_) EXPECT_EQ(t_up.at(a.user_id), t_pu.at(a.prior_id));
}

}  // namespace
}  // namespace fleetmap
