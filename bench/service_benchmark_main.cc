// main() of the benchmarks of the services' code (merger_benchmark,
// fleet_benchmark): malloc set up as the services' mains set it up
// (core/common/malloc_tuning.h), since the maps they time are megabytes
// allocated and freed per iteration.
#include <benchmark/benchmark.h>

#include "core/common/malloc_tuning.h"

int main(int argc, char** argv) {
  (void)fleetmap::KeepLargeBlocksInHeap();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
