#ifndef FLEETMAP_CORE_IO_MAP_FILE_H_
#define FLEETMAP_CORE_IO_MAP_FILE_H_

#include <filesystem>
#include <string>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "idl/hybrid_map.pb.h"

namespace fleetmap {

// The protobuf form of a map (idl/hybrid_map.proto). Cells are written in
// (q, r) order and counters in id order, so equal maps serialize equally.
proto::HybridMap ToProto(const HybridMap& map);

// Validates and converts. The error names the field path and the value, e.g.
// "transmitters[2].position.x: value nan is not finite". Rules: hex side
// finite and > 0; unique transmitter ids; known kinds; finite positions, clock
// offsets and particles; covariances finite, symmetric and positive
// semi-definite; particle weights finite, >= 0, with positive sum; cells
// unique; counter arrays of equal length; counters finite and >= 0; every
// counter naming a transmitter of the map, at most once per cell.
Result<HybridMap> FromProto(const proto::HybridMap& message);

// Reads a map file, binary (fleetmap envelope) or text format; see
// docs/map-format.md. Truncated, corrupt or invalid files give an error that
// starts with the file name.
Result<HybridMap> ReadMapFile(const std::filesystem::path& path);

// Writes atomically (temporary file + rename): text format when the name ends
// in .txtpb, else binary with the envelope.
Status WriteMapFile(const HybridMap& map, const std::filesystem::path& path);

// The binary envelope: "FLEETMAP", version, CRC-32, payload length, payload.
std::string EncodeMapFile(const proto::HybridMap& message);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_MAP_FILE_H_
