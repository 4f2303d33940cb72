# Wire and file schemas. Protobuf messages are generated into the build tree
# and included from the repository root, e.g. "idl/hybrid_map.pb.h".
add_library(fleetmap_idl STATIC hybrid_map.proto matching_options.proto scenario.proto
                         map_truth.proto gnss_scene.proto
                         fleet.proto)
protobuf_generate(TARGET fleetmap_idl LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/idl)
target_include_directories(fleetmap_idl SYSTEM PUBLIC ${CMAKE_BINARY_DIR})
target_link_libraries(fleetmap_idl PUBLIC protobuf::libprotobuf)
set_target_properties(fleetmap_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# DDS topic types (C, from idlc), included as "idl/fleetmap.h".
idlc_generate(TARGET fleetmap_dds_types FILES fleetmap.idl DEFAULT_EXTENSIBILITY final)
