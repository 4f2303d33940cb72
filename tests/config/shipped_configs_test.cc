// Every file shipped in config/ is loaded by the loader of its kind and
// validated. A file no loader claims fails the test: a new kind of config
// must come with its loader here.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agent/agent_options.h"
#include "core/io/options_file.h"
#include "core/io/text_proto.h"
#include "core/occupancy/gnss_scene.h"
#include "core/scenario/scenario.h"
#include "merger/fleet_merger.h"
#include "tests/testing/temp_dir.h"
#include "transport/dds_entity.h"

namespace fleetmap {
namespace {

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text between the <!-- network:begin --> and <!-- network:end -->
// markers, markers included.
std::string NetworkBlock(const std::string& xml) {
  const auto begin = xml.find("<!-- network:begin -->");
  const auto end = xml.find("<!-- network:end -->");
  if (begin == std::string::npos || end == std::string::npos) return "";
  return xml.substr(begin, end - begin);
}

TEST(ShippedConfigsTest, EveryConfigFileLoads) {
  const std::filesystem::path root = FLEETMAP_SOURCE_DIR "/config";
  const std::string localhost = Slurp(root / "cyclonedds-localhost.xml");
  int loaded = 0;
  dds_domainid_t domain = 200;  // domains of this process only
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const auto& path = entry.path();
    const std::string relative = std::filesystem::relative(path, root).string();
    SCOPED_TRACE(relative);
    if (relative.starts_with("scenarios/") && path.extension() == ".txtpb") {
      const auto scenario = ReadScenarioFile(path);
      EXPECT_TRUE(scenario) << scenario.error();
    } else if (relative.starts_with("gnss/") && path.extension() == ".txtpb") {
      const auto scene = occupancy::ReadGnssSceneFile(path);
      EXPECT_TRUE(scene) << scene.error();
    } else if (relative.starts_with("matching") && path.extension() == ".txtpb") {
      const auto options = ReadMatchingOptionsFile(path);
      EXPECT_TRUE(options) << options.error();
    } else if (relative == "merger.txtpb") {
      proto::MergerConfig config;
      const Status s = ReadTextProtoFile(path, config);
      ASSERT_TRUE(s) << s.error();
      const auto options = MergerOptionsFromProto(config, path.string());
      EXPECT_TRUE(options) << options.error();
    } else if (relative == "agent-gnss.txtpb") {
      const auto config = ReadAgentConfigFile(path.string());
      ASSERT_TRUE(config) << config.error();
      const auto options = AgentOptionsFromProto(*config, path.string());
      ASSERT_TRUE(options) << options.error();
      ASSERT_TRUE(options->gnss);
      EXPECT_EQ(options->agent_id, "walker1");
      // Its scene is a shipped one, named relative to the config file.
      EXPECT_TRUE(occupancy::ReadGnssSceneFile(options->gnss->scene));
    } else if (relative == "agent.txtpb") {
      const auto config = ReadAgentConfigFile(path.string());
      ASSERT_TRUE(config) << config.error();
      const auto options = AgentOptionsFromProto(*config, path.string());
      ASSERT_TRUE(options) << options.error();
      // Its scenario is a shipped one, named relative to the config file.
      EXPECT_TRUE(ReadScenarioFile(options->scenario));
    } else if (relative == "cyclonedds-localhost.xml") {
      EXPECT_NE(localhost.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
      EXPECT_NE(localhost.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
      EXPECT_NE(localhost.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
      const Status s = dds::CheckDdsConfig(localhost, domain++, relative);
      EXPECT_TRUE(s) << s.error();
    } else {
      ADD_FAILURE() << "no loader for config/" << relative;
      continue;
    }
    ++loaded;
  }
  EXPECT_GE(loaded, 10);
}

// The merger's matching is config/matching-regularized.txtpb, the rule
// docs/evaluation.md measures for it ("Regularized resampling by default"),
// field for field: the evaluation's figures are the merger's.
TEST(ShippedConfigsTest, TheMergersMatchingIsTheMeasuredOne) {
  proto::MergerConfig config;
  ASSERT_TRUE(ReadTextProtoFile(FLEETMAP_SOURCE_DIR "/config/merger.txtpb", config));
  const auto merger = MergerOptionsFromProto(config, "config/merger.txtpb");
  ASSERT_TRUE(merger) << merger.error();
  const auto measured =
      ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching-regularized.txtpb");
  ASSERT_TRUE(measured) << measured.error();
  EXPECT_EQ(ToProto(merger->matching).DebugString(), ToProto(*measured).DebugString());
  EXPECT_EQ(merger->matching.selection, MatchingOptions::Selection::kSeparated);
}

// The LAN variant lives in docs/dds.md, not in config/ (it names a real
// interface and allows multicast): everything but its network block is
// checked by Cyclone with the loopback network block in its place.
TEST(ShippedConfigsTest, TheDocumentedLanVariantParses) {
  const std::string doc = Slurp(FLEETMAP_SOURCE_DIR "/docs/dds.md");
  const auto begin = doc.find("<!-- lan-config:begin -->\n```xml\n");
  const auto end = doc.find("```\n<!-- lan-config:end -->");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const auto start = doc.find("<?xml", begin);
  std::string xml = doc.substr(start, end - start);
  const std::string block = NetworkBlock(xml);
  ASSERT_FALSE(block.empty()) << "no <!-- network:begin/end --> block";
  EXPECT_NE(block.find("<AllowMulticast>spdp</AllowMulticast>"), std::string::npos);
  const std::string localhost = Slurp(FLEETMAP_SOURCE_DIR "/config/cyclonedds-localhost.xml");
  xml.replace(xml.find(block), block.size(), NetworkBlock(localhost));
  const Status s = dds::CheckDdsConfig(xml, 198, "docs/dds.md (LAN variant)");
  EXPECT_TRUE(s) << s.error();
}

TEST(ShippedConfigsTest, CycloneRejectsAnUnknownElement) {
  const std::string bad =
      "<CycloneDDS><Domain id=\"any\"><General><NoSuchThing>1</NoSuchThing></General></Domain>"
      "</CycloneDDS>";
  const Status s = dds::CheckDdsConfig(bad, 199, "bad.xml");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().find("bad.xml"), std::string::npos);
}

// Every rule of the agent's GNSS options names its field.
TEST(AgentOptionsTest, GnssRulesNameTheField) {
  const auto error = [](const std::string& text) {
    proto::AgentConfig config;
    const Status parsed = ParseTextProto(text, "agent.txtpb", config);
    EXPECT_TRUE(parsed) << parsed.error();
    const auto options = AgentOptionsFromProto(config, "agent.txtpb");
    return options ? std::string() : options.error();
  };
  EXPECT_EQ(error("gnss { scene: \"s\" receiver: \"r\" }"), "");
  EXPECT_EQ(error("gnss { log: \"x.nmea\" origin { latitude_deg: 1 longitude_deg: 2 } }"), "");
  EXPECT_THAT(error("gnss { }"), ::testing::HasSubstr("agent.txtpb: gnss: give either"));
  EXPECT_THAT(error("gnss { scene: \"s\" receiver: \"r\" log: \"x\" }"),
              ::testing::HasSubstr("gnss: give either"));
  EXPECT_THAT(error("gnss { scene: \"s\" }"), ::testing::HasSubstr("scene and receiver"));
  EXPECT_THAT(error("gnss { log: \"x\" cell_m: 0 }"), ::testing::HasSubstr("gnss.cell_m"));
  EXPECT_THAT(error("gnss { log: \"x\" map_height_m: -3 }"),
              ::testing::HasSubstr("gnss.map_height_m"));
  EXPECT_THAT(error("gnss { log: \"x\" prior_occupied: 1 }"),
              ::testing::HasSubstr("gnss.prior_occupied"));
  EXPECT_THAT(error("gnss { log: \"x\" origin { latitude_deg: 100 } }"),
              ::testing::HasSubstr("gnss.origin"));
}

// The agent's Channel-SLAM options: unset fields keep the filter's
// defaults, set ones reach ChannelSlamOptions, and a bad value is refused
// naming slam.FIELD and the value.
TEST(AgentOptionsTest, SlamOptionsReachTheFilterAndNameTheirField) {
  const auto parse = [](const std::string& text) {
    proto::AgentConfig config;
    const Status parsed = ParseTextProto(text, "agent.txtpb", config);
    EXPECT_TRUE(parsed) << parsed.error();
    return AgentOptionsFromProto(config, "agent.txtpb");
  };
  const auto plain = parse("scenario: \"s.txtpb\" track: 2");
  ASSERT_TRUE(plain) << plain.error();
  EXPECT_EQ(plain->slam.regularization, ChannelSlamOptions{}.regularization);
  EXPECT_EQ(plain->slam.transmitter_particles, ChannelSlamOptions{}.transmitter_particles);
  EXPECT_EQ(plain->slam.count_before_first_sighting,
            ChannelSlamOptions{}.count_before_first_sighting);
  EXPECT_EQ(plain->slam.nonnegative_clock_offset, ChannelSlamOptions{}.nonnegative_clock_offset);
  const auto set = parse(
      "scenario: \"s.txtpb\" track: 2 slam { user_particles: 50 transmitter_particles: 200 "
      "transmitter_particles_per_m: 30 max_transmitter_particles: 900 regularization: 0 "
      "count_before_first_sighting: false nonnegative_clock_offset: true }");
  ASSERT_TRUE(set) << set.error();
  EXPECT_EQ(set->slam.user_particles, 50);
  EXPECT_EQ(set->slam.transmitter_particles, 200);
  EXPECT_EQ(set->slam.transmitter_particles_per_m, 30.0);
  EXPECT_EQ(set->slam.max_transmitter_particles, 900);
  EXPECT_EQ(set->slam.regularization, 0.0);
  EXPECT_FALSE(set->slam.count_before_first_sighting);
  EXPECT_TRUE(set->slam.nonnegative_clock_offset);
  const auto bad = parse("scenario: \"s.txtpb\" track: 2 slam { regularization: -1 }");
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), ::testing::HasSubstr("agent.txtpb: slam.regularization"));
  EXPECT_THAT(bad.error(), ::testing::HasSubstr("-1"));
  const auto few = parse("scenario: \"s.txtpb\" track: 2 slam { user_particles: 0 }");
  ASSERT_FALSE(few);
  EXPECT_THAT(few.error(), ::testing::HasSubstr("slam.user_particles"));
}

// The agent's command line over its config: every override set reaches
// its field, Flags() spells the flags fleetmap fleet passes, --track clears
// the config's agent_id, and what is unset stays the file's.
TEST(AgentOptionsTest, OverridesSetTheirFieldsAndSpellTheirFlags) {
  proto::AgentConfig config;
  const Status parsed = ParseTextProto(
      "scenario: \"a.txtpb\" track: 1 agent_id: \"x\" seed: 4 rate: 1 slam { regularization: 0 }",
      "agent.txtpb", config);
  ASSERT_TRUE(parsed) << parsed.error();
  AgentOverrides o;
  EXPECT_TRUE(o.Flags().empty());
  o.scenario = "b.txtpb";
  o.track = 7;
  o.rate = 0.5;
  o.hex_side_m = 2.0;
  o.domain = 51;
  o.partition = "p";
  o.ApplyTo(config);
  EXPECT_EQ(config.scenario(), "b.txtpb");
  EXPECT_EQ(config.track(), 7u);
  EXPECT_FALSE(config.has_agent_id());
  EXPECT_EQ(config.seed(), 4u);
  EXPECT_EQ(config.rate(), 0.5);
  EXPECT_EQ(config.hex_side_m(), 2.0);
  EXPECT_EQ(config.dds().domain_id(), 51u);
  EXPECT_EQ(config.dds().partition(), "p");
  EXPECT_EQ(config.slam().regularization(), 0.0);
  EXPECT_THAT(o.Flags(),
              ::testing::ElementsAre("--scenario", "b.txtpb", "--track", "7", "--rate", "0.5",
                                     "--hex-side", "2", "--domain", "51", "--partition", "p"));
  o.agent_id = "y";
  o.gnss_publish_readings = true;
  o.ApplyTo(config);
  EXPECT_EQ(config.agent_id(), "y");
  EXPECT_TRUE(config.gnss().publish_readings());
  EXPECT_THAT(o.Flags(), ::testing::Contains("--gnss-publish-readings"));
}

// A config file's paths are relative to the file (the same config from any
// working directory); absolute ones stay, and a flag set over the file
// stays as given (relative to the working directory).
TEST(AgentOptionsTest, AConfigFilesPathsAreRelativeToTheFile) {
  testing::ScopedTempDir dir;
  std::filesystem::create_directories(dir / "site");
  const std::string path = (dir / "site" / "agent.txtpb").string();
  std::ofstream(path)
      << "scenario: \"rooms/a.txtpb\" track: 1\n"
         "gnss { scene: \"../scenes/s.txtpb\" receiver: \"r\" log: \"/logs/x.nmea\" }\n";
  const auto config = ReadAgentConfigFile(path);
  ASSERT_TRUE(config) << config.error();
  EXPECT_EQ(config->scenario(), (dir / "site" / "rooms" / "a.txtpb").string());
  EXPECT_EQ(config->gnss().scene(), (dir / "scenes" / "s.txtpb").string());
  EXPECT_EQ(config->gnss().log(), "/logs/x.nmea");
  proto::AgentConfig with_flag = *config;
  AgentOverrides o;
  o.scenario = "here.txtpb";
  o.ApplyTo(with_flag);
  EXPECT_EQ(with_flag.scenario(), "here.txtpb");
  // Unset paths stay unset, and a file that is not a config names itself.
  std::ofstream(path) << "track: 2\n";
  const auto bare = ReadAgentConfigFile(path);
  ASSERT_TRUE(bare) << bare.error();
  EXPECT_FALSE(bare->has_scenario());
  EXPECT_FALSE(bare->has_gnss());
  std::ofstream(path) << "no_such_field: 1\n";
  const auto bad = ReadAgentConfigFile(path);
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), ::testing::HasSubstr(path));
}

}  // namespace
}  // namespace fleetmap
