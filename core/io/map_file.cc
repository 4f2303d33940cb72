#include "core/io/map_file.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>
#include <span>
#include <sstream>

#include <absl/container/flat_hash_map.h>
#include <absl/container/flat_hash_set.h>
#include <absl/container/inlined_vector.h>
#include <google/protobuf/util/json_util.h>

#include "core/io/atomic_file.h"
#include "core/io/text_proto.h"

namespace fleetmap {
namespace {

constexpr char kMagic[8] = {'F', 'L', 'E', 'E', 'T', 'M', 'A', 'P'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::size_t kHeaderSize = 24;  // magic, version, crc32, payload size

template <typename T>
void PutLittleEndian(std::string& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  }
}
template <typename T>
T GetLittleEndian(const char* in) {
  T value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    value |= static_cast<T>(static_cast<unsigned char>(in[i])) << (8 * i);
  }
  return value;
}

std::uint32_t Crc32(std::string_view data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t offset = 0;
  while (offset < data.size()) {  // zlib takes uInt lengths
    const std::size_t n = std::min<std::size_t>(data.size() - offset, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data() + offset), static_cast<uInt>(n));
    offset += n;
  }
  return static_cast<std::uint32_t>(crc);
}

std::string Value(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

Status Finite(double v, const std::string& field) {
  if (!std::isfinite(v)) return Error(field + ": value " + Value(v) + " is not finite");
  return {};
}

Result<Transmitter> TransmitterFromProto(const proto::Transmitter& m, const std::string& field) {
  Transmitter t;
  t.id = m.id();
  switch (m.kind()) {
    case proto::TRANSMITTER_KIND_UNKNOWN:
      t.kind = TransmitterKind::kUnknown;
      break;
    case proto::TRANSMITTER_KIND_PHYSICAL:
      t.kind = TransmitterKind::kPhysical;
      break;
    case proto::TRANSMITTER_KIND_VIRTUAL:
      t.kind = TransmitterKind::kVirtual;
      break;
    default:
      return Error(field + ".kind: value " + std::to_string(m.kind()) +
                   " is not a TransmitterKind");
  }
  if (auto s = Finite(m.position().x(), field + ".position.x"); !s) return Error(s.error());
  if (auto s = Finite(m.position().y(), field + ".position.y"); !s) return Error(s.error());
  t.position = {m.position().x(), m.position().y()};
  const auto& c = m.covariance();
  for (const auto& [v, name] : {std::pair{c.xx(), "xx"}, {c.xy(), "xy"}, {c.yy(), "yy"}}) {
    if (auto s = Finite(v, field + ".covariance." + name); !s) return Error(s.error());
  }
  const double scale = std::max({1.0, std::abs(c.xx()), std::abs(c.yy())});
  if (c.xx() < 0.0 || c.yy() < 0.0 || c.xx() * c.yy() - c.xy() * c.xy() < -1e-12 * scale * scale) {
    return Error(field + ".covariance: (xx " + Value(c.xx()) + ", xy " + Value(c.xy()) + ", yy " +
                 Value(c.yy()) + ") is not positive semi-definite");
  }
  t.covariance << c.xx(), c.xy(), c.xy(), c.yy();
  if (m.has_clock_offset_m()) {
    if (auto s = Finite(m.clock_offset_m(), field + ".clock_offset_m"); !s) return Error(s.error());
    t.clock_offset_m = m.clock_offset_m();
  }
  double total_weight = 0.0;
  t.particles.reserve(m.particles_size());
  for (int k = 0; k < m.particles_size(); ++k) {
    const auto& p = m.particles(k);
    const std::string pf = field + ".particles[" + std::to_string(k) + "]";
    if (auto s = Finite(p.x(), pf + ".x"); !s) return Error(s.error());
    if (auto s = Finite(p.y(), pf + ".y"); !s) return Error(s.error());
    if (auto s = Finite(p.weight(), pf + ".weight"); !s) return Error(s.error());
    if (p.weight() < 0.0) return Error(pf + ".weight: value " + Value(p.weight()) + " is negative");
    total_weight += p.weight();
    t.particles.push_back({{p.x(), p.y()}, p.weight()});
  }
  if (!t.particles.empty() && !(total_weight > 0.0)) {
    return Error(field + ".particles: weights sum to " + Value(total_weight) + ", need > 0");
  }
  return t;
}

}  // namespace

proto::HybridMap ToProtoWithoutCells(const HybridMap& map) {
  proto::HybridMap m;
  m.set_frame_id(map.frame_id);
  m.set_agent_id(map.agent_id);
  m.set_revision(map.revision);
  m.set_creation_time_unix_ns(map.creation_time_unix_ns);
  for (const Transmitter& t : map.transmitters) {
    proto::Transmitter* pt = m.add_transmitters();
    pt->set_id(t.id);
    pt->set_kind(t.kind == TransmitterKind::kPhysical  ? proto::TRANSMITTER_KIND_PHYSICAL
                 : t.kind == TransmitterKind::kVirtual ? proto::TRANSMITTER_KIND_VIRTUAL
                                                       : proto::TRANSMITTER_KIND_UNKNOWN);
    pt->mutable_position()->set_x(t.position.x());
    pt->mutable_position()->set_y(t.position.y());
    pt->mutable_covariance()->set_xx(t.covariance(0, 0));
    pt->mutable_covariance()->set_xy(t.covariance(0, 1));
    pt->mutable_covariance()->set_yy(t.covariance(1, 1));
    if (t.clock_offset_m) pt->set_clock_offset_m(*t.clock_offset_m);
    for (const Particle& p : t.particles) {
      proto::Particle* pp = pt->add_particles();
      pp->set_x(p.position.x());
      pp->set_y(p.position.y());
      pp->set_weight(p.weight);
    }
  }
  m.mutable_visibility()->set_hex_side_m(map.visibility.hex_side_m());
  return m;
}

std::vector<const VisibilityMap::Cell*> CanonicalCells(const VisibilityMap& visibility) {
  // Sorted by a 64-bit key that orders as (q, r) does, held beside the
  // pointer: comparing through the pointers fetched a 400-byte cell from
  // memory per comparison.
  const auto ordered = [](std::int32_t v) {
    return static_cast<std::uint32_t>(v) ^ std::uint32_t{0x80000000};
  };
  std::vector<std::pair<std::uint64_t, const VisibilityMap::Cell*>> keyed;
  keyed.reserve(visibility.num_cells());
  for (const auto& cell : visibility.cells()) {
    keyed.emplace_back(std::uint64_t{ordered(cell.cell.q)} << 32 | ordered(cell.cell.r), &cell);
  }
  std::sort(keyed.begin(), keyed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<const VisibilityMap::Cell*> cells;
  cells.reserve(keyed.size());
  for (const auto& [key, cell] : keyed) cells.push_back(cell);
  return cells;
}

proto::HybridMap ToProto(const HybridMap& map) {
  proto::HybridMap m = ToProtoWithoutCells(map);
  proto::VisibilityMap* vis = m.mutable_visibility();
  for (const VisibilityMap::Cell* cell : CanonicalCells(map.visibility)) {
    proto::HexCell* pc = vis->add_cells();
    pc->set_q(cell->cell.q);
    pc->set_r(cell->cell.r);
    for (const TxCounters& t : cell->counters) {
      pc->add_transmitter_ids(t.id);
      pc->add_seen(t.seen);
      pc->add_not_seen(t.not_seen);
    }
  }
  return m;
}

namespace {

template <typename Counter>
Status AddCellRecordsOf(std::size_t num_cells,
                        const std::function<CellRecordOf<Counter>(std::size_t)>& cell_at,
                        HybridMap& map) {
  absl::flat_hash_set<TransmitterId> known;
  for (const Transmitter& t : map.transmitters) known.insert(t.id);
  // Every record adds one cell, in order: cell c is record c's, and the
  // map's own index finds a record's duplicate.
  FLEETMAP_CHECK(map.visibility.empty(), "AddCellRecords: the map already holds cells");
  map.visibility.Reserve(num_cells);
  VisibilityMap::Counters counters;
  absl::InlinedVector<TransmitterId, VisibilityMap::kInlineCounters> pattern;
  absl::InlinedVector<std::uint32_t, VisibilityMap::kInlineCounters> order;
  bool have_pattern = false;
  for (std::size_t c = 0; c < num_cells; ++c) {
    const CellRecordOf<Counter> cell = cell_at(c);
    // Field names are built only for an error: a map holds 10^5 cells.
    const auto field_of = [c] { return "visibility.cells[" + std::to_string(c) + "]"; };
    const HexCell hex{cell.q, cell.r};
    if (const std::int64_t slot = map.visibility.IndexOf(CellKey(hex)); slot >= 0) {
      return Error(field_of() + ": cell (" + std::to_string(hex.q) + ", " + std::to_string(hex.r) +
                   ") duplicates visibility.cells[" + std::to_string(slot) + "]");
    }
    if (cell.seen.size() != cell.transmitter_ids.size() ||
        cell.not_seen.size() != cell.transmitter_ids.size()) {
      return Error(field_of() + ": " + std::to_string(cell.transmitter_ids.size()) +
                   " transmitter_ids but " + std::to_string(cell.seen.size()) + " seen and " +
                   std::to_string(cell.not_seen.size()) + " not_seen counters");
    }
    // Neighbouring cells mostly hold the same transmitters in the same
    // order: the id list of the last cell that passed is kept with its
    // sorting order, and a cell with the same list skips the id checks (one
    // hash look-up per counter) and the sort. The values are checked always.
    const bool same_ids = have_pattern && std::ranges::equal(cell.transmitter_ids, pattern);
    const auto kf = [](std::size_t k) { return "[" + std::to_string(k) + "]"; };
    for (std::size_t k = 0; k < cell.transmitter_ids.size(); ++k) {
      const TransmitterId id = cell.transmitter_ids[k];
      if (!same_ids && !known.contains(id)) {
        return Error(field_of() + ".transmitter_ids" + kf(k) + ": value " + std::to_string(id) +
                     " is not the id of any transmitter of the map");
      }
      for (const auto& [v, name] :
           {std::pair{cell.seen[k], ".seen"}, std::pair{cell.not_seen[k], ".not_seen"}}) {
        if (!std::isfinite(v)) {
          return Error(field_of() + name + kf(k) + ": value " + Value(v) + " is not finite");
        }
        if (v < 0.0)
          return Error(field_of() + name + kf(k) + ": value " + Value(v) + " is negative");
      }
    }
    if (!same_ids) {
      const auto ids = cell.transmitter_ids;
      order.resize(ids.size());
      std::iota(order.begin(), order.end(), 0u);
      // Stable: equal ids stay in file order, so that the second occurrence
      // of the smallest repeated id is the one reported, as the field says.
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t x, std::uint32_t y) { return ids[x] < ids[y]; });
      for (std::size_t k = 1; k < order.size(); ++k) {
        if (ids[order[k - 1]] == ids[order[k]]) {
          const std::size_t second = order[k];
          return Error(field_of() + ".transmitter_ids[" + std::to_string(second) + "]: value " +
                       std::to_string(ids[second]) + " appears twice in the cell");
        }
      }
      pattern.assign(ids.begin(), ids.end());
      have_pattern = true;
    }
    // Filled in place: push_back of a temporary TxCounters stalled on store
    // forwarding and took most of a decode's time.
    counters.resize(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::uint32_t k = order[i];
      counters[i].id = cell.transmitter_ids[k];
      counters[i].seen = cell.seen[k];
      counters[i].not_seen = cell.not_seen[k];
    }
    map.visibility.AddCounters(hex, counters);
  }
  return {};
}

}  // namespace

Status AddCellRecords(std::size_t num_cells, const std::function<CellRecord(std::size_t)>& cell_at,
                      HybridMap& map) {
  return AddCellRecordsOf<double>(num_cells, cell_at, map);
}

Status AddCellRecords(std::size_t num_cells,
                      const std::function<CellRecordOf<float>(std::size_t)>& cell_at,
                      HybridMap& map) {
  return AddCellRecordsOf<float>(num_cells, cell_at, map);
}

Result<HybridMap> FromProto(const proto::HybridMap& m) {
  const double side = m.visibility().hex_side_m();
  if (!std::isfinite(side) || side <= 0.0) {
    return Error("visibility.hex_side_m: value " + Value(side) + " must be finite and > 0");
  }
  HybridMap map;
  map.frame_id = m.frame_id();
  map.agent_id = m.agent_id();
  map.revision = m.revision();
  map.creation_time_unix_ns = m.creation_time_unix_ns();
  map.visibility = VisibilityMap(side);

  absl::flat_hash_map<TransmitterId, int> index_of_id;
  for (int i = 0; i < m.transmitters_size(); ++i) {
    const std::string field = "transmitters[" + std::to_string(i) + "]";
    const auto [it, inserted] = index_of_id.try_emplace(m.transmitters(i).id(), i);
    if (!inserted) {
      return Error(field + ".id: value " + std::to_string(m.transmitters(i).id()) +
                   " duplicates transmitters[" + std::to_string(it->second) + "].id");
    }
    Result<Transmitter> t = TransmitterFromProto(m.transmitters(i), field);
    if (!t) return Error(t.error());
    map.transmitters.push_back(std::move(*t));
  }

  const auto& cells = m.visibility().cells();
  const auto span = [](const auto& repeated) {
    return std::span(repeated.data(), static_cast<std::size_t>(repeated.size()));
  };
  Status added = AddCellRecords(
      static_cast<std::size_t>(cells.size()),
      [&](std::size_t c) {
        const proto::HexCell& cell = cells[static_cast<int>(c)];
        return CellRecord{cell.q(), cell.r(), span(cell.transmitter_ids()), span(cell.seen()),
                          span(cell.not_seen())};
      },
      map);
  if (!added) return Error(added.error());
  return map;
}

std::string EncodeMapFile(const proto::HybridMap& message) {
  const std::string payload = message.SerializeAsString();
  std::string out(kMagic, sizeof(kMagic));
  PutLittleEndian<std::uint32_t>(out, kFormatVersion);
  PutLittleEndian<std::uint32_t>(out, Crc32(payload));
  PutLittleEndian<std::uint64_t>(out, payload.size());
  out += payload;
  return out;
}

Result<HybridMap> ReadMapFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  Result<std::string> contents = ReadWholeFile(path);
  if (!contents) return Error(contents.error());
  const std::string& data = *contents;

  proto::HybridMap message;
  if (data.size() >= sizeof(kMagic) && std::memcmp(data.data(), kMagic, sizeof(kMagic)) == 0) {
    if (data.size() < kHeaderSize) {
      return Error(name + ": truncated: " + std::to_string(data.size()) +
                   " bytes, shorter than the " + std::to_string(kHeaderSize) + "-byte header");
    }
    const auto version = GetLittleEndian<std::uint32_t>(data.data() + 8);
    const auto crc = GetLittleEndian<std::uint32_t>(data.data() + 12);
    const auto size = GetLittleEndian<std::uint64_t>(data.data() + 16);
    if (version != kFormatVersion) {
      return Error(name + ": format version " + std::to_string(version) +
                   " is not supported (this build reads version " + std::to_string(kFormatVersion) +
                   ")");
    }
    const std::size_t actual = data.size() - kHeaderSize;
    if (size != actual) {
      return Error(name + (actual < size ? ": truncated" : ": trailing bytes") +
                   ": header announces " + std::to_string(size) + " payload bytes, file has " +
                   std::to_string(actual));
    }
    const std::string_view payload(data.data() + kHeaderSize, actual);
    if (Crc32(payload) != crc) return Error(name + ": corrupt: CRC-32 of the payload mismatches");
    if (!message.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
      return Error(name + ": corrupt: payload is not a HybridMap message");
    }
  } else {
    const std::string ext = path.extension().string();
    if (ext == ".json") {
      google::protobuf::util::JsonParseOptions options;
      options.ignore_unknown_fields = false;  // unknown keys are errors, as in text
      const auto status = google::protobuf::util::JsonStringToMessage(data, &message, options);
      if (!status.ok()) {
        return Error(name + ": not a HybridMap in JSON: " + std::string(status.message()));
      }
    } else if (ext == ".txtpb") {
      if (Status s = ParseTextProto(data, name, message); !s) return Error(s.error());
    } else {
      return Error(name +
                   ": not a fleetmap map file (no FLEETMAP header, and text-format "
                   "maps must end in .txtpb, JSON ones in .json)");
    }
  }
  Result<HybridMap> map = FromProto(message);
  if (!map) return Error(name + ": " + map.error());
  return map;
}

Status WriteMapFile(const HybridMap& map, const std::filesystem::path& path) {
  const proto::HybridMap message = ToProto(map);
  std::string contents;
  if (path.extension() == ".txtpb") {
    contents = PrintTextProto(message);
  } else if (path.extension() == ".json") {
    // The proto3 JSON mapping with the .proto's field names; fields at their
    // default are written too, so that every cell lists all its counters
    // (64-bit integers are strings, as the mapping has them).
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    options.always_print_primitive_fields = true;
    options.preserve_proto_field_names = true;
    const auto status = google::protobuf::util::MessageToJsonString(message, &contents, options);
    if (!status.ok()) {
      return Error(path.string() + ": cannot write JSON: " + std::string(status.message()));
    }
  } else {
    contents = EncodeMapFile(message);
  }
  return WriteFileAtomically(path, contents);
}

}  // namespace fleetmap
