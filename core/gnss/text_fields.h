#ifndef FLEETMAP_CORE_GNSS_TEXT_FIELDS_H_
#define FLEETMAP_CORE_GNSS_TEXT_FIELDS_H_

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>
#include <vector>

// What the NMEA and GnssLogger decoders share: lines of comma-separated
// fields, where a field that is present but not a number makes the sentence
// or row malformed. Internal to core/gnss.
namespace fleetmap::gnss::internal {

// Thrown by the field parsers; the decoders count and skip the line.
struct Malformed {};

// The line without its CR, LF and trailing blanks.
inline std::string_view TrimLineEnd(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.remove_suffix(1);
  }
  return line;
}

inline std::vector<std::string_view> SplitFields(std::string_view s) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string_view::npos ? s.npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// Empty: not given. Otherwise a finite number, or Malformed.
inline std::optional<double> Number(std::string_view field) {
  if (field.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || end != field.data() + field.size() || !std::isfinite(v)) {
    throw Malformed{};
  }
  return v;
}

}  // namespace fleetmap::gnss::internal

#endif  // FLEETMAP_CORE_GNSS_TEXT_FIELDS_H_
