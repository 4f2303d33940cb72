# The merger: its algorithm (no DDS, unit-tested) and the fleetmap-merger
# service around it.
add_library(fleetmap_merger STATIC fleet_merger.cc)
target_link_libraries(fleetmap_merger PUBLIC fleetmap_core PRIVATE fmt::fmt)
fleetmap_warnings(fleetmap_merger)
