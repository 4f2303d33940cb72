# fleetmap-agent: Channel-SLAM of one simulated track, its map on DDS.
add_library(fleetmap_agent STATIC agent_options.cc)
target_link_libraries(fleetmap_agent PUBLIC fleetmap_core fleetmap_transport PRIVATE fmt::fmt)
fleetmap_warnings(fleetmap_agent)

add_executable(fleetmap-agent agent_main.cc)
target_link_libraries(fleetmap-agent PRIVATE fleetmap_agent fleetmap_merger_dds fleetmap_cli CLI11::CLI11
                                             spdlog::spdlog)
fleetmap_warnings(fleetmap-agent)
