#ifndef FLEETMAP_CORE_IO_MAP_FILE_H_
#define FLEETMAP_CORE_IO_MAP_FILE_H_

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "idl/hybrid_map.pb.h"

namespace fleetmap {

// The protobuf form of a map (idl/hybrid_map.proto). Cells are written in
// (q, r) order and counters in id order, so equal maps serialize equally.
proto::HybridMap ToProto(const HybridMap& map);

// What ToProto writes except the cells (visibility carries only its hex
// side), for transports that carry the cells their own way (DDS arrays).
proto::HybridMap ToProtoWithoutCells(const HybridMap& map);
// The cells in the order ToProto writes them: (q, r).
std::vector<const VisibilityMap::Cell*> CanonicalCells(const VisibilityMap& visibility);

// One hexagon as a map file or a DDS sample carries it; the three spans are
// the parallel counter arrays, in the order given. Map files hold the
// counters as double, DDS samples as float (idl/fleetmap.idl).
template <typename Counter>
struct CellRecordOf {
  std::int32_t q = 0;
  std::int32_t r = 0;
  std::span<const std::uint32_t> transmitter_ids;
  std::span<const Counter> seen;
  std::span<const Counter> not_seen;
};
using CellRecord = CellRecordOf<double>;
// Validates cell_at(0 .. num_cells - 1) by the cell rules of FromProto (one
// code for map files and DDS samples) and adds them, in that order, to
// map.visibility, which must be empty; map.transmitters must be in place. Errors name
// "visibility.cells[c]...". On error map.visibility is partly filled.
Status AddCellRecords(std::size_t num_cells, const std::function<CellRecord(std::size_t)>& cell_at,
                      HybridMap& map);
Status AddCellRecords(std::size_t num_cells,
                      const std::function<CellRecordOf<float>(std::size_t)>& cell_at,
                      HybridMap& map);

// Validates and converts. The error names the field path and the value, e.g.
// "transmitters[2].position.x: value nan is not finite". Rules: hex side
// finite and > 0; unique transmitter ids; known kinds; finite positions, clock
// offsets and particles; covariances finite, symmetric and positive
// semi-definite; particle weights finite, >= 0, with positive sum; cells
// unique; counter arrays of equal length; counters finite and >= 0; every
// counter naming a transmitter of the map, at most once per cell.
Result<HybridMap> FromProto(const proto::HybridMap& message);

// Reads a map file, binary (fleetmap envelope), text format (.txtpb) or the
// protobuf JSON mapping (.json); see docs/map-format.md. Truncated, corrupt or invalid files give
// an error that starts with the file name.
Result<HybridMap> ReadMapFile(const std::filesystem::path& path);

// Writes atomically (temporary file + rename): text format when the name ends
// in .txtpb, JSON when it ends in .json, else binary with the envelope.
Status WriteMapFile(const HybridMap& map, const std::filesystem::path& path);

// The binary envelope: "FLEETMAP", version, CRC-32, payload length, payload.
std::string EncodeMapFile(const proto::HybridMap& message);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_MAP_FILE_H_
