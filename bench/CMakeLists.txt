# Google Benchmark binaries. Run them from a Release build; figures go to
# docs/BENCHMARKS.md with their command, machine and date.
add_library(fleetmap_bench_baselines STATIC thesis_check_stage.cc)
target_link_libraries(fleetmap_bench_baselines PUBLIC fleetmap_core)
fleetmap_warnings(fleetmap_bench_baselines)

add_executable(check_stage_benchmark check_stage_benchmark.cc)
target_link_libraries(check_stage_benchmark PRIVATE fleetmap_bench_baselines benchmark::benchmark)
fleetmap_warnings(check_stage_benchmark)

add_executable(slam_benchmark slam_benchmark.cc)
target_link_libraries(slam_benchmark PRIVATE fleetmap_core benchmark::benchmark)
target_compile_definitions(slam_benchmark PRIVATE FLEETMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fleetmap_warnings(slam_benchmark)

# main() of the services' benchmarks: malloc set up as in the services.
add_library(fleetmap_service_benchmark_main OBJECT service_benchmark_main.cc)
target_link_libraries(fleetmap_service_benchmark_main PRIVATE fleetmap_core benchmark::benchmark)
fleetmap_warnings(fleetmap_service_benchmark_main)

# The shipped config and the maps of the merger benchmarks.
add_library(fleetmap_bench_merger_setup STATIC merger_setup.cc)
target_link_libraries(fleetmap_bench_merger_setup PUBLIC fleetmap_core)
target_compile_definitions(fleetmap_bench_merger_setup PRIVATE
  FLEETMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fleetmap_warnings(fleetmap_bench_merger_setup)

add_executable(fleet_benchmark fleet_benchmark.cc)
target_link_libraries(fleet_benchmark PRIVATE fleetmap_service_benchmark_main fleetmap_merger_dds
                                              fleetmap_process fleetmap_bench_merger_setup
                                              benchmark::benchmark)
target_compile_definitions(fleet_benchmark PRIVATE
  FLEETMAP_MERGER_BIN="$<TARGET_FILE:fleetmap-merger>")
add_dependencies(fleet_benchmark fleetmap-merger)
fleetmap_warnings(fleet_benchmark)

add_executable(merger_benchmark merger_benchmark.cc)
target_link_libraries(merger_benchmark PRIVATE fleetmap_service_benchmark_main fleetmap_merger
                                               fleetmap_bench_merger_setup benchmark::benchmark)
fleetmap_warnings(merger_benchmark)

# OctoMap (Debian's liboctomap-dev, found at the top level) as the baseline
# of the ray tracing.
add_executable(ray_tracing_benchmark ray_tracing_benchmark.cc)
target_link_libraries(ray_tracing_benchmark PRIVATE fleetmap_core benchmark::benchmark
                                                    ${OCTOMAP_LIBRARIES})
target_include_directories(ray_tracing_benchmark SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
fleetmap_warnings(ray_tracing_benchmark)

add_executable(loopy_bp_benchmark loopy_bp_benchmark.cc)
target_link_libraries(loopy_bp_benchmark PRIVATE fleetmap_core benchmark::benchmark)
fleetmap_warnings(loopy_bp_benchmark)
