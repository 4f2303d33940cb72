#include "core/occupancy/loopy_bp.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <absl/container/flat_hash_set.h>
#include <gtest/gtest.h>

#include "core/occupancy/particles.h"
#include "core/occupancy/snr_model.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {
namespace {

// A 4 x 4 x 5 m block in a 24 x 24 x 8 m grid of 1 m cells, receivers on the
// ground around it, 32 satellites; SNR 44 dB where the true ray is clear,
// 26 dB where the block is in the way (Omega_hat 45 dB).
class BlockScene : public ::testing::Test {
 protected:
  BlockScene() : grid_(Eigen::Vector3d::Zero(), 1.0, 24, 24, 8) {
    for (int z = 0; z < 5; ++z)
      for (int y = 10; y < 14; ++y)
        for (int x = 10; x < 14; ++x) occupied_.insert(grid_.Index(x, y, z));
    for (double x = 1.5; x < 23.0; x += 2.0) {
      for (double y = 1.5; y < 23.0; y += 2.0) {
        if (x > 8.0 && x < 16.0 && y > 8.0 && y < 16.0) continue;
        receivers_.emplace_back(x, y, 0.5);
      }
    }
    for (const double el : {20.0, 35.0, 50.0, 65.0})
      for (double az = 0.0; az < 360.0; az += 45.0) satellites_.emplace_back(el, az + el);
  }
  bool Clear(const Eigen::Vector3d& p, const Eigen::Vector3d& d) const {
    std::vector<std::int64_t> cells;
    grid_.TraceRay(p, d, cells);
    for (const std::int64_t c : cells)
      if (occupied_.contains(c)) return false;
    return true;
  }
  // One factor per (epoch, satellite), rays from the given particles.
  void AddFactors(int epoch, const Eigen::Vector3d& truth,
                  const std::vector<Eigen::Vector3d>& particles,
                  std::vector<SnrFactor>& out) const {
    for (const auto& [el, az] : satellites_) {
      const Eigen::Vector3d d = SatelliteDirection(el, az);
      const double snr = Clear(truth, d) ? 44.0 : 26.0;
      const SnrLikelihood lik = EvaluateSnr(snr, 45.0, SnrModelOptions{});
      SnrFactor f;
      f.epoch = epoch;
      f.f_los = lik.los;
      f.f_nlos = lik.nlos;
      std::vector<std::int64_t> ray;
      for (const Eigen::Vector3d& p : particles) {
        ray.clear();
        grid_.TraceRay(p, d, ray);
        f.AddRay(ray);
      }
      out.push_back(std::move(f));
    }
  }

  VoxelGrid grid_;
  absl::flat_hash_set<std::int64_t> occupied_;
  std::vector<Eigen::Vector3d> receivers_;
  std::vector<std::pair<double, double>> satellites_;
};

TEST_F(BlockScene, MappingWithKnownPositionsRecoversTheBlock) {
  std::vector<SnrFactor> factors;
  std::vector<int> k;
  for (const Eigen::Vector3d& p : receivers_) {
    AddFactors(static_cast<int>(k.size()), p, {p}, factors);
    k.push_back(1);
  }
  LoopyBpOptions options;
  options.update_positions = false;
  const LoopyBpResult r = RunLoopyBp(k, factors, options);
  EXPECT_TRUE(r.converged) << r.iterations << " iterations, residual " << r.residual;
  int open = 0, open_right = 0, occ = 0, occ_right = 0;
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    if (occupied_.contains(r.cells[i])) {
      ++occ;
      occ_right += r.p_occupied[i] > 0.5;
    } else {
      ++open;
      open_right += r.p_occupied[i] < 0.5;
    }
  }
  ASSERT_GT(occ, 20);
  ASSERT_GT(open, 500);
  // The targets: >= 95 % of observed open cells, >= 80 % of occupied.
  EXPECT_GE(open_right, 0.95 * open) << open_right << " of " << open;
  EXPECT_GE(occ_right, 0.80 * occ) << occ_right << " of " << occ;
  RecordProperty("open_right", open_right);
  RecordProperty("occupied_right", occ_right);
}

TEST_F(BlockScene, SlamPullsParticlesTowardsTheTruePositionsAgainstAPriorMap) {
  // Hot start: the block known with confidence (patent: a prior map; with a
  // weak prior, 0.95, the map absorbs part of the position error and the
  // error falls by only ~25 %); positions from fixes with 3 m noise.
  LoopyBpOptions options;
  options.prior_occupied = 0.01;
  for (const std::int64_t c : occupied_) options.prior_map[c] = 0.99;
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0.0, 3.0);
  std::vector<SnrFactor> factors;
  std::vector<int> k;
  std::vector<std::vector<Eigen::Vector3d>> particles;
  std::vector<Eigen::Vector3d> truth, fixes;
  for (const Eigen::Vector3d& p : receivers_) {
    // Receivers near the block see it: their SNR says where they are.
    if ((p.head<2>() - Eigen::Vector2d(12.0, 12.0)).norm() > 8.0) continue;
    const Eigen::Vector3d fix = p + Eigen::Vector3d(noise(rng), noise(rng), 0.0);
    particles.push_back(SobolGaussianParticles(fix, Eigen::Matrix2d::Identity() * 9.0, 30));
    AddFactors(static_cast<int>(k.size()), p, particles.back(), factors);
    k.push_back(30);
    truth.push_back(p);
    fixes.push_back(fix);
  }
  ASSERT_GE(truth.size(), 8u);
  const LoopyBpResult r = RunLoopyBp(k, factors, options);
  double raw = 0.0, corrected = 0.0;
  for (std::size_t t = 0; t < truth.size(); ++t) {
    raw += (fixes[t] - truth[t]).head<2>().norm();
    corrected +=
        (EstimatePosition(particles[t], r.particle_weights[t]).mean - truth[t]).head<2>().norm();
  }
  raw /= static_cast<double>(truth.size());
  corrected /= static_cast<double>(truth.size());
  EXPECT_LT(corrected, 0.7 * raw) << "mean horizontal error: fixes " << raw << " m, corrected "
                                  << corrected << " m";
  RecordProperty("raw_error_m", std::to_string(raw));
  RecordProperty("corrected_error_m", std::to_string(corrected));
}

TEST_F(BlockScene, TheResultDoesNotDependOnTheThreadsOrTheCellIds) {
  // SLAM with 30 particles per fix: every parallel loop in play. The same
  // problem with its cell ids spread far apart (numbered through the hash
  // map instead of the dense array) must give the same beliefs too.
  std::vector<SnrFactor> factors;
  std::vector<int> k;
  for (std::size_t t = 0; t < receivers_.size(); t += 3) {
    AddFactors(static_cast<int>(k.size()), receivers_[t],
               SobolGaussianParticles(receivers_[t], Eigen::Matrix2d::Identity() * 4.0, 30),
               factors);
    k.push_back(30);
  }
  std::vector<SnrFactor> spread = factors;
  constexpr std::int64_t kStride = 1'000'003;  // monotonic: the same cell order
  for (SnrFactor& f : spread)
    for (std::int64_t& c : f.cells) c = c * kStride - 5;
  LoopyBpOptions options;
  options.max_iterations = 20;
  options.residual_threshold = 0.0;
  options.num_threads = 1;
  const LoopyBpResult one = RunLoopyBp(k, factors, options);
  ASSERT_EQ(one.iterations, 20);
  for (const int threads : {2, 3}) {
    options.num_threads = threads;
    const LoopyBpResult many = RunLoopyBp(k, factors, options);
    EXPECT_EQ(many.cells, one.cells) << threads << " threads";
    EXPECT_EQ(many.p_occupied, one.p_occupied) << threads << " threads";
    EXPECT_EQ(many.particle_weights, one.particle_weights) << threads << " threads";
    EXPECT_EQ(many.residual, one.residual) << threads << " threads";
  }
  const LoopyBpResult far = RunLoopyBp(k, spread, options);
  ASSERT_EQ(far.cells.size(), one.cells.size());
  for (std::size_t i = 0; i < one.cells.size(); ++i) {
    ASSERT_EQ(far.cells[i], one.cells[i] * kStride - 5);
  }
  EXPECT_EQ(far.p_occupied, one.p_occupied);
  EXPECT_EQ(far.particle_weights, one.particle_weights);

  // The correlated prior's messages run on every core too: coupled, the
  // beliefs move, and still do not depend on the threads.
  options.num_threads = 1;
  options.neighbour_coupling = 0.5;
  for (std::size_t i = 0; i + 1 < one.cells.size(); ++i) {
    options.neighbour_pairs.emplace_back(one.cells[i], one.cells[i + 1]);
  }
  const LoopyBpResult coupled = RunLoopyBp(k, factors, options);
  EXPECT_NE(coupled.p_occupied, one.p_occupied);
  for (const int threads : {2, 3}) {
    options.num_threads = threads;
    const LoopyBpResult many = RunLoopyBp(k, factors, options);
    EXPECT_EQ(many.p_occupied, coupled.p_occupied) << threads << " threads, coupled";
    EXPECT_EQ(many.particle_weights, coupled.particle_weights) << threads << " threads, coupled";
  }
}

TEST(LoopyBpTest, OneRayThroughTwoCellsSharesTheBlame) {
  // A NLOS reading on a two-cell ray and a LOS reading through the first
  // cell alone: the second cell must be the occupied one.
  SnrFactor nlos{0, 0.001, 1.0, {}, {}};
  nlos.AddRay(std::vector<std::int64_t>{1, 2});
  SnrFactor los{1, 1.0, 0.001, {}, {}};
  los.AddRay(std::vector<std::int64_t>{1});
  LoopyBpOptions options;
  options.update_positions = false;
  const LoopyBpResult r = RunLoopyBp({1, 1}, {nlos, los}, options);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.Occupancy(1), 0.1);
  EXPECT_GT(r.Occupancy(2), 0.9);
  EXPECT_EQ(r.Occupancy(3), -1.0);
  EXPECT_EQ(r.num_edges, 3);
}

TEST(LoopyBpTest, LongRaysThroughLikelyOccupiedCellsDoNotUnderflow) {
  // 120 cells each believed occupied with 0.999: gamma ~ 1e-360 would be 0
  // as a product of doubles; gamma / u_i(0) must stay exact.
  SnrFactor nlos{0, 0.01, 1.0, {}, {}};
  std::vector<std::int64_t> ray(120);
  std::iota(ray.begin(), ray.end(), 0);
  nlos.AddRay(ray);
  SnrFactor los{1, 1.0, 1e-5, {}, {}};
  los.AddRay(std::vector<std::int64_t>{0});  // strong enough to beat the prior odds of 999
  LoopyBpOptions options;
  options.update_positions = false;
  options.prior_occupied = 0.999;
  // The paper's stop is on the mean residual over all variables: with one
  // cell of 120 moving, R_th 1e-3 stops it half way.
  options.residual_threshold = 1e-9;
  options.max_iterations = 200;
  const LoopyBpResult r = RunLoopyBp({1, 1}, {nlos, los}, options);
  EXPECT_TRUE(r.converged);
  for (const double p : r.p_occupied) EXPECT_TRUE(std::isfinite(p));
  EXPECT_LT(r.Occupancy(0), 0.5);  // the LOS reading clears it
  EXPECT_GT(r.Occupancy(60), 0.99);
}

TEST(LoopyBpTest, AReadingWithMoreThan65535CellsIsHandled) {
  // Edge numbers of a factor fit 16 bits in a city; one reading whose ray
  // crosses 70,000 cells takes the 32-bit path. LOS readings clear every
  // cell but one: the NLOS reading's blame must land there.
  constexpr std::int64_t kCells = 70'000, kBlocked = 12'345;
  std::vector<SnrFactor> factors;
  std::vector<int> k;
  std::vector<std::int64_t> ray(kCells);
  std::iota(ray.begin(), ray.end(), 0);
  factors.push_back({0, 1e-3, 1.0, {}, {}});
  factors.back().AddRay(ray);
  k.push_back(1);
  for (std::int64_t c = 0; c < kCells; ++c) {
    if (c == kBlocked) continue;
    // Certain enough that 69,999 cleared cells together do not explain the
    // NLOS reading (at 1e-3 each they would: 1 - 0.999^69999 ~ 1).
    factors.push_back({static_cast<int>(k.size()), 1.0, 1e-9, {}, {}});
    factors.back().AddRay(std::vector<std::int64_t>{c});
    k.push_back(1);
  }
  LoopyBpOptions options;
  options.update_positions = false;
  // Run to convergence: with damping 0.5 a cleared cell is still at ~2^-t
  // after t iterations, and 69,999 of them share the blame until late.
  options.residual_threshold = 1e-12;
  options.max_iterations = 100;
  const LoopyBpResult r = RunLoopyBp(k, factors, options);
  EXPECT_EQ(r.num_edges, 2 * kCells - 1);
  EXPECT_GT(r.Occupancy(kBlocked), 0.9);
  EXPECT_LT(r.Occupancy(kBlocked - 1), 0.1);
  EXPECT_LT(r.Occupancy(kCells - 1), 0.1);
}

// The correlated prior on a chain of three cells (a tree, so loopy BP is
// exact) against the marginals by enumeration of the 8 maps: one reading on
// each cell alone, LOS on cell 1, none either way on cell 2, NLOS on cell 3.
TEST(LoopyBpTest, TheCorrelatedPriorIsExactOnAChain) {
  const std::vector<std::pair<double, double>> readings = {{1.0, 0.1}, {1.0, 1.0}, {0.3, 1.0}};
  std::vector<SnrFactor> factors;
  for (int c = 0; c < 3; ++c) {
    factors.push_back({c, readings[c].first, readings[c].second, {}, {}});
    factors.back().AddRay(std::vector<std::int64_t>{c + 1});
  }
  for (const double coupling : {0.0, 0.4, 1.5}) {
    LoopyBpOptions options;
    options.update_positions = false;
    options.neighbour_coupling = coupling;
    // (3, 4): cell 4 is not observed; (2, 2) is no pair: both are dropped.
    options.neighbour_pairs = {{1, 2}, {3, 2}, {3, 4}, {2, 2}};
    options.residual_threshold = 1e-13;
    options.max_iterations = 500;
    const LoopyBpResult r = RunLoopyBp({1, 1, 1}, factors, options);
    ASSERT_TRUE(r.converged) << coupling;
    EXPECT_EQ(r.cells, (std::vector<std::int64_t>{1, 2, 3}));
    std::vector<double> marginal(3, 0.0);
    double total = 0.0;
    for (int map = 0; map < 8; ++map) {
      const auto m = [map](int c) { return (map >> c) & 1; };
      double w = std::exp(coupling * ((m(0) == m(1)) + (m(1) == m(2))));
      for (int c = 0; c < 3; ++c) w *= m(c) ? readings[c].second : readings[c].first;
      total += w;
      for (int c = 0; c < 3; ++c) marginal[c] += m(c) * w;
    }
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(r.p_occupied[c], marginal[c] / total, 1e-9)
          << "cell " << c + 1 << ", J " << coupling;
    }
    if (coupling == 0.0) {
      EXPECT_DOUBLE_EQ(r.p_occupied[1], 0.5);  // no evidence, no neighbours
    } else {
      // The cell without a reading leans to its neighbours' side: the LOS
      // cell's evidence (odds 10) outweighs the NLOS one's (3.3).
      EXPECT_LT(r.p_occupied[1], 0.5);
    }
  }
  LoopyBpOptions bad;
  bad.neighbour_coupling = -1.0;
  EXPECT_DEATH(RunLoopyBp({1, 1, 1}, factors, bad), "neighbour_coupling");
}

// On a grid the correlated prior has loops, so loopy BP is no longer exact;
// with a weak coupling and damping it must still converge, and land near the
// exact marginals (enumerated over the 2^9 maps of a 3 x 3 grid).
TEST(LoopyBpTest, TheCorrelatedPriorConvergesNearTheExactMarginalsOnALoopyGrid) {
  constexpr int kSide = 3;
  constexpr int kCells = kSide * kSide;
  // (P(z | m = 0), P(z | m = 1)) per cell: LOS-like, NLOS-like and blank.
  const std::vector<std::pair<double, double>> readings = {{1.0, 0.2}, {1.0, 1.0}, {0.4, 1.0},
                                                           {1.0, 1.0}, {1.0, 0.3}, {1.0, 1.0},
                                                           {0.2, 1.0}, {1.0, 1.0}, {1.0, 0.5}};
  std::vector<SnrFactor> factors;
  for (int c = 0; c < kCells; ++c) {
    factors.push_back({c, readings[c].first, readings[c].second, {}, {}});
    factors.back().AddRay(std::vector<std::int64_t>{c + 1});
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      const int c = y * kSide + x + 1;
      if (x + 1 < kSide) pairs.emplace_back(c, c + 1);
      if (y + 1 < kSide) pairs.emplace_back(c, c + kSide);
    }
  }
  const double coupling = 0.5;
  LoopyBpOptions options;
  options.update_positions = false;
  options.neighbour_coupling = coupling;
  options.neighbour_pairs = pairs;
  options.residual_threshold = 1e-10;
  options.max_iterations = 500;
  const LoopyBpResult r = RunLoopyBp(std::vector<int>(kCells, 1), factors, options);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.cells.size(), static_cast<std::size_t>(kCells));
  std::vector<double> marginal(kCells, 0.0);
  double total = 0.0;
  for (int map = 0; map < (1 << kCells); ++map) {
    const auto m = [map](std::int64_t c) { return (map >> (c - 1)) & 1; };
    int agreeing = 0;
    for (const auto& [a, b] : pairs) agreeing += m(a) == m(b);
    double w = std::exp(coupling * agreeing);
    for (int c = 0; c < kCells; ++c) w *= m(c + 1) ? readings[c].second : readings[c].first;
    total += w;
    for (int c = 0; c < kCells; ++c) marginal[c] += m(c + 1) * w;
  }
  double worst = 0.0;
  for (int c = 0; c < kCells; ++c) {
    const double exact = marginal[c] / total;
    worst = std::max(worst, std::abs(r.p_occupied[c] - exact));
    // Loopy BP over- or under-counts evidence around the loops, but keeps
    // every cell on the side of 0.5 the exact posterior is on.
    EXPECT_EQ(r.p_occupied[c] > 0.5, exact > 0.5) << "cell " << c + 1 << ": " << exact;
  }
  EXPECT_LT(worst, 0.05);
}

TEST(LoopyBpTest, RaysMustMatchTheirCells) {
  SnrFactor f{0, 1.0, 1.0, {1, 2, 3}, {2}};  // the ray ends before the last cell
  EXPECT_DEATH(RunLoopyBp({1}, {f}, LoopyBpOptions{}), "ray ends must ascend");
  f.ray_end = {2, 3};  // two rays for one particle
  EXPECT_DEATH(RunLoopyBp({1}, {f}, LoopyBpOptions{}), "one ray per particle");
  f.ray_end = {3};
  EXPECT_EQ(RunLoopyBp({1}, {f}, LoopyBpOptions{}).cells, (std::vector<std::int64_t>{1, 2, 3}));
}

}  // namespace
}  // namespace fleetmap::occupancy
