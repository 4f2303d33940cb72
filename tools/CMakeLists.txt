# The `fleetmap` command-line tool.
# Pictures (cairo): scenarios, hybrid maps, matches.
add_library(fleetmap_render STATIC render/chart.cc render/map_renderer.cc render/occupancy_renderer.cc)
target_link_libraries(fleetmap_render PUBLIC fleetmap_core PRIVATE PkgConfig::CAIRO fmt::fmt)
fleetmap_warnings(fleetmap_render)

# Child processes that are stopped with their owner (fleetmap fleet, tests).
add_library(fleetmap_process STATIC process/child_process.cc)
target_link_libraries(fleetmap_process PUBLIC fleetmap_core PRIVATE fmt::fmt)
fleetmap_warnings(fleetmap_process)

# Checks of command-line values shared by every binary (fleetmap, fleetmap-agent).
add_library(fleetmap_cli STATIC cli_checks.cc)
target_link_libraries(fleetmap_cli PUBLIC CLI11::CLI11 PRIVATE fmt::fmt)
target_include_directories(fleetmap_cli PUBLIC ${CMAKE_SOURCE_DIR})
fleetmap_warnings(fleetmap_cli)

add_library(fleetmap_tools STATIC report.cc command_line.cc matching_flags.cc match_command.cc inspect_command.cc
                                  scenario_command.cc render_command.cc simulate_command.cc eval_command.cc
                                  slam_command.cc sensor_flags.cc fleet_command.cc fleet_observer.cc watch_command.cc
                                  gnss_command.cc
                                  export/octomap_export.cc)
target_link_libraries(fleetmap_tools PUBLIC fleetmap_core fleetmap_render fleetmap_merger_dds fleetmap_agent
                                           fleetmap_process fleetmap_cli CLI11::CLI11
                                           nlohmann_json::nlohmann_json fmt::fmt
                                    PRIVATE ${OCTOMAP_LIBRARIES})
target_include_directories(fleetmap_tools SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
fleetmap_warnings(fleetmap_tools)
# Default scenario of `fleetmap eval`, relative to the working directory (the
# repository root, as in the README).
target_compile_definitions(fleetmap_tools PRIVATE
  FLEETMAP_AGENT_BIN="$<TARGET_FILE:fleetmap-agent>"
  FLEETMAP_MERGER_BIN="$<TARGET_FILE:fleetmap-merger>")

add_executable(fleetmap fleetmap_main.cc)
target_link_libraries(fleetmap PRIVATE fleetmap_tools)
add_dependencies(fleetmap fleetmap-agent fleetmap-merger)
fleetmap_warnings(fleetmap)
