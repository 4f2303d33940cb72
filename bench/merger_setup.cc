#include "bench/merger_setup.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>

#include "core/io/options_file.h"
#include "core/io/text_proto.h"
#include "core/simulation/synthetic_maps.h"

namespace fleetmap::bench {

proto::MergerConfig ShippedMergerConfig() {
  proto::MergerConfig config;
  if (const Status s = ReadTextProtoFile(FLEETMAP_SOURCE_DIR "/config/merger.txtpb", config); !s) {
    std::fprintf(stderr, "benchmark: %s\n", s.error().c_str());
    std::exit(2);
  }
  return config;
}

namespace {

// The loaded value, or the loader's message and exit status 2.
template <typename T>
T LoadedOrExit(Result<T> loaded) {
  if (!loaded) {
    std::fprintf(stderr, "benchmark: %s\n", loaded.error().c_str());
    std::exit(2);
  }
  return std::move(*loaded);
}

}  // namespace

MatchingOptions ShippedMatchingOptions(const std::string& name) {
  return LoadedOrExit(ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/" + name + ".txtpb"));
}

Scenario ShippedScenario(const std::string& name) {
  return LoadedOrExit(ReadScenarioFile(FLEETMAP_SOURCE_DIR "/config/scenarios/" + name + ".txtpb"));
}

std::vector<HybridMap> WorldViews(int cells, int agents) {
  std::mt19937 rng(3);
  const double radius = std::sqrt(cells * 2.598 / 3.14159);  // hexagon area 2.598 m^2
  const HybridMap world = RandomWorldMap(rng, 16, radius, radius / 4, radius, 1.0, 8);
  std::vector<HybridMap> maps;
  for (int a = 0; a < agents; ++a) {
    char id[16];
    std::snprintf(id, sizeof id, "agent%02d", a);
    maps.push_back(AgentView(world, RandomRigid(rng, 100.0), id, 1, 1.0));
  }
  return maps;
}

}  // namespace fleetmap::bench
