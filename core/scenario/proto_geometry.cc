#include "core/scenario/proto_geometry.h"

#include <cmath>

#include <fmt/format.h>

#include "core/scenario/exact_predicates.h"

namespace fleetmap {

Result<Eigen::Vector2d> ReadPoint(const proto::Vector2& v, const std::string& field) {
  if (!std::isfinite(v.x()) || !std::isfinite(v.y())) {
    return Error(fmt::format("{}: ({}, {}) is not finite", field, v.x(), v.y()));
  }
  return Eigen::Vector2d(v.x(), v.y());
}

Result<std::vector<Eigen::Vector2d>> ReadPolygon(
    const google::protobuf::RepeatedPtrField<proto::Vector2>& vertices, const std::string& field) {
  std::vector<Eigen::Vector2d> polygon;
  for (int i = 0; i < vertices.size(); ++i) {
    auto p = ReadPoint(vertices[i], fmt::format("{}[{}]", field, i));
    if (!p) return Error(p.error());
    polygon.push_back(*p);
  }
  if (polygon.size() < 3) {
    return Error(fmt::format("{}: {} vertices, a polygon needs 3", field, polygon.size()));
  }
  if (!IsSimplePolygon(polygon)) return Error(field + ": the polygon is not simple");
  return polygon;
}

}  // namespace fleetmap
