# RAII layer over Cyclone DDS's C API, the topic table and core <-> IDL
# conversions. core/ stays free of DDS; everything DDS lives here.
add_library(fleetmap_transport STATIC dds_entity.cc topics.cc convert.cc shutdown.cc dds_options.cc
                                      heartbeat_monitor.cc)
target_link_libraries(fleetmap_transport PUBLIC fleetmap_core fleetmap_idl fleetmap_dds_types
                                                CycloneDDS::ddsc PRIVATE fmt::fmt)
fleetmap_warnings(fleetmap_transport)
