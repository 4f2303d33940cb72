#include "tools/command_line.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string_view>

#include "core/io/install_paths.h"

namespace fleetmap::tools {
namespace {

std::string ShellWord(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](unsigned char c) {
    return std::isalnum(c) || std::string_view("-_./=:,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return word;
  std::string quoted = "'";
  for (const char c : word) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

// The name a flag was given by: for a pair such as
// "--x,!--no-x", the one of the value it holds ("no-" names set false).
std::string FlagName(const CLI::Option& flag, const std::string& first_name) {
  const std::vector<std::string>& long_names = flag.get_lnames();
  if (long_names.size() < 2) return first_name;
  const bool on = flag.as<bool>();
  for (const std::string& n : long_names) {
    if ((n.rfind("no-", 0) == 0) != on) return "--" + n;
  }
  return first_name;
}

}  // namespace

std::string GivenCommandLine(const CLI::App& cmd, const std::vector<std::string>& leave_out) {
  std::vector<std::string> path;
  for (const CLI::App* app = &cmd; app != nullptr; app = app->get_parent()) {
    // The root's name may be argv[0] ("build/tools/fleetmap"): its file name.
    path.push_back(app->get_parent() == nullptr
                       ? std::filesystem::path(app->get_name()).filename().string()
                       : app->get_name());
  }
  std::string line;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    if (it->empty()) continue;
    if (!line.empty()) line += ' ';
    line += *it;
  }
  for (const CLI::Option* option : cmd.get_options()) {
    if (option->count() == 0) continue;
    const std::vector<std::string>& long_names = option->get_lnames();
    const bool left_out = std::any_of(leave_out.begin(), leave_out.end(), [&](const auto& name) {
      return std::find(long_names.begin(), long_names.end(),
                       name.substr(name.find_first_not_of('-'))) != long_names.end();
    });
    if (left_out) continue;
    const bool positional = !option->nonpositional();
    const std::string name = positional            ? std::string()
                             : !long_names.empty() ? "--" + long_names.front()
                                                   : "-" + option->get_snames().front();
    if (option->get_expected_max() == 0) {  // a flag: its name is all
      line += ' ' + FlagName(*option, name);
      continue;
    }
    for (const std::string& value : option->results()) {
      line += ' ';
      if (!positional) line += name + ' ';
      line += ShellWord(value);
    }
  }
  return line;
}

std::string DefaultScenarioPath() {
  return (ConfigDir() / "scenarios" / "symmetric_room.txtpb").string();
}

}  // namespace fleetmap::tools
