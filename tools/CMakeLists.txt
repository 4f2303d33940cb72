# The `fleetmap` command-line tool.
# Pictures (cairo): scenarios, hybrid maps, matches.
add_library(fleetmap_render STATIC render/map_renderer.cc)
target_link_libraries(fleetmap_render PUBLIC fleetmap_core PRIVATE PkgConfig::CAIRO fmt::fmt)
fleetmap_warnings(fleetmap_render)

add_library(fleetmap_tools STATIC report.cc matching_flags.cc match_command.cc inspect_command.cc
                                  scenario_command.cc render_command.cc simulate_command.cc eval_command.cc
                                  slam_command.cc)
target_link_libraries(fleetmap_tools PUBLIC fleetmap_core fleetmap_render CLI11::CLI11
                                           nlohmann_json::nlohmann_json fmt::fmt)
fleetmap_warnings(fleetmap_tools)
# Default scenario of `fleetmap eval`, relative to the working directory (the
# repository root, as in the README).
target_compile_definitions(fleetmap_tools PRIVATE
  FLEETMAP_DEFAULT_SCENARIO="config/scenarios/symmetric_room.txtpb")

add_executable(fleetmap fleetmap_main.cc)
target_link_libraries(fleetmap PRIVATE fleetmap_tools)
fleetmap_warnings(fleetmap)
