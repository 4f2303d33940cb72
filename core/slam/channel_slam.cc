#include "core/slam/channel_slam.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "core/matching/map_combiner.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {
namespace {

std::string Violation(std::string_view prefix, const std::string& field, double value,
                      const char* rule) {
  std::ostringstream out;
  out << prefix << field << ": value " << value << " " << rule;
  return out.str();
}

// Normalized weights from log weights; returns N_eff (2.8).
double Normalize(const std::vector<double>& log_weights, std::vector<double>& weights) {
  const double top = *std::max_element(log_weights.begin(), log_weights.end());
  weights.resize(log_weights.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < log_weights.size(); ++i) {
    weights[i] = std::exp(log_weights[i] - top);
    sum += weights[i];
  }
  double sum_sq = 0.0;
  for (double& w : weights) {
    w /= sum;
    sum_sq += w * w;
  }
  return 1.0 / sum_sq;
}

// Systematic resampling: indices of n draws from weights (summing to 1).
std::vector<std::size_t> Systematic(const std::vector<double>& weights, std::size_t n,
                                    double offset01) {
  std::vector<std::size_t> picks;
  picks.reserve(n);
  double cumulative = weights[0];
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = (static_cast<double>(k) + offset01) / static_cast<double>(n);
    while (u > cumulative && i + 1 < weights.size()) cumulative += weights[++i];
    picks.push_back(i);
  }
  return picks;
}

}  // namespace

Status ChannelSlamOptions::Validate(std::string_view prefix) const {
  if (user_particles < 1)
    return Error(Violation(prefix, "user_particles", user_particles, "must be >= 1"));
  if (transmitter_particles < 1) {
    return Error(Violation(prefix, "transmitter_particles", transmitter_particles, "must be >= 1"));
  }
  if (min_transmitter_particles < 1 || min_transmitter_particles > transmitter_particles) {
    return Error(Violation(prefix, "min_transmitter_particles", min_transmitter_particles,
                           "must be in [1, transmitter_particles]"));
  }
  if (!std::isfinite(transmitter_particles_per_m) || transmitter_particles_per_m < 0.0) {
    return Error(Violation(prefix, "transmitter_particles_per_m", transmitter_particles_per_m,
                           "must be finite and >= 0"));
  }
  // The maximum bounds the count by the ray only; without it,
  // transmitter_particles alone counts, however large.
  if (transmitter_particles_per_m > 0.0 && max_transmitter_particles < transmitter_particles) {
    return Error(Violation(prefix, "max_transmitter_particles", max_transmitter_particles,
                           "must be >= transmitter_particles when transmitter_particles_per_m "
                           "is set"));
  }
  for (const auto& [name, v] : {std::pair{"speed_std_mps", speed_std_mps},
                                {"heading_std_rad", heading_std_rad},
                                {"position_std_m", position_std_m},
                                {"transmitter_std_m", transmitter_std_m},
                                {"clock_std_m", clock_std_m},
                                {"roughening_m", roughening_m}}) {
    if (!std::isfinite(v) || v < 0.0)
      return Error(Violation(prefix, name, v, "must be finite and >= 0"));
  }
  for (const auto& [name, v] : {std::pair{"toa_std_m", toa_std_m},
                                {"aoa_std_rad", aoa_std_rad},
                                {"grid_cell_m", grid_cell_m}}) {
    if (!std::isfinite(v) || v <= 0.0)
      return Error(Violation(prefix, name, v, "must be finite and > 0"));
  }
  if (!std::isfinite(regularization) || regularization < 0.0) {
    return Error(
        Violation(prefix, "regularization", regularization, "must be finite and >= 0 (0: off)"));
  }
  if (particles_per_cell < 1) {
    return Error(Violation(prefix, "particles_per_cell", particles_per_cell, "must be >= 1"));
  }
  if (!(resample_fraction > 0.0 && resample_fraction <= 1.0)) {
    return Error(Violation(prefix, "resample_fraction", resample_fraction, "is outside (0, 1]"));
  }
  if (hex_sides_m.empty()) return Error(std::string(prefix) + "hex_sides_m: empty, need one size");
  for (std::size_t i = 0; i < hex_sides_m.size(); ++i) {
    if (!std::isfinite(hex_sides_m[i]) || hex_sides_m[i] <= 0.0) {
      return Error(Violation(prefix, "hex_sides_m[" + std::to_string(i) + "]", hex_sides_m[i],
                             "must be finite and > 0"));
    }
  }
  return {};
}

ChannelSlam::ChannelSlam(const ChannelSlamOptions& options)
    : options_(options), rng_(options.seed) {
  FLEETMAP_CHECK(options.Validate().has_value(), options.Validate().error());
  users_.resize(options.user_particles);
  for (UserParticle& u : users_) {
    for (const double side : options.hex_sides_m) {
      u.recorders.emplace_back(side, options.count_before_first_sighting);
    }
  }
}

void ChannelSlam::Initialize(UserParticle& user, const SignalComponent& c) {
  // Distance plus clock offset is the TOA; the clock offset is >= 0 (a
  // reflection or a direct path adds none, a scatterer adds some, 2.2.3), so
  // the transmitter lies between the user and the TOA distance along the AOA.
  TransmitterFilter tx;
  tx.id = c.track_id;
  const double heading = std::atan2(user.velocity.y(), user.velocity.x());
  const double reach = std::max(c.toa_m, 0.0);
  int n = options_.transmitter_particles;
  if (options_.transmitter_particles_per_m > 0.0) {
    // Compared as doubles: a huge TOA must not overflow the int.
    const double wanted = std::ceil(options_.transmitter_particles_per_m * reach);
    n = static_cast<int>(std::clamp(wanted, static_cast<double>(n),
                                    static_cast<double>(options_.max_transmitter_particles)));
  }
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  tx.particles.reserve(n);
  for (int l = 0; l < n; ++l) {
    const double r = reach * (static_cast<double>(l) + u01(rng_)) / n;  // stratified
    const double bearing = c.aoa_rad + heading + options_.aoa_std_rad * unit_(rng_);
    tx.particles.push_back({user.position.x() + r * std::cos(bearing),
                            user.position.y() + r * std::sin(bearing), c.toa_m - r, 1.0 / n});
  }
  user.transmitters.push_back(std::move(tx));
}

double ChannelSlam::Update(const UserParticle& user, TransmitterFilter& tx,
                           const SignalComponent& c) {
  const double heading = std::atan2(user.velocity.y(), user.velocity.x());
  const double inv_var_d = 1.0 / (options_.toa_std_m * options_.toa_std_m);
  const double inv_var_a = 1.0 / (options_.aoa_std_rad * options_.aoa_std_rad);
  std::vector<double> log_w(tx.particles.size());
  for (std::size_t l = 0; l < tx.particles.size(); ++l) {
    TxParticle& p = tx.particles[l];
    p.x += options_.transmitter_std_m * unit_(rng_);  // 2.17
    p.y += options_.transmitter_std_m * unit_(rng_);
    p.clock = ClockInRange(p.clock + options_.clock_std_m * unit_(rng_));
    const double dx = p.x - user.position.x();
    const double dy = p.y - user.position.y();
    const double toa = std::sqrt(dx * dx + dy * dy) + p.clock;  // 2.28
    const double aoa = std::atan2(dy, dx) - heading;            // 2.29
    const double e_d = c.toa_m - toa;
    const double e_a = NormalizeAngle(c.aoa_rad - aoa);
    // 2.27 with the likelihood of 2.22 (constant factors cancel in 2.30).
    log_w[l] = std::log(p.weight) - 0.5 * (e_d * e_d * inv_var_d + e_a * e_a * inv_var_a);
  }
  const double top = *std::max_element(log_w.begin(), log_w.end());
  double sum = 0.0;
  for (const double v : log_w) sum += std::exp(v - top);
  const double log_likelihood = top + std::log(sum);  // log sum_l w_{k-1} p(z | x_l), for 2.30
  double sum_sq = 0.0;
  for (std::size_t l = 0; l < tx.particles.size(); ++l) {
    tx.particles[l].weight = std::exp(log_w[l] - log_likelihood);
    sum_sq += tx.particles[l].weight * tx.particles[l].weight;
  }
  if (1.0 / sum_sq < options_.resample_fraction * static_cast<double>(tx.particles.size())) {
    ResampleTransmitter(tx);
  }
  return log_likelihood;
}

template <typename ParticleAt>
std::size_t ChannelSlam::GridResampledSize(std::size_t count, ParticleAt particle_at) const {
  const double g = options_.grid_cell_m;
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> cells;
  for (std::size_t k = 0; k < count; ++k) {
    const TxParticle& p = particle_at(k);
    cells.emplace(static_cast<std::int64_t>(std::floor(p.x / g)),
                  static_cast<std::int64_t>(std::floor(p.y / g)),
                  static_cast<std::int64_t>(std::floor(p.clock / g)));
  }
  return std::clamp<std::size_t>(
      cells.size() * static_cast<std::size_t>(options_.particles_per_cell),
      static_cast<std::size_t>(options_.min_transmitter_particles), count);
}

void ChannelSlam::ResampleTransmitter(TransmitterFilter& tx) {
  if (options_.regularization > 0.0) {
    ResampleTransmitterRegularized(tx);
    return;
  }
  std::vector<double> weights;
  for (const TxParticle& p : tx.particles) weights.push_back(p.weight);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto picks = Systematic(weights, tx.particles.size(), u01(rng_));
  // Grid resampling (2.2.3): as many particles as the occupied cells allow.
  const std::size_t n = GridResampledSize(
      picks.size(), [&](std::size_t k) -> const TxParticle& { return tx.particles[picks[k]]; });
  const auto keep = Systematic(weights, n, u01(rng_));
  std::vector<TxParticle> next;
  next.reserve(n);
  const double jitter = options_.roughening_m;
  for (const std::size_t i : keep) {
    const TxParticle& p = tx.particles[i];
    next.push_back({p.x + jitter * unit_(rng_), p.y + jitter * unit_(rng_),
                    ClockInRange(p.clock + jitter * unit_(rng_)), 1.0 / static_cast<double>(n)});
  }
  tx.particles = std::move(next);
}

void ChannelSlam::ResampleTransmitterRegularized(TransmitterFilter& tx) {
  const std::size_t m = tx.particles.size();
  std::vector<double> weights;
  weights.reserve(m);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const TxParticle& p : tx.particles) {
    weights.push_back(p.weight);
    mean += p.weight * Eigen::Vector3d(p.x, p.y, p.clock);
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const TxParticle& p : tx.particles) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.clock) - mean;
    cov += p.weight * d * d.transpose();
  }
  // L with L L^T = cov, from the eigen decomposition: a collapsed cloud's
  // covariance is singular, where a Cholesky factorization fails.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
  const Eigen::Matrix3d root =
      eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  constexpr double kDimensions = 3.0;
  const double h =
      options_.regularization *
      std::pow(4.0 / (static_cast<double>(m) * (kDimensions + 2.0)), 1.0 / (kDimensions + 4.0));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double jitter = options_.roughening_m;
  std::vector<TxParticle> moved;
  moved.reserve(m);
  for (const std::size_t i : Systematic(weights, m, u01(rng_))) {
    const TxParticle& p = tx.particles[i];
    const Eigen::Vector3d e(unit_(rng_), unit_(rng_), unit_(rng_));
    const Eigen::Vector3d kernel = h * root * e;
    moved.push_back({p.x + kernel.x() + jitter * unit_(rng_),
                     p.y + kernel.y() + jitter * unit_(rng_),
                     ClockInRange(p.clock + kernel.z() + jitter * unit_(rng_)), 0.0});
  }
  // Grid resampling (2.2.3) on the moved copies, thinned evenly: they are
  // in the order of their parents, so every (m / n)-th keeps the cloud's
  // shape.
  const std::size_t n =
      GridResampledSize(m, [&](std::size_t k) -> const TxParticle& { return moved[k]; });
  const double offset = u01(rng_);
  tx.particles.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>((static_cast<double>(k) + offset) *
                                            static_cast<double>(m) / static_cast<double>(n));
    tx.particles.push_back(moved[std::min(i, m - 1)]);
    tx.particles.back().weight = 1.0 / static_cast<double>(n);
  }
}

void ChannelSlam::ResampleUsers(const std::vector<double>& weights) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto picks = Systematic(weights, users_.size(), u01(rng_));
  std::vector<UserParticle> next;
  next.reserve(users_.size());
  for (const std::size_t i : picks) {
    next.push_back(users_[i]);
    next.back().log_weight = 0.0;
  }
  users_ = std::move(next);
}

void ChannelSlam::Process(const MeasurementEpoch& epoch) {
  const double dt = num_epochs_ == 0 ? 0.0 : epoch.time_s - last_time_s_;
  FLEETMAP_CHECK(dt >= 0.0, "epochs must come in time order");
  for (UserParticle& u : users_) {
    // 2.18-2.21: velocity from the IMU (each particle its own draw), then move.
    const double speed = epoch.imu_speed_mps + options_.speed_std_mps * unit_(rng_);
    const double heading = epoch.imu_heading_rad + options_.heading_std_rad * unit_(rng_);
    u.velocity = speed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    if (num_epochs_ > 0) {
      u.position +=
          u.velocity * dt + options_.position_std_m * Eigen::Vector2d(unit_(rng_), unit_(rng_));
    }
    for (const SignalComponent& c : epoch.components) {
      auto it = std::find_if(u.transmitters.begin(), u.transmitters.end(),
                             [&](const TransmitterFilter& t) { return t.id == c.track_id; });
      if (it == u.transmitters.end()) {
        Initialize(u, c);
      } else {
        u.log_weight += Update(u, *it, c);  // 2.30
      }
    }
  }
  std::vector<double> log_weights, weights;
  for (const UserParticle& u : users_) log_weights.push_back(u.log_weight);
  const double n_eff = Normalize(log_weights, weights);
  for (std::size_t i = 0; i < users_.size(); ++i) users_[i].log_weight = std::log(weights[i]);
  if (n_eff < options_.resample_fraction * static_cast<double>(users_.size())) {
    ResampleUsers(weights);
  }

  // Visibility counting (3.1) at every particle's position.
  std::vector<TransmitterId> seen;
  for (const SignalComponent& c : epoch.components) seen.push_back(c.track_id);
  for (UserParticle& u : users_) {
    std::vector<TransmitterId> known;
    for (const TransmitterFilter& t : u.transmitters) known.push_back(t.id);
    for (VisibilityRecorder& r : u.recorders) r.Observe(u.position, known, seen);
  }
  last_time_s_ = epoch.time_s;
  ++num_epochs_;
}

Eigen::Vector2d ChannelSlam::MeanPosition() const {
  std::vector<double> log_weights, weights;
  for (const UserParticle& u : users_) log_weights.push_back(u.log_weight);
  Normalize(log_weights, weights);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < users_.size(); ++i) mean += weights[i] * users_[i].position;
  return mean;
}

std::vector<HybridMap> ChannelSlam::Maps(const std::string& agent_id,
                                         double particle_grid_m) const {
  std::vector<double> log_weights, weights;
  for (const UserParticle& u : users_) log_weights.push_back(u.log_weight);
  Normalize(log_weights, weights);

  // Map merging of the transmitter clouds (end of 2.2.3).
  std::set<TransmitterId> ids;
  for (const UserParticle& u : users_) {
    for (const TransmitterFilter& t : u.transmitters) ids.insert(t.id);
  }
  std::vector<Transmitter> transmitters;
  for (const TransmitterId id : ids) {
    std::vector<Particle> cloud;
    double clock = 0.0, total = 0.0;
    for (std::size_t i = 0; i < users_.size(); ++i) {
      for (const TransmitterFilter& t : users_[i].transmitters) {
        if (t.id != id) continue;
        for (const TxParticle& p : t.particles) {
          const double w = weights[i] * p.weight;
          cloud.push_back({{p.x, p.y}, w});
          clock += w * p.clock;
          total += w;
        }
      }
    }
    Transmitter tx;
    tx.id = id;
    tx.particles = ThinParticles(cloud, particle_grid_m);
    if (tx.particles.empty() || !(total > 0.0)) continue;
    SummarizeCloud(tx);
    tx.clock_offset_m = clock / total;
    transmitters.push_back(std::move(tx));
  }

  std::vector<HybridMap> maps;
  for (std::size_t h = 0; h < options_.hex_sides_m.size(); ++h) {
    std::vector<std::pair<const VisibilityMap*, double>> particle_maps;
    for (std::size_t i = 0; i < users_.size(); ++i) {
      particle_maps.emplace_back(&users_[i].recorders[h].map(), weights[i]);
    }
    HybridMap map;
    map.frame_id = agent_id + "/slam";
    map.agent_id = agent_id;
    map.transmitters = transmitters;
    map.visibility = MergeParticleMaps(particle_maps);
    maps.push_back(std::move(map));
  }
  return maps;
}

}  // namespace fleetmap
