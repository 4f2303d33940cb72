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
