#ifndef FLEETMAP_CORE_SLAM_CHANNEL_SLAM_H_
#define FLEETMAP_CORE_SLAM_CHANNEL_SLAM_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_map.h>
#include <absl/random/gaussian_distribution.h>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "core/simulation/measurement_simulator.h"
#include "core/visibility/visibility_recorder.h"

namespace fleetmap {

// Options of the simplified Channel-SLAM (thesis 2.2, position estimation
// only). The thesis gives no values; these are ours (docs/slam.md).
struct ChannelSlamOptions {
  int user_particles = 100;         // N_p,u
  // N_p,TX when a transmitter is first seen. 100 since 2026-12-24 (200
  // before): with regularized resampling (below) a cloud keeps more
  // particles under the grid rule, and 100 keeps the filter within the 20x
  // real-time target (docs/BENCHMARKS.md) at maps as good (docs/slam.md).
  int transmitter_particles = 100;
  // A transmitter first seen is spread along a ray as long as its TOA
  // (Initialize); with this > 0 it gets max(transmitter_particles,
  // ceil(transmitter_particles_per_m * TOA)) particles, at most
  // max_transmitter_particles (which must then be >= transmitter_particles),
  // so a far one is covered as densely as a near one. 0: always
  // transmitter_particles, and the maximum is not used (the default;
  // docs/slam.md, "Initialization").
  double transmitter_particles_per_m = 0.0;
  int max_transmitter_particles = 2000;
  // Motion model (2.18-2.21): each user particle draws its velocity from the
  // IMU speed and heading with these standard deviations, plus position noise.
  double speed_std_mps = 0.05;
  double heading_std_rad = 0.0175;
  double position_std_m = 0.01;  // v_u per step
  // Static transmitters (2.17): noise per step on position and clock offset.
  double transmitter_std_m = 0.005;
  double clock_std_m = 0.005;
  // Likelihood (2.22): the measurement noise assumed by the filter.
  double toa_std_m = 0.1;
  double aoa_std_rad = 0.035;
  // Resampling when N_eff (2.8) falls below this fraction of the particles.
  double resample_fraction = 0.5;
  // Grid resampling (2.2.3), "only a certain number of particles are allowed
  // to exist in a specified area": when a transmitter's particles are
  // resampled, their new number is particles_per_cell times the number of
  // cells of this side (x, y, clock offset) the resampled cloud occupies,
  // between min_transmitter_particles and the current number, so it falls as
  // the estimate converges. Resampled particles are jittered by
  // roughening_m (position and clock offset) so that copies do not stay
  // identical.
  double grid_cell_m = 0.2;
  int particles_per_cell = 4;
  int min_transmitter_particles = 30;
  double roughening_m = 0.02;
  // Regularized resampling (Arulampalam et al. 2002, thesis ref. [25], the
  // regularized particle filter; ours, docs/slam.md, "Regularized
  // resampling"): with this > 0, every resampled copy also moves by
  // regularization * h_opt * L * e, where L L^T is the weighted covariance of
  // the cloud in (x, y, clock offset) before resampling, e a standard normal
  // draw and h_opt = (4 / (N (d + 2)))^(1 / (d + 4)) the optimal bandwidth
  // of a Gaussian kernel (d = 3, N the particles before resampling); the
  // grid rule then counts the cells of the moved copies. Without it a cloud
  // spread along its first ray, where the range is not yet observable, loses
  // the ray's far part to resampling alone within a second and can settle on
  // a wrong range with a small spread (seed 1, track 2 of the room: vTx3
  // 5.3 m off, std 0.04 m). 0: off (the default until 2026-12-24, with
  // 200 transmitter particles; docs/evaluation.md, "Regularized resampling
  // by default").
  double regularization = 0.5;
  // Hexagon sides of the visibility maps filled in the same run (4.1).
  std::vector<double> hex_sides_m = {2.0, 1.0, 0.5};
  // Count a transmitter as not seen in the hexagons entered before its first
  // detection (VisibilityRecorder; docs/method.md, "Counting visibility").
  // On by default since 2026-12-24 (late; docs/evaluation.md, "Counting
  // before the first sighting by default"): the merger's rule, chosen again
  // on maps counted so, merges no pair wrongly on the seeds it was chosen on
  // and places none wrong on the others. Off counts only the transmitters
  // known at the time (the thesis' words read literally; the default until
  // then).
  bool count_before_first_sighting = true;
  // Keep every transmitter particle's clock offset >= 0, the range that
  // initialization assumes (2.2.3: a direct path or a reflection adds no
  // delay, a scatterer adds some, so a transmitter never lies beyond its
  // TOA): a move of the static model (2.17), the roughening or the
  // regularization kernel that would take it below 0 is reflected at 0
  // (|c tau_0|), which keeps a random walk's density on the half line without
  // piling particles up at 0. Off by default: the moves may leave the range,
  // as until 2026-12-24 (docs/slam.md, "Clock offsets below 0").
  bool nonnegative_clock_offset = false;
  std::uint64_t seed = 1;

  // Errors name the field after prefix: "ChannelSlamOptions.FIELD: value
  // ...", or as a config names the block (the agent's "slam.").
  Status Validate(std::string_view prefix = "ChannelSlamOptions.") const;
};

// The position-estimation stage of Channel-SLAM as a Rao-Blackwellized
// particle filter (thesis 2.2.2): a user particle filter over position and
// velocity (2.11), and inside every user particle one particle filter per
// transmitter over position and clock offset (2.12). It sees measurements
// only (MeasurementEpoch); its frame has the first position at the origin
// and the IMU's heading reference.
//
// Per epoch: every user particle moves with a velocity drawn from the IMU
// (2.18-2.21); every transmitter particle moves by the static model's noise
// (2.17) and is weighted by the TOA and AOA likelihood (2.27-2.29); the user
// particle's weight is multiplied by each transmitter's summed weighted
// likelihood (2.30); weights are normalized and resampled when N_eff is low
// (2.8). A signal component seen for the first time starts a transmitter
// spread along its measured AOA from the particle out to the measured TOA
// (the TOA fixes distance plus clock offset, not the distance, 2.2.3), with
// clock offset TOA minus distance. Each user particle counts visibility with
// the rule of 3.1 in a map per hexagon size.
class ChannelSlam {
 public:
  explicit ChannelSlam(const ChannelSlamOptions& options);

  void Process(const MeasurementEpoch& epoch);

  // Weighted mean of the user particles' positions, filter frame.
  Eigen::Vector2d MeanPosition() const;
  std::size_t num_epochs() const { return num_epochs_; }

  // Map merging (end of 2.2.3) for each hexagon size: every transmitter's
  // particles of all user particles, weighted by the user particles' weights,
  // merged and thinned on a grid of particle_grid_m (the cloud, its mean and
  // covariance, the weighted clock offset); visibility counters merged with
  // the same weights (3.9, 3.10). Transmitter ids are the component track
  // ids. Filter frame.
  std::vector<HybridMap> Maps(const std::string& agent_id, double particle_grid_m) const;

 private:
  struct TxParticle {
    double x, y, clock, weight;
  };
  struct TransmitterFilter {
    TransmitterId id = 0;
    std::vector<TxParticle> particles;
  };
  struct UserParticle {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    double log_weight = 0.0;
    std::vector<TransmitterFilter> transmitters;
    std::vector<VisibilityRecorder> recorders;  // one per hex size
  };

  void Initialize(UserParticle& user, const SignalComponent& c);
  // Updates the transmitter filter and returns the log of its summed
  // weighted likelihood (2.30).
  double Update(const UserParticle& user, TransmitterFilter& tx, const SignalComponent& c);
  // Grid resampling (2.2.3): particles_per_cell times the (x, y, clock
  // offset) cells of grid_cell_m that the count particles particle_at(k)
  // occupy, between min_transmitter_particles and count.
  template <typename ParticleAt>
  std::size_t GridResampledSize(std::size_t count, ParticleAt particle_at) const;
  void ResampleTransmitter(TransmitterFilter& tx);
  void ResampleTransmitterRegularized(TransmitterFilter& tx);
  // A moved clock offset, reflected at 0 with nonnegative_clock_offset.
  double ClockInRange(double clock) const {
    return options_.nonnegative_clock_offset ? std::abs(clock) : clock;
  }
  void ResampleUsers(const std::vector<double>& weights);

  ChannelSlamOptions options_;
  std::mt19937_64 rng_;
  // Abseil's ziggurat Gaussian: std::normal_distribution (the polar method,
  // with a log, a square root and rejections per pair) took 40 % of the
  // filter's time; a run is 1.2-1.3x faster with this one (docs/BENCHMARKS.md,
  // 2026-12-16). A seed reproduces a run in any process built against the
  // same Abseil release (Debian 12: 20220623); Abseil does not promise the
  // same draws across releases, as std's distributions differ across
  // standard libraries. Not absl::InsecureBitGen: seeded from a seed
  // sequence it mixes in a per-process salt, so two processes with the same
  // seed would build different maps.
  absl::gaussian_distribution<double> unit_{0.0, 1.0};
  std::vector<UserParticle> users_;
  std::size_t num_epochs_ = 0;
  double last_time_s_ = 0.0;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SLAM_CHANNEL_SLAM_H_
