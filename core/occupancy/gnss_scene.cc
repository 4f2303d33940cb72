#include "core/occupancy/gnss_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <fmt/format.h>

#include "core/io/text_proto.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/scenario/exact_predicates.h"
#include "core/scenario/proto_geometry.h"
#include "idl/gnss_scene.pb.h"

namespace fleetmap::occupancy {
namespace {

Status Positive(double v, const std::string& field) {
  if (!(std::isfinite(v) && v > 0.0)) return Error(fmt::format("{}: {} must be > 0", field, v));
  return {};
}

Status NonNegative(double v, const std::string& field) {
  if (!(std::isfinite(v) && v >= 0.0)) return Error(fmt::format("{}: {} must be >= 0", field, v));
  return {};
}

// "yyyy-mm-ddThh:mm:ssZ" as seconds since 1970 UTC.
Result<double> ParseUtc(const std::string& text, const std::string& field) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2dZ%c", &y, &mo, &d, &h, &mi, &s, &tail) !=
          6 ||
      h > 23 || mi > 59 || s > 59) {
    return Error(fmt::format("{}: \"{}\" is not a UTC time yyyy-mm-ddThh:mm:ssZ", field, text));
  }
  const std::chrono::year_month_day date{std::chrono::year(y),
                                         std::chrono::month(static_cast<unsigned>(mo)),
                                         std::chrono::day(static_cast<unsigned>(d))};
  if (!date.ok()) return Error(fmt::format("{}: \"{}\" is not a valid date", field, text));
  const auto days = std::chrono::sys_days(date).time_since_epoch().count();
  return static_cast<double>(days) * 86400.0 + h * 3600.0 + mi * 60.0 + s;
}

Result<gnss::Constellation> ParseConstellation(const std::string& name, const std::string& field) {
  if (name == "GPS") return gnss::Constellation::kGps;
  if (name == "GLONASS") return gnss::Constellation::kGlonass;
  if (name == "GALILEO") return gnss::Constellation::kGalileo;
  if (name == "BEIDOU") return gnss::Constellation::kBeidou;
  return Error(fmt::format("{}: \"{}\" is not GPS, GLONASS, GALILEO or BEIDOU", field, name));
}

int MaxSvid(gnss::Constellation c) {
  switch (c) {
    case gnss::Constellation::kGlonass:
      return 24;
    case gnss::Constellation::kGalileo:
      return 36;
    case gnss::Constellation::kBeidou:
      return 63;
    default:
      return 32;
  }
}

Result<GnssScene> FromProto(const proto::GnssScene& m) {
  GnssScene s;
  s.name = m.name();
  s.description = m.description();
  if (!m.has_origin()) return Error("origin: missing");
  s.origin_latitude_deg = m.origin().latitude_deg();
  s.origin_longitude_deg = m.origin().longitude_deg();
  s.origin_height_m = m.origin().height_m();
  if (!(std::abs(s.origin_latitude_deg) <= 90.0) || !(std::abs(s.origin_longitude_deg) <= 180.0) ||
      !std::isfinite(s.origin_height_m)) {
    return Error(fmt::format("origin: ({}, {}, {}) is not a geodetic position",
                             s.origin_latitude_deg, s.origin_longitude_deg, s.origin_height_m));
  }
  auto start = ParseUtc(m.start_time(), "start_time");
  if (!start) return Error(start.error());
  s.start_unix_time_s = *start;
  s.epoch_period_s = m.epoch_period_s();
  if (auto ok = Positive(s.epoch_period_s, "epoch_period_s"); !ok) return Error(ok.error());
  s.seed = m.seed();
  s.cell_m = m.cell_m();
  if (auto ok = Positive(s.cell_m, "cell_m"); !ok) return Error(ok.error());
  s.map_height_m = m.map_height_m();
  if (auto ok = Positive(s.map_height_m, "map_height_m"); !ok) return Error(ok.error());

  for (int i = 0; i < m.buildings_size(); ++i) {
    const std::string field = fmt::format("buildings[{}]", i);
    SceneBuilding b;
    b.name = m.buildings(i).name();
    auto footprint = ReadPolygon(m.buildings(i).footprint(), field + ".footprint");
    if (!footprint) return Error(footprint.error());
    b.footprint = std::move(*footprint);
    b.height_m = m.buildings(i).height_m();
    if (auto ok = Positive(b.height_m, field + ".height_m"); !ok) return Error(ok.error());
    s.buildings.push_back(std::move(b));
  }
  for (int i = 0; i < m.trees_size(); ++i) {
    const std::string field = fmt::format("trees[{}]", i);
    const proto::Tree& t = m.trees(i);
    SceneTree tree;
    auto c = ReadPoint(t.center(), field + ".center");
    if (!c) return Error(c.error());
    tree.center = *c;
    tree.radius_m = t.radius_m();
    tree.crown_base_m = t.crown_base_m();
    tree.height_m = t.height_m();
    if (auto ok = Positive(tree.radius_m, field + ".radius_m"); !ok) return Error(ok.error());
    if (auto ok = NonNegative(tree.crown_base_m, field + ".crown_base_m"); !ok)
      return Error(ok.error());
    if (!(tree.height_m > tree.crown_base_m)) {
      return Error(fmt::format("{}.height_m: {} must be above crown_base_m {}", field,
                               tree.height_m, tree.crown_base_m));
    }
    s.trees.push_back(tree);
  }
  if (m.satellites_size() == 0) return Error("satellites: none given");
  for (int i = 0; i < m.satellites_size(); ++i) {
    const std::string field = fmt::format("satellites[{}]", i);
    const proto::SimulatedSatellite& p = m.satellites(i);
    SceneSatellite sat;
    auto c = ParseConstellation(p.constellation(), field + ".constellation");
    if (!c) return Error(c.error());
    sat.constellation = *c;
    sat.svid = p.svid();
    if (sat.svid < 1 || sat.svid > MaxSvid(sat.constellation)) {
      return Error(fmt::format("{}.svid: {} is outside 1..{} for {}", field, sat.svid,
                               MaxSvid(sat.constellation), p.constellation()));
    }
    for (int j = 0; j < i; ++j) {
      if (s.satellites[j].constellation == sat.constellation && s.satellites[j].svid == sat.svid) {
        return Error(fmt::format("{}.svid: {} {} is already satellites[{}]", field,
                                 p.constellation(), sat.svid, j));
      }
    }
    sat.elevation_deg = p.elevation_deg();
    sat.azimuth_deg = p.azimuth_deg();
    sat.elevation_rate_deg_per_s = p.elevation_rate_deg_per_s();
    sat.azimuth_rate_deg_per_s = p.azimuth_rate_deg_per_s();
    if (!(std::abs(sat.elevation_deg) <= 90.0) || !std::isfinite(sat.azimuth_deg) ||
        !std::isfinite(sat.elevation_rate_deg_per_s) ||
        !std::isfinite(sat.azimuth_rate_deg_per_s)) {
      return Error(
          fmt::format("{}: elevation {} / azimuth {} (and rates) must be finite, "
                      "elevation within [-90, 90]",
                      field, sat.elevation_deg, sat.azimuth_deg));
    }
    s.satellites.push_back(sat);
  }
  if (m.receivers_size() == 0) return Error("receivers: none given");
  for (int i = 0; i < m.receivers_size(); ++i) {
    const std::string field = fmt::format("receivers[{}]", i);
    const proto::SimulatedReceiver& p = m.receivers(i);
    SceneReceiver r;
    r.id = p.id();
    if (r.id.empty()) return Error(field + ".id: empty");
    for (int j = 0; j < i; ++j) {
      if (s.receivers[j].id == r.id) {
        return Error(fmt::format("{}.id: \"{}\" is already receivers[{}]", field, r.id, j));
      }
    }
    for (int v = 0; v < p.path_size(); ++v) {
      auto pt = ReadPoint(p.path(v), fmt::format("{}.path[{}]", field, v));
      if (!pt) return Error(pt.error());
      for (std::size_t b = 0; b < s.buildings.size(); ++b) {
        if (PolygonSide(s.buildings[b].footprint, *pt) != Side::kOutside) {
          return Error(fmt::format("{}.path[{}]: ({}, {}) is inside buildings[{}]", field, v,
                                   pt->x(), pt->y(), b));
        }
      }
      r.path.push_back(*pt);
    }
    if (r.path.size() < 2) {
      return Error(fmt::format("{}.path: {} waypoints, a path needs 2", field, r.path.size()));
    }
    r.speed_m_per_s = p.speed_m_per_s();
    if (auto ok = Positive(r.speed_m_per_s, field + ".speed_m_per_s"); !ok)
      return Error(ok.error());
    r.antenna_height_m = p.antenna_height_m();
    if (auto ok = NonNegative(r.antenna_height_m, field + ".antenna_height_m"); !ok)
      return Error(ok.error());
    if (r.antenna_height_m >= s.map_height_m) {
      return Error(fmt::format("{}.antenna_height_m: {} is not below map_height_m {}", field,
                               r.antenna_height_m, s.map_height_m));
    }
    s.receivers.push_back(std::move(r));
  }
  if (!m.has_snr()) return Error("snr: missing");
  s.los_mean_db = m.snr().los_mean_db();
  s.rician_k = m.snr().rician_k();
  s.nlos_offset_db = m.snr().nlos_offset_db();
  s.nlos_sigma_db = m.snr().nlos_sigma_db();
  if (auto ok = Positive(s.los_mean_db, "snr.los_mean_db"); !ok) return Error(ok.error());
  if (auto ok = NonNegative(s.rician_k, "snr.rician_k"); !ok) return Error(ok.error());
  if (auto ok = NonNegative(s.nlos_offset_db, "snr.nlos_offset_db"); !ok) return Error(ok.error());
  if (auto ok = Positive(s.nlos_sigma_db, "snr.nlos_sigma_db"); !ok) return Error(ok.error());
  if (!m.has_fix()) return Error("fix: missing");
  s.hdop = m.fix().hdop();
  s.uere_m = m.fix().uere_m();
  if (auto ok = Positive(s.hdop, "fix.hdop"); !ok) return Error(ok.error());
  if (auto ok = Positive(s.uere_m, "fix.uere_m"); !ok) return Error(ok.error());
  return s;
}

}  // namespace

double SceneSatellite::AzimuthAt(double t) const {
  const double a = std::fmod(azimuth_deg + azimuth_rate_deg_per_s * t, 360.0);
  return a < 0.0 ? a + 360.0 : a;
}

double SceneReceiver::PathLength() const {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

Eigen::Vector3d SceneReceiver::PositionAt(double t) const {
  double left = std::max(t, 0.0) * speed_m_per_s;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double leg = (path[i] - path[i - 1]).norm();
    if (left <= leg && leg > 0.0) {
      const Eigen::Vector2d p = path[i - 1] + (path[i] - path[i - 1]) * (left / leg);
      return {p.x(), p.y(), antenna_height_m};
    }
    left -= leg;
  }
  return {path.back().x(), path.back().y(), antenna_height_m};
}

bool GnssScene::Occupied(const Eigen::Vector3d& p) const {
  if (p.z() < 0.0) return true;  // the ground
  for (const SceneBuilding& b : buildings) {
    if (p.z() < b.height_m && PolygonSide(b.footprint, p.head<2>()) != Side::kOutside) return true;
  }
  for (const SceneTree& t : trees) {
    if (p.z() >= t.crown_base_m && p.z() < t.height_m &&
        (p.head<2>() - t.center).norm() <= t.radius_m) {
      return true;
    }
  }
  return false;
}

Result<GnssScene> ReadGnssSceneFile(const std::filesystem::path& path) {
  proto::GnssScene m;
  if (Status read = ReadTextProtoFile(path, m); !read) return Error(read.error());
  Result<GnssScene> scene = FromProto(m);
  if (!scene) return Error(path.string() + ": " + scene.error());
  return scene;
}

VoxelGrid SceneGrid(const GnssScene& scene) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  const auto extend = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const SceneReceiver& r : scene.receivers)
    for (const Eigen::Vector2d& p : r.path) extend(p);
  for (const SceneBuilding& b : scene.buildings)
    for (const Eigen::Vector2d& p : b.footprint) extend(p);
  const double margin = scene.map_height_m;
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / scene.cell_m));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / scene.cell_m));
  const int nz = static_cast<int>(std::ceil(scene.map_height_m / scene.cell_m));
  return VoxelGrid(Eigen::Vector3d(lo.x(), lo.y(), 0.0), scene.cell_m, nx, ny, nz);
}

absl::flat_hash_set<std::int64_t> TrueOccupiedCells(const GnssScene& scene, const VoxelGrid& grid) {
  absl::flat_hash_set<std::int64_t> occupied;
  for (std::int64_t i = 0; i < grid.num_cells(); ++i) {
    if (scene.Occupied(grid.Center(i))) occupied.insert(i);
  }
  return occupied;
}

namespace {

// The times (seconds from the start) of a receiver's epochs: every
// epoch_period_s until its path is done.
std::vector<double> EpochTimes(const SceneReceiver& receiver, double epoch_period_s) {
  std::vector<double> times;
  const double duration = receiver.PathLength() / receiver.speed_m_per_s;
  for (double t = 0.0; t <= duration + 1e-9; t += epoch_period_s) times.push_back(t);
  return times;
}

}  // namespace

absl::flat_hash_set<std::int64_t> LineOfSightCells(const GnssScene& scene, const VoxelGrid& grid,
                                                   double elevation_mask_deg) {
  const absl::flat_hash_set<std::int64_t> occupied = TrueOccupiedCells(scene, grid);
  absl::flat_hash_set<std::int64_t> in_sight;
  std::vector<std::int64_t> cells;
  for (const SceneReceiver& receiver : scene.receivers) {
    for (const double t : EpochTimes(receiver, scene.epoch_period_s)) {
      const Eigen::Vector3d truth = receiver.PositionAt(t);
      for (const SceneSatellite& sat : scene.satellites) {
        const double el = sat.ElevationAt(t);
        if (el < elevation_mask_deg || el <= 0.0) continue;
        cells.clear();
        grid.TraceRay(truth, SatelliteDirection(el, sat.AzimuthAt(t)), cells);
        for (const std::int64_t c : cells) {
          if (occupied.contains(c)) break;
          in_sight.insert(c);
        }
      }
    }
  }
  return in_sight;
}

std::vector<SimulatedLog> SimulateGnss(const GnssScene& scene) {
  const VoxelGrid grid = SceneGrid(scene);
  const absl::flat_hash_set<std::int64_t> occupied = TrueOccupiedCells(scene, grid);
  const EnuOrigin origin{scene.origin_latitude_deg, scene.origin_longitude_deg,
                         scene.origin_height_m};
  std::mt19937_64 rng(scene.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double omega = std::pow(10.0, scene.los_mean_db / 10.0);
  const double los_amplitude = std::sqrt(scene.rician_k / (scene.rician_k + 1.0) * omega);
  const double diffuse_sigma = std::sqrt(omega / (2.0 * (scene.rician_k + 1.0)));
  const double fix_sigma = scene.hdop * scene.uere_m / std::sqrt(2.0);

  std::vector<SimulatedLog> logs;
  std::vector<std::int64_t> cells;
  for (const SceneReceiver& receiver : scene.receivers) {
    SimulatedLog log;
    log.receiver_id = receiver.id;
    for (const double t : EpochTimes(receiver, scene.epoch_period_s)) {
      const Eigen::Vector3d truth = receiver.PositionAt(t);
      gnss::GnssEpoch epoch;
      epoch.SetUnixTime(scene.start_unix_time_s + t);
      for (const SceneSatellite& sat : scene.satellites) {
        const double el = sat.ElevationAt(t);
        if (el <= 0.0) continue;
        const double az = sat.AzimuthAt(t);
        cells.clear();
        grid.TraceRay(truth, SatelliteDirection(el, az), cells);
        const bool blocked = std::any_of(cells.begin(), cells.end(),
                                         [&](std::int64_t c) { return occupied.contains(c); });
        double snr_db = 0.0;
        if (blocked) {
          snr_db = scene.los_mean_db - scene.nlos_offset_db + scene.nlos_sigma_db * normal(rng);
        } else {
          const double re = los_amplitude + diffuse_sigma * normal(rng);
          const double im = diffuse_sigma * normal(rng);
          snr_db = 10.0 * std::log10(re * re + im * im);
        }
        gnss::SatelliteInView s;
        s.constellation = sat.constellation;
        s.svid = sat.svid;
        s.elevation_deg = std::round(el);
        s.azimuth_deg = std::fmod(std::round(az), 360.0);
        s.snr_dbhz = std::clamp(std::round(snr_db), 0.0, 99.0);  // NMEA: whole dB-Hz, 0..99
        epoch.satellites.push_back(s);
      }
      gnss::GnssFix fix;
      const Eigen::Vector3d measured =
          truth + Eigen::Vector3d(fix_sigma * normal(rng), fix_sigma * normal(rng), 0.0);
      const Eigen::Vector3d geodetic = EnuToGeodetic(origin, measured);
      fix.latitude_deg = geodetic.x();
      fix.longitude_deg = geodetic.y();
      fix.altitude_ellipsoid_m = geodetic.z();
      fix.quality = 1;
      fix.satellites_used = static_cast<int>(epoch.satellites.size());
      fix.hdop = scene.hdop;
      epoch.hdop = scene.hdop;
      epoch.fix = fix;
      log.epochs.push_back(std::move(epoch));
      log.truth.push_back(truth);
    }
    logs.push_back(std::move(log));
  }
  return logs;
}

}  // namespace fleetmap::occupancy
