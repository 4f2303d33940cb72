#ifndef FLEETMAP_CORE_SCENARIO_SCENARIO_H_
#define FLEETMAP_CORE_SCENARIO_SCENARIO_H_

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/association.h"
#include "core/common/result.h"

namespace fleetmap {

// A straight piece of a wall or of an obstacle's boundary. Every segment
// blocks signals; reflecting ones also mirror transmitters.
struct ScenarioSegment {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  bool reflecting = false;
  std::uint32_t reflector_id = 0;  // meaningful when reflecting
  std::string label;               // "wall 3", "obstacle box edge 2"
};

struct ScenarioTransmitter {
  TransmitterId id = 0;
  std::string name;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double clock_offset_m = 0.0;  // c * tau_0, shared by its virtual images
};

struct ScenarioTrack {
  std::uint32_t id = 0;
  std::string name;
  std::vector<Eigen::Vector2d> waypoints;
  double speed_mps = 1.0;

  double LengthM() const;
};

// A validated scenario (idl/scenario.proto): world-frame geometry, the
// physical transmitters and the user tracks (thesis 4.1). Nothing about a
// scenario is hard-coded: every scenario comes from a file.
struct Scenario {
  std::string name;
  std::string description;
  std::vector<ScenarioSegment> segments;  // walls, then obstacle edges
  std::vector<std::vector<Eigen::Vector2d>> obstacles;
  std::vector<ScenarioTransmitter> transmitters;
  std::vector<Eigen::Vector2d> walkable_area;
  std::vector<ScenarioTrack> tracks;
  // Stands for the thesis' Fig. 4.1 room (idl/scenario.proto, thesis_room).
  bool thesis_room = false;

  // The track with this id, or nullptr.
  const ScenarioTrack* FindTrack(std::uint32_t id) const;
};

// Reads and validates a text-format scenario. Errors name the file, the field
// path and the value: non-finite coordinates, zero-length walls, reflector
// ids used twice, polygons with fewer than 3 vertices or that are not simple,
// reflecting edges out of range, duplicate transmitter or track ids, tracks
// with fewer than 2 waypoints, a waypoint outside the walkable area, a leg
// that crosses a wall or an obstacle, a speed that is not finite and > 0.
Result<Scenario> ReadScenarioFile(const std::filesystem::path& path);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SCENARIO_SCENARIO_H_
