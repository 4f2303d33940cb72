# GoogleTest suite; tests/ mirrors the source tree.
add_library(fleetmap_testing STATIC testing/test_maps.cc testing/subprocess.cc testing/gnss_batches.cc)
target_link_libraries(fleetmap_testing PUBLIC fleetmap_core GTest::gmock)
target_compile_definitions(fleetmap_testing PRIVATE FLEETMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fleetmap_warnings(fleetmap_testing)

function(fleetmap_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fleetmap_testing GTest::gmock_main)
  target_compile_definitions(${name} PRIVATE FLEETMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  fleetmap_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

fleetmap_test(core_test
  core/common/huge_page_allocator_test.cc
  core/common/malloc_tuning_test.cc
  core/evaluation/evidence_bound_test.cc
  core/evaluation/match_evaluation_test.cc
  core/evaluation/office_floor_test.cc
  core/evaluation/room_tours_test.cc
  core/gnss/gnss_logger_test.cc
  core/gnss/nmea_gpsd_test.cc
  core/gnss/nmea_test.cc
  core/hexgrid/cell_mover_test.cc
  core/hexgrid/hex_grid_test.cc
  core/hexgrid/hex_overlap_test.cc
  core/io/install_paths_test.cc
  core/io/map_file_test.cc
  core/io/options_file_test.cc
  core/matching/check_stage_test.cc
  core/matching/classical_methods_test.cc
  core/matching/fig3_6_example_test.cc
  core/matching/map_combiner_test.cc
  core/matching/matching_options_test.cc
  core/occupancy/gnss_scene_test.cc
  core/occupancy/log_odds_map_test.cc
  core/occupancy/alternating_mapper_test.cc
  core/occupancy/joint_occupancy_test.cc
  core/occupancy/loopy_bp_test.cc
  core/occupancy/particles_test.cc
  core/occupancy/shadow_matching_test.cc
  core/occupancy/snr_model_test.cc
  core/occupancy/snr_readings_test.cc
  core/occupancy/voxel_grid_test.cc
  core/scenario/scenario_test.cc
  core/simulation/measurement_simulator_test.cc
  core/simulation/synthetic_maps_test.cc
  core/slam/channel_slam_test.cc
  core/transform/rigid2d_test.cc
  core/visibility/mismatch_evaluator_test.cc
  core/visibility/ray_inference_test.cc
  core/visibility/visibility_map_test.cc
  core/visibility/visibility_metric_test.cc
  core/visibility/visibility_recorder_test.cc
)

# Real receiver logs with gpsd's decoded output (../shared/gnss-data, FORMAT.md).
set(FLEETMAP_GNSS_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/gnss-data" CACHE PATH
    "gpsd logs and other GNSS data used by the tests")
target_compile_definitions(core_test PRIVATE FLEETMAP_GNSS_DATA_DIR="${FLEETMAP_GNSS_DATA_DIR}")
target_link_libraries(core_test PRIVATE nlohmann_json::nlohmann_json)

fleetmap_test(fleetmap_cli_test tools/fleetmap_cli_test.cc)
target_compile_definitions(fleetmap_cli_test PRIVATE FLEETMAP_CLI="$<TARGET_FILE:fleetmap>")
target_link_libraries(fleetmap_cli_test PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(fleetmap_cli_test fleetmap)

# The offline studies' rules (scripts/fleet_study.py), on hand-made rows.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME FleetStudyScript.HandMadeRows
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fleet_study_test.py)
# The selection study reads the rules it replays from the shipped configs
# (scripts/selection_study.py rule_of_config), on hand-made configs.
add_test(NAME SelectionStudyScript.RulesReadFromConfigs
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/selection_study_test.py)
# Quoted tables of docs pages replaced by their files' (scripts/splice_tables.py).
add_test(NAME SpliceTablesScript.HandMadePages
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/splice_tables_test.py)
# The noise study's sums (scripts/noise_study.py), on hand-made eval directories.
add_test(NAME NoiseStudyScript.HandMadeRuns
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/noise_study_test.py)
# The SLAM options study's table (scripts/slam_options_study.py), on hand-made eval directories.
add_test(NAME SlamOptionsStudyScript.HandMadeRuns
         COMMAND Python3::Interpreter
                 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/slam_options_study_test.py)
# The run-to-run spread of the rows (scripts/seed_spread.py), on hand-made eval directories.
add_test(NAME SeedSpreadScript.HandMadeRuns
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/seed_spread_test.py)
# The posterior over listed placements (scripts/posterior_study.py), on hand-made pairs.
add_test(NAME PosteriorStudyScript.HandMadePairs
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/posterior_study_test.py)
# The installed tree runs from anywhere (cmake --install into a temporary
# prefix; a two-agent fleet over DDS on loopback, domain 61), and so does the
# Debian package's, unpacked (domain 63; not in the sanitizer build, whose
# binaries are not what a package ships).
add_test(NAME InstallScript.TheInstalledTreeRunsFromAnywhere
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/install_test.sh ${CMAKE_BINARY_DIR} cmake 61)
if(NOT FLEETMAP_SANITIZE)
  add_test(NAME InstallScript.TheDebianPackageRunsFromAnywhere
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/install_test.sh ${CMAKE_BINARY_DIR} deb 63)
  # Several hosts of one LAN (the documented LAN DDS configuration), each a
  # network namespace bridged to the others; DDS domain 65. Needs root for
  # ip netns: skipped (77) where namespaces cannot be made.
  add_test(NAME LanScript.AgentsAndTheMergerOnFiveHostsOfOneLan
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/lan_test.sh ${CMAKE_BINARY_DIR} 65)
  # The same with agent02's link cut for 8 s (under Cyclone's 10 s
  # participant lease) while it publishes; DDS domain 66.
  add_test(NAME LanScript.AnAgentsLinkCutFor8sIsNoticedAndTheFleetRecovers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/lan_test.sh ${CMAKE_BINARY_DIR} 66 8)
  set_tests_properties(LanScript.AgentsAndTheMergerOnFiveHostsOfOneLan
                       LanScript.AnAgentsLinkCutFor8sIsNoticedAndTheFleetRecovers
                       PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240)
endif()

if(FLEETMAP_BUILD_BENCHMARKS)
  fleetmap_test(bench_baseline_test bench/thesis_check_stage_test.cc)
  target_link_libraries(bench_baseline_test PRIVATE fleetmap_bench_baselines)
endif()

fleetmap_test(export_test tools/octomap_export_test.cc tools/chart_test.cc
  tools/command_line_test.cc tools/sensor_flags_test.cc tools/cli_checks_test.cc
  tools/fleet_observer_test.cc)
target_link_libraries(export_test PRIVATE fleetmap_tools ${OCTOMAP_LIBRARIES})
target_include_directories(export_test SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

fleetmap_test(merger_test merger/fleet_merger_test.cc merger/joint_occupancy_worker_test.cc
  merger/pending_maps_test.cc
  core/occupancy/sparse_occupancy_test.cc)
target_link_libraries(merger_test PRIVATE fleetmap_merger)

fleetmap_test(transport_test transport/convert_test.cc transport/heartbeat_monitor_test.cc
  merger/merger_messages_test.cc)
target_link_libraries(transport_test PRIVATE fleetmap_transport fleetmap_merger_dds)

# Real fleetmap-merger and fleetmap-agent processes over DDS on loopback.
fleetmap_test(fleet_integration_test fleet/fleet_integration_test.cc)
target_link_libraries(fleet_integration_test PRIVATE fleetmap_merger_dds fleetmap_process
                                                     nlohmann_json::nlohmann_json)
target_compile_definitions(fleet_integration_test PRIVATE
  FLEETMAP_AGENT_BIN="$<TARGET_FILE:fleetmap-agent>"
  FLEETMAP_MERGER_BIN="$<TARGET_FILE:fleetmap-merger>"
  FLEETMAP_CLI="$<TARGET_FILE:fleetmap>")
add_dependencies(fleet_integration_test fleetmap fleetmap-agent fleetmap-merger)

fleetmap_test(config_test config/shipped_configs_test.cc)
target_link_libraries(config_test PRIVATE fleetmap_agent fleetmap_merger fleetmap_transport)
