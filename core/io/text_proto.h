#ifndef FLEETMAP_CORE_IO_TEXT_PROTO_H_
#define FLEETMAP_CORE_IO_TEXT_PROTO_H_

#include <filesystem>
#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "core/common/result.h"

namespace fleetmap {

// Parses protobuf text format into message. Unknown fields are errors. The
// error reads "<source>:<line>:<column>: <what the parser said>".
Status ParseTextProto(std::string_view text, std::string_view source,
                      google::protobuf::Message& message);

// Reads the file and parses it as above; errors start with the file name.
Status ReadTextProtoFile(const std::filesystem::path& path, google::protobuf::Message& message);

// Protobuf text format of message.
std::string PrintTextProto(const google::protobuf::Message& message);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_IO_TEXT_PROTO_H_
