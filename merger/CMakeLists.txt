# The merger: its algorithm (no DDS, unit-tested) and the fleetmap-merger
# service around it.
add_library(fleetmap_merger STATIC fleet_merger.cc joint_occupancy_worker.cc occupancy_fusion.cc
  pending_maps.cc)
target_link_libraries(fleetmap_merger PUBLIC fleetmap_core Threads::Threads PRIVATE fmt::fmt)
fleetmap_warnings(fleetmap_merger)

add_library(fleetmap_merger_dds STATIC merger_messages.cc map_decoder.cc)
target_link_libraries(fleetmap_merger_dds PUBLIC fleetmap_merger fleetmap_transport
  PRIVATE fmt::fmt spdlog::spdlog)
fleetmap_warnings(fleetmap_merger_dds)

add_executable(fleetmap-merger merger_main.cc)
target_link_libraries(fleetmap-merger PRIVATE fleetmap_merger_dds CLI11::CLI11 spdlog::spdlog)
fleetmap_warnings(fleetmap-merger)
