#include "transport/convert.h"

#include <span>
#include <type_traits>

#include <fmt/format.h>

#include "core/io/map_file.h"

namespace fleetmap::dds {
namespace {

template <typename Seq, typename T, typename A>
void PointAt(Seq& seq, std::vector<T, A>& storage) {
  seq._maximum = static_cast<std::uint32_t>(storage.size());
  seq._length = static_cast<std::uint32_t>(storage.size());
  seq._buffer = storage.empty() ? nullptr : storage.data();
  seq._release = false;
}

template <typename Seq>
std::span<const std::remove_pointer_t<decltype(Seq::_buffer)>> View(const Seq& seq) {
  if (seq._length == 0 || seq._buffer == nullptr) return {};
  return {seq._buffer, seq._length};
}

}  // namespace

IdlHybridMap::IdlHybridMap(const HybridMap& core) : frame_id_(core.frame_id) {
  const proto::HybridMap map = ToProtoWithoutCells(core);
  transmitters_.resize(map.transmitters_size());
  particles_.resize(map.transmitters_size());
  for (int i = 0; i < map.transmitters_size(); ++i) {
    const proto::Transmitter& t = map.transmitters(i);
    fleetmap_dds_Transmitter& out = transmitters_[i];
    out.id = t.id();
    out.kind = static_cast<std::uint32_t>(t.kind());
    out.x = t.position().x();
    out.y = t.position().y();
    out.cov_xx = t.covariance().xx();
    out.cov_xy = t.covariance().xy();
    out.cov_yy = t.covariance().yy();
    out.has_clock_offset = t.has_clock_offset_m();
    out.clock_offset_m = t.clock_offset_m();
    TransmitterStorage& p = particles_[i];
    for (const proto::Particle& particle : t.particles()) {
      p.x.push_back(particle.x());
      p.y.push_back(particle.y());
      p.w.push_back(particle.weight());
    }
    PointAt(out.particle_x, p.x);
    PointAt(out.particle_y, p.y);
    PointAt(out.particle_weight, p.w);
  }
  // The cells in ToProto's order, so that a received map is in the same
  // canonical form as one read from a file.
  const std::vector<const VisibilityMap::Cell*> cells = CanonicalCells(core.visibility);
  q_.reserve(cells.size());
  r_.reserve(cells.size());
  num_counters_.reserve(cells.size());
  std::size_t total = 0;
  for (const VisibilityMap::Cell* cell : cells) total += cell->counters.size();
  ids_.reserve(total);
  seen_.reserve(total);
  not_seen_.reserve(total);
  for (const VisibilityMap::Cell* cell : cells) {
    q_.push_back(cell->cell.q);
    r_.push_back(cell->cell.r);
    num_counters_.push_back(static_cast<std::uint32_t>(cell->counters.size()));
    for (const TxCounters& t : cell->counters) {
      ids_.push_back(t.id);
      seen_.push_back(static_cast<float>(t.seen));
      not_seen_.push_back(static_cast<float>(t.not_seen));
    }
  }
  sample_.frame_id = frame_id_.data();
  sample_.revision = map.revision();
  sample_.creation_time_unix_ns = map.creation_time_unix_ns();
  PointAt(sample_.transmitters, transmitters_);
  sample_.visibility.hex_side_m = core.visibility.hex_side_m();
  PointAt(sample_.visibility.q, q_);
  PointAt(sample_.visibility.r, r_);
  PointAt(sample_.visibility.num_counters, num_counters_);
  PointAt(sample_.visibility.transmitter_id, ids_);
  PointAt(sample_.visibility.seen, seen_);
  PointAt(sample_.visibility.not_seen, not_seen_);
}

IdlAgentMap::IdlAgentMap(const HybridMap& map)
    : agent_id_(map.agent_id), map_(std::make_unique<IdlHybridMap>(map)) {
  sample_.agent_id = agent_id_.data();
  sample_.hybrid_map = map_->sample();
}

Result<HybridMap> FromIdl(const fleetmap_dds_HybridMap& sample, const std::string& agent_id) {
  proto::HybridMap out;
  out.set_agent_id(agent_id);
  out.set_frame_id(IdlString(sample.frame_id));
  out.set_revision(sample.revision);
  out.set_creation_time_unix_ns(sample.creation_time_unix_ns);
  const auto transmitters = View(sample.transmitters);
  for (std::size_t i = 0; i < transmitters.size(); ++i) {
    const fleetmap_dds_Transmitter& t = transmitters[i];
    const auto px = View(t.particle_x), py = View(t.particle_y), pw = View(t.particle_weight);
    if (px.size() != py.size() || px.size() != pw.size()) {
      return std::unexpected(
          fmt::format("transmitters[{}].particle_x/y/weight: lengths {}, {} and {} differ", i,
                      px.size(), py.size(), pw.size()));
    }
    proto::Transmitter& o = *out.add_transmitters();
    o.set_id(t.id);
    o.set_kind(static_cast<proto::TransmitterKind>(t.kind));
    o.mutable_position()->set_x(t.x);
    o.mutable_position()->set_y(t.y);
    o.mutable_covariance()->set_xx(t.cov_xx);
    o.mutable_covariance()->set_xy(t.cov_xy);
    o.mutable_covariance()->set_yy(t.cov_yy);
    if (t.has_clock_offset) o.set_clock_offset_m(t.clock_offset_m);
    for (std::size_t k = 0; k < px.size(); ++k) {
      proto::Particle& p = *o.add_particles();
      p.set_x(px[k]);
      p.set_y(py[k]);
      p.set_weight(pw[k]);
    }
  }
  const fleetmap_dds_VisibilityMap& vis = sample.visibility;
  const auto q = View(vis.q), r = View(vis.r);
  const auto n = View(vis.num_counters);
  const auto ids = View(vis.transmitter_id);
  const auto seen = View(vis.seen), not_seen = View(vis.not_seen);
  if (r.size() != q.size() || n.size() != q.size()) {
    return std::unexpected(fmt::format("visibility.q/r/num_counters: lengths {}, {} and {} differ",
                                       q.size(), r.size(), n.size()));
  }
  std::size_t total = 0;
  for (const std::uint32_t c : n) total += c;
  if (ids.size() != total || seen.size() != total || not_seen.size() != total) {
    return std::unexpected(fmt::format(
        "visibility.transmitter_id/seen/not_seen: lengths {}, {} and {}, but num_counters sums "
        "to {}",
        ids.size(), seen.size(), not_seen.size(), total));
  }
  out.mutable_visibility()->set_hex_side_m(vis.hex_side_m);
  Result<HybridMap> map = FromProto(out);
  if (!map) return map;
  std::vector<std::size_t> first(q.size() + 1, 0);  // first counter of each cell
  for (std::size_t i = 0; i < q.size(); ++i) first[i + 1] = first[i] + n[i];
  Status added = AddCellRecords(
      q.size(),
      [&](std::size_t i) {
        return CellRecordOf<float>{q[i], r[i], ids.subspan(first[i], n[i]),
                                   seen.subspan(first[i], n[i]), not_seen.subspan(first[i], n[i])};
      },
      *map);
  if (!added) return std::unexpected(added.error());
  return map;
}

IdlOccupancyMap::IdlOccupancyMap(const occupancy::SparseOccupancyMap& map)
    : agent_id_(map.agent_id), frame_id_(map.frame_id), log_odds_(map.log_odds) {
  for (const occupancy::VoxelKey& k : map.keys) {
    ix_.push_back(k.ix);
    iy_.push_back(k.iy);
    iz_.push_back(k.iz);
  }
  sample_.agent_id = agent_id_.data();
  sample_.frame_id = frame_id_.data();
  sample_.revision = map.revision;
  sample_.resolution_m = map.resolution_m;
  sample_.prior_log_odds = map.prior_log_odds;
  PointAt(sample_.ix, ix_);
  PointAt(sample_.iy, iy_);
  PointAt(sample_.iz, iz_);
  PointAt(sample_.log_odds, log_odds_);
}

namespace {

std::vector<std::pair<std::string, std::uint64_t>> IdsAndRevisions(
    std::span<const occupancy::SparseOccupancyMap> agents) {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const occupancy::SparseOccupancyMap& a : agents) out.emplace_back(a.agent_id, a.revision);
  return out;
}

}  // namespace

IdlMergedOccupancy::IdlMergedOccupancy(const occupancy::SparseOccupancyMap& fused,
                                       std::span<const occupancy::SparseOccupancyMap> agents)
    : IdlMergedOccupancy(fused, IdsAndRevisions(agents)) {}

IdlMergedOccupancy::IdlMergedOccupancy(
    const occupancy::SparseOccupancyMap& fused,
    std::span<const std::pair<std::string, std::uint64_t>> agents)
    : map_(std::make_unique<IdlOccupancyMap>(fused)) {
  for (const auto& [id, revision] : agents) {
    agent_ids_.push_back(id);
    revisions_.push_back(revision);
  }
  for (std::string& id : agent_ids_) agent_id_ptrs_.push_back(id.data());
  sample_.merger_id = const_cast<char*>(map_->sample().agent_id);
  PointAt(sample_.agent_ids, agent_id_ptrs_);
  PointAt(sample_.agent_revisions, revisions_);
  sample_.occupancy = map_->sample();
}

Result<occupancy::SparseOccupancyMap> FromIdl(const fleetmap_dds_OccupancyMap& sample) {
  occupancy::SparseOccupancyMap map;
  map.agent_id = IdlString(sample.agent_id);
  map.frame_id = IdlString(sample.frame_id);
  map.revision = sample.revision;
  map.resolution_m = sample.resolution_m;
  map.prior_log_odds = sample.prior_log_odds;
  const auto ix = View(sample.ix), iy = View(sample.iy), iz = View(sample.iz);
  const auto l = View(sample.log_odds);
  if (ix.size() != iy.size() || ix.size() != iz.size() || ix.size() != l.size()) {
    return Error(fmt::format(
        "occupancy map of {} revision {}: ix/iy/iz/log_odds: lengths {}, {}, {} and {} differ",
        map.agent_id, map.revision, ix.size(), iy.size(), iz.size(), l.size()));
  }
  for (std::size_t i = 0; i < ix.size(); ++i) {
    map.keys.push_back({ix[i], iy[i], iz[i]});
    map.log_odds.push_back(l[i]);
  }
  if (Status s = map.Validate(); !s) return Error(s.error());
  return map;
}

IdlGnssReadings::IdlGnssReadings(const occupancy::GnssReadingsBatch& batch)
    : agent_id_(batch.agent_id), frame_id_(batch.frame_id) {
  for (const occupancy::GnssReadingsBatch::Fix& f : batch.fixes) {
    fixes_.push_back({f.position.x(), f.position.y(), f.position.z(), f.covariance(0, 0),
                      f.covariance(0, 1), f.covariance(1, 1)});
  }
  for (const occupancy::GnssReadingsBatch::Reading& r : batch.readings) {
    readings_.push_back({r.fix, r.elevation_deg, r.azimuth_deg, r.f_los, r.f_nlos});
  }
  sample_.agent_id = agent_id_.data();
  sample_.frame_id = frame_id_.data();
  sample_.revision = batch.revision;
  PointAt(sample_.fixes, fixes_);
  PointAt(sample_.readings, readings_);
}

Result<occupancy::GnssReadingsBatch> FromIdl(const fleetmap_dds_GnssReadings& sample) {
  occupancy::GnssReadingsBatch batch;
  batch.agent_id = IdlString(sample.agent_id);
  batch.frame_id = IdlString(sample.frame_id);
  batch.revision = sample.revision;
  for (const fleetmap_dds_GnssFix& f : View(sample.fixes)) {
    occupancy::GnssReadingsBatch::Fix fix;
    fix.position = Eigen::Vector3d(f.x, f.y, f.z);
    fix.covariance << f.cov_xx, f.cov_xy, f.cov_xy, f.cov_yy;
    batch.fixes.push_back(fix);
  }
  for (const fleetmap_dds_GnssReading& r : View(sample.readings)) {
    batch.readings.push_back({r.fix, r.elevation_deg, r.azimuth_deg, r.f_los, r.f_nlos});
  }
  if (Status s = batch.Validate(); !s) return Error(s.error());
  return batch;
}

}  // namespace fleetmap::dds
