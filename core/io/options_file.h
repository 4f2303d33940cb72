#ifndef FLEETMAP_CORE_IO_OPTIONS_FILE_H_
#define FLEETMAP_CORE_IO_OPTIONS_FILE_H_

#include <filesystem>

#include "core/common/result.h"
#include "core/matching/matching_options.h"
#include "idl/matching_options.pb.h"

namespace fleetmap {

// The fields set in message, over base; unset fields keep base's values.
MatchingOptions ApplyProto(const proto::MatchingOptions& message, MatchingOptions base);
proto::MatchingOptions ToProto(const MatchingOptions& options);

// Ok, or a message naming the enum field of message whose number is not a
// value of its enum (text format accepts numbers for proto3's open enums).
Status CheckEnums(const proto::MatchingOptions& message);

// Reads a text-format fleetmap.proto.MatchingOptions (config/matching.txtpb),
// over the defaults, and validates it. Unknown keys, bad syntax and invalid
// values are errors naming the file, the field and the value.
Result<MatchingOptions> ReadMatchingOptionsFile(const std::filesystem::path& path);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_OPTIONS_FILE_H_
