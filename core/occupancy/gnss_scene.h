#ifndef FLEETMAP_CORE_OCCUPANCY_GNSS_SCENE_H_
#define FLEETMAP_CORE_OCCUPANCY_GNSS_SCENE_H_

// A simulated urban scene for the GNSS SNR occupancy mapper (issue 5), read
// from config/gnss/*.txtpb (idl/gnss_scene.proto), and the simulator that
// draws receiver logs from it: for every receiver epoch the true position on
// its path, for every satellite above the horizon whether the direct ray is
// blocked in the ground-truth grid, an SNR from the Rician (line of sight)
// or log-normal (blocked) model of paper 001 eq. (2), and a fix with a
// Gaussian error scaled by HDOP. Coordinates: ENU metres about the scene's
// geodetic origin, ground at up = 0.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_set.h>

#include "core/common/result.h"
#include "core/gnss/nmea.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

struct SceneBuilding {
  std::string name;
  std::vector<Eigen::Vector2d> footprint;
  double height_m = 0.0;
};

struct SceneTree {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double crown_base_m = 0.0;
  double height_m = 0.0;
};

struct SceneSatellite {
  gnss::Constellation constellation = gnss::Constellation::kGps;
  int svid = 0;
  double elevation_deg = 0.0, azimuth_deg = 0.0;
  double elevation_rate_deg_per_s = 0.0, azimuth_rate_deg_per_s = 0.0;
  // Elevation and azimuth (in [0, 360)) t seconds after the start.
  double ElevationAt(double t) const { return elevation_deg + elevation_rate_deg_per_s * t; }
  double AzimuthAt(double t) const;
};

struct SceneReceiver {
  std::string id;
  std::vector<Eigen::Vector2d> path;
  double speed_m_per_s = 1.0;
  double antenna_height_m = 1.5;
  double PathLength() const;
  // The position t seconds after the start, at antenna height; it stays at
  // the last waypoint once the path is done.
  Eigen::Vector3d PositionAt(double t) const;
};

struct GnssScene {
  std::string name, description;
  double origin_latitude_deg = 0.0, origin_longitude_deg = 0.0, origin_height_m = 0.0;
  double start_unix_time_s = 0.0;
  double epoch_period_s = 1.0;
  std::uint64_t seed = 1;
  std::vector<SceneBuilding> buildings;
  std::vector<SceneTree> trees;
  std::vector<SceneSatellite> satellites;
  std::vector<SceneReceiver> receivers;
  double los_mean_db = 45.0, rician_k = 2.0, nlos_offset_db = 18.0, nlos_sigma_db = 10.0;
  double hdop = 1.0, uere_m = 5.0;
  double cell_m = 2.0, map_height_m = 30.0;

  // Whether a point (ENU) is inside a building or a tree crown.
  bool Occupied(const Eigen::Vector3d& p) const;
};

// Reads and validates a scene file; errors name the file, the field and the
// value (unknown fields, polygons that are not simple, paths through
// buildings, non-positive sizes, unknown constellations, ...).
Result<GnssScene> ReadGnssSceneFile(const std::filesystem::path& path);

// The grid the scene is simulated and evaluated on: the box around every
// receiver path and building, plus one map height of margin horizontally (a
// ray at the elevation mask leaves the map within it), from the ground up to
// map_height_m.
VoxelGrid SceneGrid(const GnssScene& scene);

// Ground truth: the cells whose centre is occupied.
absl::flat_hash_set<std::int64_t> TrueOccupiedCells(const GnssScene& scene, const VoxelGrid& grid);

// Cells that a true signal path crossed in line of sight: for every epoch of
// SimulateGnss (each receiver's true position) and every satellite at or
// above elevation_mask_deg, the cells of the ray from the true position
// towards the satellite up to, not including, its first truly occupied cell
// (TrueOccupiedCells on this grid). An open cell outside it was reached
// only through an obstacle: the air over a roof, seen from the street,
// which no reading can show to be empty (the patent's FIG. 13 "NLOS
// artifacts" above a building). For evaluation only; mappers never see it.
absl::flat_hash_set<std::int64_t> LineOfSightCells(const GnssScene& scene, const VoxelGrid& grid,
                                                   double elevation_mask_deg);

// One receiver's simulated log: the epochs as a receiver would report them
// (fix as WGS-84 latitude, longitude and ellipsoidal height, HDOP,
// satellites above 0 degrees with elevation, azimuth and SNR rounded to whole
// dB-Hz as NMEA sends them) and the true ENU positions.
struct SimulatedLog {
  std::string receiver_id;
  std::vector<gnss::GnssEpoch> epochs;
  std::vector<Eigen::Vector3d> truth;
};

// Every receiver's log, reproducible from the scene's seed. Blockage is
// decided in the true grid (the cells of TrueOccupiedCells), as the mapper
// sees the world.
std::vector<SimulatedLog> SimulateGnss(const GnssScene& scene);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_GNSS_SCENE_H_
