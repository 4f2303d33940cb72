# The `fleetmap` command-line tool.
add_library(fleetmap_tools STATIC report.cc match_command.cc inspect_command.cc
                                  scenario_command.cc)
target_link_libraries(fleetmap_tools PUBLIC fleetmap_core CLI11::CLI11 nlohmann_json::nlohmann_json
                                           fmt::fmt)
fleetmap_warnings(fleetmap_tools)

add_executable(fleetmap fleetmap_main.cc)
target_link_libraries(fleetmap PRIVATE fleetmap_tools)
fleetmap_warnings(fleetmap)
