// The `fleetmap` binary, run as a user would.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io/map_file.h"
#include "core/io/text_proto.h"
#include "core/transform/rigid2d.h"
#include "idl/map_truth.pb.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/temp_dir.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunCommand;

const std::string kCli = FLEETMAP_CLI;
const std::string kUser = FLEETMAP_SOURCE_DIR "/examples/fig3_6/user.txtpb";
const std::string kPrior = FLEETMAP_SOURCE_DIR "/examples/fig3_6/prior.txtpb";

class FleetmapCliTest : public ::testing::Test {
 protected:
  testing::ScopedTempDir dir_;
};

TEST_F(FleetmapCliTest, EverySubcommandHasHelp) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{kCli, "--help"},
                                               {kCli, "match", "--help"},
                                               {kCli, "inspect", "--help"},
                                               {kCli, "convert", "--help"},
                                               {kCli, "scenario", "--help"},
                                               {kCli, "watch", "--help"},
                                               {kCli, "gnss", "decode", "--help"}}) {
    const auto r = RunCommand(args);
    EXPECT_EQ(r.exit_code, 0) << args.back();
    EXPECT_THAT(r.out, HasSubstr("Usage"));
  }
}

// The shipped city block end to end, briefly (3 iterations): the tables are
// written, and a bad scene is an error naming the field. Each run takes
// 10-50 s under ASan on 2 cores, more when the machine is busy: the
// default 60 s limit of RunCommand killed one (2026-12-24).
constexpr int kGnssEvalTimeoutS = 300;
TEST_F(FleetmapCliTest, GnssEvalWritesAccuracyTablesAndRejectsBadScenes) {
  const std::string scene = FLEETMAP_SOURCE_DIR "/config/gnss/city_block.txtpb";
  const auto r = RunCommand({kCli, "gnss", "eval", scene, "--iterations", "3", "--particles", "4",
                             "-o", (dir_ / "eval").string()},
                            kGnssEvalTimeoutS);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| all |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("raw fixes"), std::string::npos);
  EXPECT_NE(r.out.find("log-odds, inverse sensor model"), std::string::npos);
  EXPECT_NE(r.out.find("hot start from the log-odds map"), std::string::npos);
  EXPECT_NE(r.out.find("alternating with shadow matching (method 2200), 1 turn"),
            std::string::npos);
  EXPECT_NE(r.out.find("shadow matching of turn 1"), std::string::npos);
  EXPECT_NE(r.out.find("within 0.05 of 0.5"), std::string::npos);
  EXPECT_NE(r.err.find("loopy BP iteration"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "eval" / "accuracy.md"));
  std::ifstream csv(dir_ / "eval" / "accuracy.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("run,layer,", 0), 0u) << header;
  // Run names hold commas: quoted.
  std::string first;
  std::getline(csv, first);
  EXPECT_EQ(first.rfind("\"log-odds, inverse sensor model (claim 8), p0 = 0.2, raw fixes\",0,", 0),
            0u)
      << first;
  std::ifstream positions(dir_ / "eval" / "positions.csv");
  std::getline(positions, header);
  EXPECT_EQ(header, "positions,mean_horizontal_error_m,reduction");
  std::getline(positions, first);
  EXPECT_EQ(first.rfind("raw fixes,", 0), 0u) << first;

  const std::filesystem::path bad = dir_ / "bad.txtpb";
  std::ofstream(bad) << "name: \"x\" cell_m: -2\n";
  const auto b = RunCommand({kCli, "gnss", "eval", bad.string()}, kGnssEvalTimeoutS);
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_NE(b.err.find("bad.txtpb"), std::string::npos) << b.err;

  // --damping reaches loopy BP (three iterations end elsewhere), and a
  // value outside [0, 0.99] is refused.
  const auto damped = RunCommand({kCli, "gnss", "eval", scene, "--iterations", "3", "--particles",
                                  "4", "--damping", "0.9", "-o", (dir_ / "damped").string()},
                                 kGnssEvalTimeoutS);
  ASSERT_EQ(damped.exit_code, 0) << damped.err;
  const auto slurp = [](const std::filesystem::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_NE(slurp(dir_ / "damped" / "accuracy.csv"), slurp(dir_ / "eval" / "accuracy.csv"));
  const auto refused =
      RunCommand({kCli, "gnss", "eval", scene, "--damping", "1"}, kGnssEvalTimeoutS);
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("--damping"), std::string::npos) << refused.err;

  // The priors beyond the paper reach loopy BP, are named in the runs and
  // in the command accuracy.md gives; a prior of 1 is refused.
  const auto priors =
      RunCommand({kCli, "gnss", "eval", scene, "--iterations", "3", "--particles", "4",
                  "--prior-top", "0.3", "--coupling", "0.5", "-o", (dir_ / "priors").string()},
                 kGnssEvalTimeoutS);
  ASSERT_EQ(priors.exit_code, 0) << priors.err;
  const std::string md = slurp(dir_ / "priors" / "accuracy.md");
  EXPECT_NE(md.find("Made by `fleetmap gnss eval " + scene +
                    " --particles 4 --iterations 3 --prior-top 0.3 --coupling 0.5`"),
            std::string::npos)
      << md.substr(0, 400);
  EXPECT_NE(md.find("### loopy BP SLAM, K = 4, prior 0.5 at the ground falling to 0.3 at the top, "
                    "neighbours coupled with J = 0.5\n"),
            std::string::npos);
  EXPECT_NE(slurp(dir_ / "priors" / "accuracy.csv"), slurp(dir_ / "eval" / "accuracy.csv"));
  // The merger's joint loopy BP mode takes the prior falling with height
  // too, and names it; the default run's title names no prior.
  const auto top = RunCommand({kCli, "gnss", "eval", scene, "--iterations", "3", "--particles", "4",
                               "--prior-top", "0.3", "-o", (dir_ / "top").string()},
                              kGnssEvalTimeoutS);
  ASSERT_EQ(top.exit_code, 0) << top.err;
  const auto joint_all = [&](const std::filesystem::path& csv_path) {
    std::ifstream in(csv_path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("\"merger, joint loopy BP mode", 0) == 0 &&
          line.find("\",all,") != std::string::npos) {
        return line;
      }
    }
    return std::string();
  };
  const std::string joint_top = joint_all(dir_ / "top" / "accuracy.csv");
  const std::string joint_flat = joint_all(dir_ / "eval" / "accuracy.csv");
  EXPECT_NE(joint_top.find("K = 4, prior 0.5 at the ground falling to 0.3 at the top\",all,"),
            std::string::npos)
      << joint_top;
  ASSERT_FALSE(joint_flat.empty());
  EXPECT_EQ(joint_flat.find("prior"), std::string::npos) << joint_flat;
  EXPECT_NE(joint_top.substr(joint_top.find("\",all,")),
            joint_flat.substr(joint_flat.find("\",all,")));
  const auto top_refused =
      RunCommand({kCli, "gnss", "eval", scene, "--prior-top", "1"}, kGnssEvalTimeoutS);
  EXPECT_NE(top_refused.exit_code, 0);
  EXPECT_NE(top_refused.err.find("--prior-top"), std::string::npos) << top_refused.err;
}

// An NMEA sentence with its checksum.
std::string Sentence(const std::string& body) {
  unsigned char sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  return fmt::format("${}*{:02X}\n", body, sum);
}

// A short walk east (GGA, RMC, GSV): 20 epochs, five satellites above the
// mask, satellite 7 at 43 and 30 dB-Hz in turn, the others steady.
void WriteWalkLog(const std::filesystem::path& log) {
  std::ofstream out(log);
  for (int t = 0; t < 20; ++t) {
    const std::string time = fmt::format("1015{:02d}.00", t);
    // 0.0001' of longitude is ~0.12 m here: about 1.2 m/s.
    const std::string lon = fmt::format("01322.{:04d}", 5000 + 10 * t);
    out << Sentence(fmt::format("GPRMC,{},A,5230.0000,N,{},E,2.3,90.0,040321,,,A", time, lon));
    out << Sentence(fmt::format("GPGGA,{},5230.0000,N,{},E,1,06,1.0,40.0,M,45.0,M,,", time, lon));
    out << Sentence(fmt::format("GPGSV,2,1,05,03,60,045,{},07,40,120,{},12,25,200,{},15,70,300,{}",
                                44, t % 2 ? 30 : 43, 41, 45));
    out << Sentence("GPGSV,2,2,05,21,15,010,28");
  }
}

// The walk mapped with its own fixes as the reference: every epoch matches,
// the raw error is 0, and the map, its OctoMap file, the positions and the
// slices are written.
TEST_F(FleetmapCliTest, GnssMapWritesTheMapAndComparesWithTheReference) {
  const std::filesystem::path log = dir_ / "walk.nmea";
  WriteWalkLog(log);
  const auto r = RunCommand({kCli, "gnss", "map", log.string(), "--reference", log.string(),
                             "--particles", "5", "--iterations", "5", "--cell-m", "2",
                             "--map-height-m", "10", "-o", (dir_ / "map").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("20 epochs matched by time of day"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| raw fixes | 0.00 |"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("loopy BP iteration"), std::string::npos) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Made by `fleetmap gnss map " + log.string() + " --reference " +
                               log.string() +
                               " --cell-m 2 --map-height-m 10 --particles 5 --iterations 5`."));
  for (const char* name : {"summary.md", "positions.csv", "map.bt", "slices.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir_ / "map" / name), 0u) << name;
  }
  std::ifstream positions(dir_ / "map" / "positions.csv");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(positions, line)) ++rows;
  EXPECT_EQ(rows, 20);

  // With a turn of method 2200 (shadow matching, SLAM again) on the same log.
  const auto alternating =
      RunCommand({kCli, "gnss", "map", log.string(), "--reference", log.string(), "--particles",
                  "5", "--iterations", "5", "--cell-m", "2", "--map-height-m", "10",
                  "--alternating-turns", "1", "--acceleration-sigma", "1"});
  ASSERT_EQ(alternating.exit_code, 0) << alternating.err;
  EXPECT_THAT(alternating.out, HasSubstr("then 1 turn(s) of shadow matching (acceleration sigma 1 "
                                         "m/s^2) and SLAM again (method 2200)"));
  EXPECT_THAT(alternating.out, HasSubstr("20 epochs matched by time of day"));

  const auto missing = RunCommand({kCli, "gnss", "map", (dir_ / "none.nmea").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.nmea: cannot open"), std::string::npos) << missing.err;
}

// snr-stats of the walk: 100 readings, satellite 7's ten at 30 dB-Hz lie
// 13 dB below its 43, every other reading at its satellite's maximum; of a
// scene, every receiver's readings; a log and a scene at once is an error.
TEST_F(FleetmapCliTest, GnssSnrStatsMeasuresTheSpreadBelowTheWindowMaximum) {
  const std::filesystem::path log = dir_ / "walk.nmea";
  WriteWalkLog(log);
  const auto r = RunCommand({kCli, "gnss", "snr-stats", log.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("20 epochs, 100 SNR readings above the 10 degree mask"));
  // p10 lies between the tenth reading (-13) and the eleventh (0).
  EXPECT_THAT(r.out, HasSubstr("p10 -1.3, p25 0.0, median 0.0"));
  EXPECT_THAT(r.out, HasSubstr("share at least -2 dB: 90.0 %, at least -10 dB: 90.0 %"));
  EXPECT_THAT(r.out, HasSubstr("0: 90.0 % -2: 0.0 %"));
  EXPECT_THAT(r.out, HasSubstr("-12: 10.0 %"));

  const std::string scene = FLEETMAP_SOURCE_DIR "/config/gnss/city_block.txtpb";
  const auto s = RunCommand({kCli, "gnss", "snr-stats", "--scene", scene});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_THAT(s.out, HasSubstr("(3 receivers, Rician K 2, NLOS sigma 10 dB): 442 epochs"));

  const auto both = RunCommand({kCli, "gnss", "snr-stats", log.string(), "--scene", scene});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.err, HasSubstr("one of them"));
  const auto missing = RunCommand({kCli, "gnss", "snr-stats", (dir_ / "none.nmea").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.nmea: cannot open"));
}

TEST_F(FleetmapCliTest, GnssDecodePrintsEpochsAsJsonLinesAndCountsBadLines) {
  const std::filesystem::path log = dir_ / "walk.nmea";
  std::ofstream(log) << "# Date: 2021-03-04\n"
                        "$GPGGA,101500.00,5230.0000,N,01322.5000,E,1,05,1.2,40.0,M,45.0,M,,*59\n"
                        "$GPGSV,1,1,02,07,45,123,41,09,12,300,*71\n"
                        "$GPGGA,101501.00,5230.0000,N,01322.5000,E,1,05,1.2,40.0,M,45.0,M,,*00\n"
                        "garbage\n";
  const auto r = RunCommand({kCli, "gnss", "decode", log.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  const auto epoch = nlohmann::json::parse(line);
  EXPECT_EQ(epoch["time"], "2021-03-04T10:15:00.000Z");
  EXPECT_NEAR(epoch["fix"]["latitude_deg"].get<double>(), 52.5, 1e-12);
  EXPECT_NEAR(epoch["fix"]["longitude_deg"].get<double>(), 13.375, 1e-12);
  EXPECT_EQ(epoch["uncertainty"]["hdop"], 1.2);
  ASSERT_EQ(epoch["satellites"].size(), 2u);
  EXPECT_EQ(epoch["satellites"][0]["constellation"], "GPS");
  EXPECT_EQ(epoch["satellites"][0]["svid"], 7);
  EXPECT_EQ(epoch["satellites"][0]["elevation_deg"], 45.0);
  EXPECT_EQ(epoch["satellites"][0]["azimuth_deg"], 123.0);
  EXPECT_EQ(epoch["satellites"][0]["snr_dbhz"], 41.0);
  EXPECT_FALSE(epoch["satellites"][1].contains("snr_dbhz"));
  EXPECT_FALSE(std::getline(lines, line)) << "the second GGA has a bad checksum: " << line;
  EXPECT_THAT(r.err, HasSubstr("NMEA, 5 lines, 2 sentences, 1 epochs; skipped: 1 bad checksums, 0 "
                               "malformed, 2 other lines"));
  // A GnssLogger log is recognised by its rows.
  const std::filesystem::path android = dir_ / "gnss_log.txt";
  std::ofstream(android) << "# Header Description:\n"
                            "Fix,GPS,37.5,-122.25,10.5,0.0,4.2,,1699400582000\n"
                            "Fix,NLP,37.6,-122.26,10.5,0.0,30,,1699400582100\n";
  const auto a = RunCommand({kCli, "gnss", "decode", android.string()});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto fix = nlohmann::json::parse(a.out);
  EXPECT_EQ(fix["time"], "2023-11-07T23:43:02.000Z");
  EXPECT_EQ(fix["fix"]["horizontal_accuracy_m"], 4.2);
  EXPECT_THAT(a.err, HasSubstr("GnssLogger, 3 lines, 1 GPS fixes"));
  const auto missing = RunCommand({kCli, "gnss", "decode", (dir_ / "none.nmea").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.nmea: cannot open"));
}

TEST_F(FleetmapCliTest, MatchPrintsJsonAndWritesTheCombinedMap) {
  const std::string out = (dir_ / "combined.fmap").string();
  const auto r = RunCommand(
      {kCli, "match", kUser, kPrior, "--method", "standard", "--nt", "3", "--json", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["verdict"], "merged");
  EXPECT_EQ(json["accepted_rank"], 2);
  EXPECT_EQ(json["tried"][0]["outcome"], "rejected_mismatch");
  EXPECT_NEAR(json["user_from_prior"]["rotation_deg"].get<double>(), -37.0, 0.5);
  const auto combined = ReadMapFile(out);
  ASSERT_TRUE(combined) << combined.error();
  EXPECT_EQ(combined->transmitters.size(), 4u);
  const auto inspect = RunCommand({kCli, "inspect", out});
  EXPECT_EQ(inspect.exit_code, 0);
  EXPECT_THAT(inspect.out, HasSubstr("transmitters: 4"));
}

// convert: text -> binary -> JSON -> binary gives the same bytes, and the
// JSON is plain JSON a script can read (field names of the .proto).
TEST_F(FleetmapCliTest, ConvertMovesAMapBetweenItsThreeForms) {
  const std::string fmap = (dir_ / "user.fmap").string();
  const std::string json = (dir_ / "user.json").string();
  const std::string again = (dir_ / "again.fmap").string();
  for (const auto& [in, out] :
       {std::pair(kUser, fmap), std::pair(fmap, json), std::pair(json, again)}) {
    const auto r = RunCommand({kCli, "convert", in, out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("wrote " + out));
  }
  std::ifstream a(fmap, std::ios::binary), b(again, std::ios::binary);
  EXPECT_TRUE(std::equal(std::istreambuf_iterator<char>(a), std::istreambuf_iterator<char>(),
                         std::istreambuf_iterator<char>(b), std::istreambuf_iterator<char>()));
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["agent_id"], "alice");
  EXPECT_EQ(j["transmitters"].size(), 3u);
  EXPECT_EQ(j["visibility"]["cells"].size(), 85u);
  EXPECT_EQ(j["visibility"]["hex_side_m"], 1.0);
  // A bad input names itself, and the output is not written.
  const auto bad =
      RunCommand({kCli, "convert", (dir_ / "none.fmap").string(), (dir_ / "out.json").string()});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("none.fmap: cannot open"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out.json"));
}

TEST_F(FleetmapCliTest, NoCheckTakesTheWrongFirstCandidate) {
  const auto r =
      RunCommand({kCli, "match", kUser, kPrior, "--method", "rotation", "--no-check", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["verdict"], "merged");
  EXPECT_EQ(json["check_stage"], false);
  EXPECT_GT(json["mismatch"]["v_ratio"].get<double>(), 0.5);
}

TEST_F(FleetmapCliTest, HumanOutputNamesVerdictAndTransform) {
  const auto r = RunCommand({kCli, "match", kUser, kPrior});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("verdict: merged"));
  EXPECT_THAT(r.out, HasSubstr("user_from_prior: rotation -37."));
}

TEST_F(FleetmapCliTest, RejectedMatchWritesNoFile) {
  const std::string out = (dir_ / "none.fmap").string();
  // V_threshold 0 and a list of one: the wrong first candidate is refused.
  const auto r = RunCommand(
      {kCli, "match", kUser, kPrior, "--v-threshold", "0", "--list-size", "1", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("verdict: rejected"));
  EXPECT_THAT(r.out, HasSubstr("no combined map written"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(FleetmapCliTest, BadInputsFailWithClearMessages) {
  const auto bad_file = dir_ / "bad.txtpb";
  std::ofstream(bad_file) << "visibility { hex_side_m: -1 }\n";
  auto r = RunCommand({kCli, "match", kUser, bad_file.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr(bad_file.string() + ": visibility.hex_side_m: value -1"));

  r = RunCommand({kCli, "inspect", (dir_ / "missing.fmap").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("missing.fmap: cannot open"));

  r = RunCommand({kCli, "match", kUser, kPrior, "--nt", "9"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("MatchingOptions.nt: value 9"));

  r = RunCommand({kCli, "match", kUser, kPrior, "--method", "magic"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("magic"));

  const auto bad_config = dir_ / "matching.txtpb";
  std::ofstream(bad_config) << "nt: 3\nlist_sise: 4\n";
  r = RunCommand({kCli, "match", kUser, kPrior, "--config", bad_config.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr(bad_config.string() + ":2:"));
}

TEST_F(FleetmapCliTest, ConfigFileIsOverriddenByFlags) {
  const auto r = RunCommand({kCli, "match", kUser, kPrior, "--config",
                             FLEETMAP_SOURCE_DIR "/config/matching-rotation.txtpb", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["method"], "rotation");
  const auto o = RunCommand({kCli, "match", kUser, kPrior, "--config",
                             FLEETMAP_SOURCE_DIR "/config/matching-rotation.txtpb", "--method",
                             "standard", "--nt", "2", "--json"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(nlohmann::json::parse(o.out)["method"], "standard");
  EXPECT_EQ(nlohmann::json::parse(o.out)["nt"], 2);
  // A boolean option of the file turned off and on by its flag pair.
  for (const char* flag : {"--no-informative-by-base-rate", "--informative-by-base-rate"}) {
    const auto b = RunCommand({kCli, "match", kUser, kPrior, "--config",
                               FLEETMAP_SOURCE_DIR "/config/matching-informative.txtpb", flag});
    EXPECT_EQ(b.exit_code, 0) << flag << ": " << b.err;
  }
  const auto bad = RunCommand({kCli, "match", kUser, kPrior, "--informative-by-base-rate=maybe"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("informative-by-base-rate"), std::string::npos) << bad.err;
}

TEST_F(FleetmapCliTest, ScenarioSummarizesAndWritesTheTrueMap) {
  const std::string out = (dir_ / "truth.fmap").string();
  const auto r =
      RunCommand({kCli, "scenario", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                  "--hex-side", "1", "--true-map", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["transmitters"].size(), 7u);
  EXPECT_EQ(json["tracks"].size(), 14u);
  const auto truth = ReadMapFile(out);
  ASSERT_TRUE(truth) << truth.error();
  EXPECT_EQ(truth->visibility.hex_side_m(), 1.0);
  EXPECT_EQ(truth->transmitters.size(), 7u);
}

TEST_F(FleetmapCliTest, ScenarioRejectsBadFiles) {
  const auto bad = dir_ / "bad.txtpb";
  std::ofstream(bad) << "name: \"x\"\nwalkable_area { x: 0 y: 0 }\n";
  const auto r = RunCommand({kCli, "scenario", bad.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr(bad.string() + ": walkable_area: 1 vertices"));
}

std::string Head(const std::filesystem::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

TEST_F(FleetmapCliTest, RenderWritesPngAndSvg) {
  const auto png = dir_ / "match.png";
  auto r = RunCommand(
      {kCli, "render", "match", kUser, kPrior, "--transmitter", "2", "-o", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("verdict: merged"));
  EXPECT_EQ(Head(png, 8), "\x89PNG\r\n\x1a\n");
  const auto svg = dir_ / "room.svg";
  r = RunCommand({kCli, "render", "scenario",
                  FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb", "--transmitter",
                  "vTx3", "-o", svg.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(Head(svg, 200), HasSubstr("<svg"));
  const auto map_png = dir_ / "map.png";
  r = RunCommand({kCli, "render", "map", kUser, "--transmitter", "2", "-o", map_png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(map_png), 1000u);
}

TEST_F(FleetmapCliTest, RenderRejectsBadArguments) {
  auto r = RunCommand({kCli, "render", "scenario",
                       FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                       "--transmitter", "vTx99", "-o", (dir_ / "x.png").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("no transmitter named \"vTx99\""));
  r = RunCommand({kCli, "render", "map", kUser, "-o", (dir_ / "no" / "dir.png").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("cannot create temporary file"));
  r = RunCommand({kCli, "render", "map", kUser});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("--output"));
  // A transmitter the map does not have would colour nothing.
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"map", kUser}, std::vector<std::string>{"match", kUser, kPrior}}) {
    std::vector<std::string> args = {kCli, "render"};
    args.insert(args.end(), command.begin(), command.end());
    for (const char* more : {"--transmitter", "99", "-o"}) args.push_back(more);
    args.push_back((dir_ / "t.png").string());
    r = RunCommand(args);
    EXPECT_NE(r.exit_code, 0) << command[0];
    EXPECT_THAT(r.err, HasSubstr(kUser + ": --transmitter: no transmitter with id 99"))
        << command[0];
    EXPECT_FALSE(std::filesystem::exists(dir_ / "t.png")) << command[0];
  }
}

// Numbers out of range end the command before it does anything, naming the
// flag, the value and what it must be.
TEST_F(FleetmapCliTest, NumbersOutOfRangeAreRefusedWithTheirValue) {
  const std::string scenario = FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb";
  const std::string out = (dir_ / "out").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"eval", "--seed", "-3", "-o", out}, "--seed: value -3 is not a seed"},
      {{"eval", "--seed", "1.5", "-o", out}, "--seed: value 1.5 is not a seed"},
      {{"slam", scenario, "--track", "1", "--seed", "-1", "-o", out},
       "--seed: value -1 is not a seed"},
      {{"simulate", scenario, "--track", "1", "--seed", "18446744073709551616"},
       "--seed: value 18446744073709551616 is not a seed"},
      {{"fleet", "--seed", "-1", "-o", out}, "--seed: value -1 is not a seed"},
      {{"fleet", "--timeout", "0", "-o", out}, "--timeout: value 0 must be > 0"},
      {{"scenario", scenario, "--hex-side", "-1"}, "--hex-side: value -1 must be > 0"},
      {{"render", "scenario", scenario, "--hex-side", "0", "-o", out + ".png"},
       "--hex-side: value 0 must be > 0"},
      {{"inspect", kUser, "--reliable-std", "0"}, "--reliable-std: value 0 must be > 0"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> command = {kCli};
    command.insert(command.end(), args.begin(), args.end());
    const auto r = RunCommand(command);
    EXPECT_NE(r.exit_code, 0) << fmt::format("{}", fmt::join(args, " "));
    EXPECT_THAT(r.err, HasSubstr(message)) << fmt::format("{}", fmt::join(args, " "));
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  // The largest seed is a seed.
  const auto r =
      RunCommand({kCli, "simulate", scenario, "--track", "13", "--seed", "18446744073709551615"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(FleetmapCliTest, SimulatePrintsOneJsonLinePerEpoch) {
  const auto r =
      RunCommand({kCli, "simulate", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                  "--track", "13", "--seed", "3", "--truth"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int epochs = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["components"].size(), j["truth"]["visible"].size());
    ++epochs;
  }
  EXPECT_EQ(epochs, 44);
  const auto bad =
      RunCommand({kCli, "simulate", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                  "--track", "99"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("no track with id 99"));
  const auto noise =
      RunCommand({kCli, "simulate", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                  "--track", "1", "--toa-std", "-1"});
  EXPECT_NE(noise.exit_code, 0);
  EXPECT_THAT(noise.err, HasSubstr("SimulationOptions.toa_std_m: value -1"));
}

// A seed names one run in every process: agents, fleetmap slam and fleetmap
// eval build the same maps (a generator salted per process would not).
TEST_F(FleetmapCliTest, SlamBuildsTheSameMapInTwoProcesses) {
  std::vector<std::string> maps;
  for (const char* name : {"first", "second"}) {
    const auto out = dir_ / name;
    const auto r =
        RunCommand({kCli, "slam", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                    "--track", "13", "--seed", "4", "-o", out.string()},
                   300);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    maps.push_back(Head(out / "track13_hex1.fmap", 1 << 24));
  }
  EXPECT_FALSE(maps[0].empty());
  EXPECT_TRUE(maps[0] == maps[1]) << "maps of " << maps[0].size() << " and " << maps[1].size()
                                  << " bytes differ";
}

// The sensors' noise and the filter's settings are options of the run: each
// flag reaches the map (a different map from the default run's), and bad
// values are refused naming the flag or field and the value.
TEST_F(FleetmapCliTest, SlamTakesTheSensorsAndTheFiltersSettings) {
  const char* const kRoom = FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb";
  const auto slam = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {kCli, "slam", kRoom, "--track", "13", "--seed", "4"};
    args.push_back("-o");
    args.push_back((dir_ / name).string());
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCommand(args, 300);
  };
  const auto base = slam("base", {});
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const std::string base_map = Head(dir_ / "base" / "track13_hex1.fmap", 1 << 24);
  ASSERT_FALSE(base_map.empty());
  const std::vector<std::vector<std::string>> variants = {{"--toa-std", "0.05"},
                                                          {"--aoa-std", "0.02"},
                                                          {"--speed-std", "0.02"},
                                                          {"--heading-std", "0.01"},
                                                          {"--filter-toa-std", "0.2"},
                                                          {"--filter-aoa-std", "0.07"},
                                                          {"--filter-speed-std", "0.1"},
                                                          {"--filter-heading-std", "0.03"},
                                                          {"--user-particles", "40"},
                                                          {"--transmitter-particles", "150"},
                                                          {"--transmitter-particles-per-m", "40"}};
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string name = "v" + std::to_string(i);
    const auto r = slam(name, variants[i]);
    ASSERT_EQ(r.exit_code, 0) << variants[i][0] << ": " << r.err;
    EXPECT_NE(Head(dir_ / name / "track13_hex1.fmap", 1 << 24), base_map)
        << variants[i][0] << " did not change the map";
  }
  const auto negative = slam("bad", {"--toa-std", "-1"});
  EXPECT_NE(negative.exit_code, 0);
  EXPECT_THAT(negative.err, HasSubstr("SimulationOptions.toa_std_m: value -1"));
  const auto zero = slam("bad", {"--filter-aoa-std", "0"});
  EXPECT_NE(zero.exit_code, 0);
  EXPECT_THAT(zero.err, HasSubstr("--filter-aoa-std: value 0 must be > 0"));
  const auto few = slam("bad", {"--transmitter-particles", "10"});
  EXPECT_NE(few.exit_code, 0);
  EXPECT_THAT(few.err, HasSubstr("--transmitter-particles: value 10 must be >= 30"));
  const auto capped =
      slam("bad", {"--transmitter-particles-per-m", "40", "--max-transmitter-particles", "50"});
  EXPECT_NE(capped.exit_code, 0);
  EXPECT_THAT(capped.err, HasSubstr("max_transmitter_particles: value 50"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad"));
}

TEST_F(FleetmapCliTest, SlamWritesMapsPerHexSizeAndTheTruthBeside) {
  const auto out = dir_ / "slam";
  const auto r =
      RunCommand({kCli, "slam", FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb",
                  "--track", "10", "--seed", "2", "-o", out.string()},
                 300);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Errors against the truth, per transmitter and on average.
  EXPECT_THAT(r.out, HasSubstr("transmitter 0 (Tx0): "));
  EXPECT_THAT(r.out, HasSubstr("mean transmitter error "));
  for (const char* side : {"2", "1", "0.5"}) {
    EXPECT_TRUE(std::filesystem::exists(out / ("track10_hex" + std::string(side) + ".fmap")))
        << side;
  }
  const auto map = ReadMapFile(out / "track10_hex1.fmap");
  ASSERT_TRUE(map) << map.error();
  proto::MapTruth truth;
  ASSERT_TRUE(ReadTextProtoFile(out / "track10.truth.txtpb", truth));
  const Rigid2d world_from_map(
      truth.world_from_map_rotation_rad(),
      {truth.world_from_map_translation_m().x(), truth.world_from_map_translation_m().y()});
  // Tx0 (id 0) is at (8, 8) in the world; the stored map is moved at random.
  const Transmitter* tx0 = map->FindTransmitter(0);
  ASSERT_NE(tx0, nullptr);
  EXPECT_GT((tx0->position - Eigen::Vector2d(8, 8)).norm(), 2.0);
  EXPECT_LT((world_from_map * tx0->position - Eigen::Vector2d(8, 8)).norm(), 2.0);
}

// The comma-separated fields of a CSV line after its leading quoted name.
std::vector<std::string> FieldsAfterQuotedName(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line.substr(line.rfind('"') + 2));
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  return fields;
}

// The shipped room's text with its tracks replaced by `tracks`; without
// its thesis_room line where `thesis_room` is false.
std::string RoomWithTracks(const std::string& tracks, bool thesis_room) {
  std::ifstream room(FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb");
  std::string text, line;
  bool had_thesis_room = false;
  while (std::getline(room, line)) {
    if (line.rfind("tracks", 0) == 0 || line.rfind("  waypoints", 0) == 0) continue;
    if (line.rfind("thesis_room: true", 0) == 0) {
      had_thesis_room = true;
      if (!thesis_room) continue;
    }
    text += line + "\n";
  }
  EXPECT_TRUE(had_thesis_room);
  return text + tracks;
}

// The thesis' rows stand beside ours only where the scenario is its room:
// the same room without thesis_room gets none, in the tables and the CSV.
TEST_F(FleetmapCliTest, EvalShowsTheThesisRowsOnlyForTheThesisRoom) {
  const auto scenario = dir_ / "not_the_thesis_room.txtpb";
  std::ofstream(scenario) << RoomWithTracks(
      "tracks { id: 1 waypoints { x: 2 y: 2 } waypoints { x: 14 y: 2 } }\n", false);
  const auto out = dir_ / "eval";
  const auto r = RunCommand({kCli, "eval", "--scenario", scenario.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("this scenario is not the thesis' room"));
  EXPECT_THAT(r.out, Not(HasSubstr("80/102")));
  for (const char* name : {"table_4_1.csv", "table_4_2.csv"}) {
    std::ifstream csv(out / name);
    std::string line;
    std::getline(csv, line);
    int rows = 0;
    while (std::getline(csv, line)) {
      const std::vector<std::string> fields = FieldsAfterQuotedName(line);
      ASSERT_EQ(fields.size(), 11u) << line;
      EXPECT_EQ(fields[8], "") << name << ": " << line;
      EXPECT_EQ(fields[9], "") << name << ": " << line;
      ++rows;
    }
    EXPECT_GT(rows, 0) << name;
  }
}

// The whole protocol on a small scenario: the room with two of its tracks,
// so three maps (two SLAM maps and the truth) and three pairs.
TEST_F(FleetmapCliTest, EvalWritesBothTablesForAScenario) {
  std::string line;
  const std::string text = RoomWithTracks(
      "tracks { id: 1 waypoints { x: 2 y: 2 } waypoints { x: 14 y: 2 } waypoints { x: 14 y: 9 } "
      "}\n"
      "tracks { id: 2 waypoints { x: 2 y: 14 } waypoints { x: 2 y: 3 } waypoints { x: 9 y: 3 } }\n",
      /*thesis_room=*/true);
  const auto scenario = dir_ / "small.txtpb";
  std::ofstream(scenario) << text;
  // The candidates are written beside the tables, so need a directory.
  const auto no_out = RunCommand({kCli, "eval", "--scenario", scenario.string(), "--candidates"});
  EXPECT_NE(no_out.exit_code, 0);
  EXPECT_THAT(no_out.err, HasSubstr("--out"));
  const auto out = dir_ / "eval";
  const auto r = RunCommand(
      {kCli, "eval", "--scenario", scenario.string(), "-o", out.string(), "--candidates"}, 300);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("map  3/3: truth"));
  EXPECT_THAT(r.out, HasSubstr("3 maps (2 tracks and the true map), 3 pairs"));
  // Every table names the command that made it, -o left out.
  EXPECT_THAT(Head(out / "table_4_1.md", 1000), HasSubstr("Made by `fleetmap eval --scenario " +
                                                          scenario.string() + " --candidates`."));
  for (const char* name :
       {"table_4_1.md", "table_4_2.md", "table_4_1.csv", "table_4_2.csv", "failure_reasons.md",
        "evidence_bound.md", "evidence_bound.csv", "fig_4_7.md", "fig_4_7.csv", "fig_4_8.md",
        "fig_4_8.csv", "wrong_merges.md", "maps.md", "maps.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  }
  for (const char* name : {"fig_4_7.png", "fig_4_8.png"}) {
    EXPECT_EQ(Head(out / name, 8), "\x89PNG\r\n\x1a\n") << name;
  }
  EXPECT_THAT(r.out, HasSubstr("microseconds per candidate"));
  // Fig. 4.8: one timing per map and hexagon size, each map's hexagons counted.
  std::ifstream fig48(out / "fig_4_8.csv");
  std::getline(fig48, line);
  EXPECT_EQ(line, "map,hex_side_m,n_hex,transmitters,us_per_candidate");
  int timings = 0;
  while (std::getline(fig48, line)) {
    const std::vector<std::string> fields = FieldsAfterQuotedName(line);
    ASSERT_EQ(fields.size(), 4u) << line;
    EXPECT_GT(std::stoi(fields[1]), 0) << line;
    EXPECT_GT(std::stod(fields[3]), 0.0) << line;
    ++timings;
  }
  EXPECT_EQ(timings, 9);  // 3 maps x 3 hexagon sides
  // Every row of Table 4.1 accounts for the three pairs.
  std::ifstream csv(out / "table_4_1.csv");
  std::getline(csv, line);  // header
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> fields = FieldsAfterQuotedName(line);
    ASSERT_EQ(fields.size(), 11u) << line;
    EXPECT_EQ(std::stoi(fields[4]) + std::stoi(fields[7]), 3) << line;  // total + excluded
    // Merged right: successes less those of rejecting; none without the
    // check stage, which always merges.
    EXPECT_LE(std::stoi(fields[10]), std::stoi(fields[2])) << line;
    if (fields[1] == "false") {
      EXPECT_EQ(fields[10], fields[2]) << line;
    }
    // The thesis' own row beside ours (Table 4.1: 80 of 102 for NT = 3 + check).
    if (line.starts_with("\"Standard, NT = 3 + Check stage\"")) {
      EXPECT_EQ(fields[8], "80") << line;
      EXPECT_EQ(fields[9], "102") << line;
    }
    EXPECT_LE(std::stoi(fields[8]), std::stoi(fields[9])) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 8);
  // The SLAM maps' errors: one line per track (not the true map), the
  // reliable transmitters among all, the mean no more than the worst.
  std::ifstream maps_csv(out / "maps.csv");
  std::getline(maps_csv, line);
  EXPECT_EQ(line, "map,transmitters,reliable,mean_error_m,worst_error_m,off,hexagons");
  rows = 0;
  while (std::getline(maps_csv, line)) {
    ASSERT_EQ(line.rfind("\"track 0", 0), 0u) << line;
    std::stringstream ss(line.substr(line.find("\",") + 2));
    std::vector<std::string> f;
    for (std::string field; std::getline(ss, field, ',');) f.push_back(field);
    ASSERT_EQ(f.size(), 6u) << line;
    EXPECT_GE(std::stoi(f[0]), std::stoi(f[1])) << line;
    EXPECT_GT(std::stoi(f[1]), 0) << line;
    EXPECT_LE(std::stod(f[2]), std::stod(f[3])) << line;
    EXPECT_LE(std::stoi(f[4]), std::stoi(f[1])) << line;
    EXPECT_THAT(f[5], HasSubstr("; 1 m: ")) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  // The evidence bound of every check-stage row (4 of Table 4.1, 9 of 4.2):
  // each counted pair is either within the bound or one where the plain
  // method was right and the evidence ambiguous.
  std::ifstream bound(out / "evidence_bound.csv");
  std::getline(bound, line);
  EXPECT_EQ(line,
            "method,hex_side_m,successful,total,success_rate,wrong_merges,ambiguous_right,"
            "evidence_bound,evidence_bound_rate,evidence_bound_unassociated");
  rows = 0;
  while (std::getline(bound, line)) {
    const std::vector<std::string> f = FieldsAfterQuotedName(line);
    ASSERT_EQ(f.size(), 9u) << line;
    EXPECT_EQ(std::stoi(f[5]) + std::stoi(f[6]), std::stoi(f[2])) << line;
    // Counting more evidence can move a pair either way, within the pairs.
    EXPECT_LE(std::stoi(f[8]), std::stoi(f[2])) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 13);
  // --candidates: a line per pair of every check-stage row (Table 4.2's rows
  // at 1 m are Table 4.1's, written once) that the plain method did not
  // exclude, each with the plain method's candidates as the bound saw them.
  std::map<std::string, int> pairs_of_row;
  bound.clear();
  bound.seekg(0);
  std::getline(bound, line);
  while (std::getline(bound, line)) {
    const std::vector<std::string> f = FieldsAfterQuotedName(line);
    pairs_of_row[line.substr(0, line.find("\",")) + f[0]] = std::stoi(f[2]);
  }
  int expected_lines = 0;
  for (const auto& [row, pairs] : pairs_of_row) expected_lines += pairs;
  std::ifstream jsonl(out / "candidates.jsonl");
  int lines = 0;
  while (std::getline(jsonl, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const nlohmann::json& c = j["candidates"];
    const std::size_t n = c.size();
    ASSERT_EQ(j["apart_m"].size(), n * n) << line;
    // The transforms and the prior's positions recorded give apart_m again.
    std::vector<Rigid2d> transforms;
    for (const nlohmann::json& candidate : c) {
      const nlohmann::json& t = candidate["user_from_prior"];
      ASSERT_EQ(t.size(), 3u) << line;
      transforms.emplace_back(t[0].get<double>(),
                              Eigen::Vector2d(t[1].get<double>(), t[2].get<double>()));
    }
    std::vector<Eigen::Vector2d> positions;
    for (const nlohmann::json& q : j["prior_positions"]) {
      positions.emplace_back(q[0].get<double>(), q[1].get<double>());
    }
    ASSERT_FALSE(positions.empty()) << line;
    for (std::size_t a = 0; a < n; ++a) {
      EXPECT_EQ(j["apart_m"][a * n + a].get<double>(), 0.0);
      for (std::size_t b = 0; b < a; ++b) {
        EXPECT_NEAR(j["apart_m"][a * n + b].get<double>(), j["apart_m"][b * n + a].get<double>(),
                    1e-9);
        double farthest = 0.0;
        for (const Eigen::Vector2d& q : positions) {
          farthest = std::max(farthest, (transforms[a] * q - transforms[b] * q).norm());
        }
        EXPECT_NEAR(j["apart_m"][a * n + b].get<double>(), farthest, 1e-9) << line;
      }
      EXPECT_GE(c[a]["compared"].get<int>(), c[a]["informative"].get<int>()) << line;
      EXPECT_GE(c[a]["informative"].get<int>(), c[a]["marked"].get<int>()) << line;
      EXPECT_GE(c[a]["rotation_error_deg"].get<double>(), 0.0);
    }
    if (j["accepted"].is_null()) {
      EXPECT_FALSE(j["wrong_merge"].get<bool>()) << line;
    } else {
      const auto k = j["accepted"].get<std::size_t>();
      ASSERT_LT(k, n) << line;
      EXPECT_EQ(c[k]["right"].get<bool>(), !j["wrong_merge"].get<bool>()) << line;
    }
    ++lines;
  }
  EXPECT_EQ(lines, expected_lines);
  EXPECT_GT(lines, 0);
  // The Markdown table says, per row, how many hexagons the right candidates
  // of the ambiguous pairs compared: "median (lo–hi)", or "–" for none.
  std::ifstream bound_md(out / "evidence_bound.md");
  int md_rows = 0;
  while (std::getline(bound_md, line)) {
    if (!line.starts_with("| Rotation") && !line.starts_with("| Standard")) continue;
    std::vector<std::string> cells;
    for (std::size_t from = 1, to; (to = line.find(" |", from)) != std::string::npos;
         from = to + 2) {
      cells.push_back(line.substr(from + 1, to - from - 1));
    }
    ASSERT_EQ(cells.size(), 9u) << line;
    EXPECT_EQ(cells[4] == "0", cells[5] == "–") << line;
    if (cells[4] != "0") {
      EXPECT_THAT(cells[5], ::testing::MatchesRegex("[0-9]+ \\([0-9]+–[0-9]+\\)"));
    }
    ++md_rows;
  }
  EXPECT_EQ(md_rows, 13);
  // wrong_merges.md lists every wrong merge of the check-stage rows once:
  // Table 4.1's at 1 m and Table 4.2's at 2 m and 0.5 m.
  int wrong = 0;
  for (const char* table : {"table_4_1.csv", "table_4_2.csv"}) {
    std::ifstream in(out / table);
    std::getline(in, line);
    while (std::getline(in, line)) {
      const std::vector<std::string> f = FieldsAfterQuotedName(line);
      if (f[1] == "true" && (std::string(table) == "table_4_1.csv" || f[0] != "1")) {
        wrong += std::stoi(f[6]);
      }
    }
  }
  std::ifstream wrong_md(out / "wrong_merges.md");
  int listed = 0;
  while (std::getline(wrong_md, line)) {
    if (!line.starts_with("| Rotation") && !line.starts_with("| Standard")) continue;
    EXPECT_THAT(line, ::testing::MatchesRegex(".*\\| [0-9]+ \\| [0-9.]+° \\| [0-9.]+ m \\| .*"));
    ++listed;
  }
  EXPECT_EQ(listed, wrong);
}

}  // namespace
}  // namespace fleetmap
