# Algorithms. No DDS here (docs/STYLE: core/ knows nothing of DDS).
add_library(fleetmap_core STATIC
  common/huge_page_allocator.cc
  common/malloc_tuning.cc
  evaluation/match_evaluation.cc
  evaluation/thesis_evaluation.cc
  gnss/gnss_logger.cc
  gnss/nmea.cc
  hexgrid/hex_grid.cc
  hexgrid/hex_overlap.cc
  io/atomic_file.cc
  io/install_paths.cc
  io/map_file.cc
  io/options_file.cc
  io/text_proto.cc
  map/hybrid_map.cc
  map/transmitter.cc
  matching/check_stage.cc
  matching/map_combiner.cc
  matching/map_matcher.cc
  matching/matching_options.cc
  matching/point_association.cc
  matching/rotation_matcher.cc
  matching/standard_matcher.cc
  occupancy/gnss_mapper.cc
  occupancy/joint_occupancy.cc
  occupancy/gnss_scene.cc
  occupancy/log_odds_map.cc
  occupancy/loopy_bp.cc
  occupancy/particles.cc
  occupancy/shadow_matching.cc
  occupancy/alternating_mapper.cc
  occupancy/snr_model.cc
  occupancy/sparse_occupancy.cc
  occupancy/snr_readings.cc
  occupancy/voxel_grid.cc
  scenario/exact_predicates.cc
  scenario/proto_geometry.cc
  scenario/scenario.cc
  scenario/scenario_geometry.cc
  simulation/measurement_simulator.cc
  simulation/synthetic_maps.cc
  slam/channel_slam.cc
  transform/rigid2d.cc
  visibility/mismatch_evaluator.cc
  visibility/ray_inference.cc
  visibility/visibility_map.cc
  visibility/visibility_metric.cc
  visibility/visibility_recorder.cc
)
target_include_directories(fleetmap_core PUBLIC ${CMAKE_SOURCE_DIR})
# The build tree's shipped configuration (core/io/install_paths.h).
set_source_files_properties(io/install_paths.cc PROPERTIES
  COMPILE_DEFINITIONS "FLEETMAP_CONFIG_DIR=\"${CMAKE_SOURCE_DIR}/config\";FLEETMAP_CONFIG_FROM_BIN=\"${FLEETMAP_CONFIG_FROM_BIN}\";FLEETMAP_VERSION=\"${PROJECT_VERSION}\"")
target_link_libraries(fleetmap_core
  PUBLIC fleetmap_idl Eigen3::Eigen absl::flat_hash_map absl::flat_hash_set
         absl::inlined_vector absl::random_distributions
  PRIVATE ZLIB::ZLIB CGAL::CGAL fmt::fmt PkgConfig::GEOGRAPHICLIB OpenMP::OpenMP_CXX)
fleetmap_warnings(fleetmap_core)
# The check stage's landing pass must vectorize (VisibilityMismatchEvaluator):
# without trapping math GCC may if-convert its selects. IEEE results are
# unchanged (no reassociation, no contraction); only FP exception flags are
# not kept.
set_source_files_properties(visibility/mismatch_evaluator.cc PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)
