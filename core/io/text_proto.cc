#include "core/io/text_proto.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "core/io/atomic_file.h"

namespace fleetmap {
namespace {

class FirstErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!error_.empty()) return;
    error_ = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  const std::string& error() const { return error_; }

 private:
  std::string error_;
};

}  // namespace

Status ParseTextProto(std::string_view text, std::string_view source,
                      google::protobuf::Message& message) {
  google::protobuf::TextFormat::Parser parser;
  FirstErrorCollector errors;
  parser.RecordErrorsTo(&errors);
  parser.AllowUnknownField(false);
  if (!parser.ParseFromString(std::string(text), &message)) {
    return Error(std::string(source) + ":" +
                 (errors.error().empty() ? std::string("invalid text format") : errors.error()));
  }
  return {};
}

Status ReadTextProtoFile(const std::filesystem::path& path, google::protobuf::Message& message) {
  Result<std::string> text = ReadWholeFile(path);
  if (!text) return Error(text.error());
  return ParseTextProto(*text, path.string(), message);
}

std::string PrintTextProto(const google::protobuf::Message& message) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(message, &text);
  return text;
}

}  // namespace fleetmap
