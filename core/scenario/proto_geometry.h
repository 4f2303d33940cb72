#ifndef FLEETMAP_CORE_SCENARIO_PROTO_GEOMETRY_H_
#define FLEETMAP_CORE_SCENARIO_PROTO_GEOMETRY_H_

// Points and polygons of config files (proto Vector2, hybrid_map.proto) read
// with the checks every scene format shares: scenarios (scenario.h) and
// GNSS scenes (occupancy/gnss_scene.h). Errors name the field and the value.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <google/protobuf/repeated_ptr_field.h>

#include "core/common/result.h"
#include "idl/hybrid_map.pb.h"

namespace fleetmap {

// A finite point.
Result<Eigen::Vector2d> ReadPoint(const proto::Vector2& v, const std::string& field);

// At least 3 finite vertices forming a simple polygon (exact predicates).
Result<std::vector<Eigen::Vector2d>> ReadPolygon(
    const google::protobuf::RepeatedPtrField<proto::Vector2>& vertices, const std::string& field);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SCENARIO_PROTO_GEOMETRY_H_
