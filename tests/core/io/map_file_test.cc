#include "core/io/map_file.h"

#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/atomic_file.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class MapFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(17);
    map_ = testing::RandomWorldMap(rng, 4, 10.0, 2.0, 6.0, 0.5);
    map_.revision = 42;
    map_.creation_time_unix_ns = 1765584000123456789;
    map_.transmitters[0].kind = TransmitterKind::kPhysical;
    map_.transmitters[1].kind = TransmitterKind::kVirtual;
    map_.transmitters[1].clock_offset_m = 3.25;
    map_.transmitters[2].particles = {{{1.0, 2.0}, 0.25}, {{1.5, 2.5}, 0.75}};
  }
  static void ExpectSameMap(const HybridMap& a, const HybridMap& b) {
    EXPECT_EQ(ToProto(a).SerializeAsString(), ToProto(b).SerializeAsString());
  }
  std::filesystem::path Path(const std::string& name) const { return dir_ / name; }
  static std::string Contents(const std::filesystem::path& p) { return *ReadWholeFile(p); }
  static void Put(const std::filesystem::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
  }

  testing::ScopedTempDir dir_;
  HybridMap map_;
};

TEST_F(MapFileTest, BinaryAndTextRoundTrip) {
  for (const std::string name : {"map.fmap", "map.txtpb", "map.json"}) {
    ASSERT_TRUE(WriteMapFile(map_, Path(name)));
    const Result<HybridMap> back = ReadMapFile(Path(name));
    ASSERT_TRUE(back) << back.error();
    ExpectSameMap(*back, map_);
    EXPECT_EQ(back->visibility, map_.visibility);
    EXPECT_EQ(back->transmitters[1].clock_offset_m, 3.25);
    EXPECT_FALSE(back->transmitters[0].clock_offset_m.has_value());
  }
  EXPECT_THAT(Contents(Path("map.fmap")), StartsWith("FLEETMAP"));
  // JSON: the .proto's field names, 64-bit integers as strings, and fields
  // at their default written too.
  const std::string json = Contents(Path("map.json"));
  EXPECT_THAT(json, HasSubstr("\"hex_side_m\": 0.5"));
  EXPECT_THAT(json, HasSubstr("\"revision\": \"42\""));
  EXPECT_THAT(json, HasSubstr("\"creation_time_unix_ns\": \"1765584000123456789\""));
  EXPECT_THAT(json, HasSubstr("\"not_seen\": ["));
}

TEST_F(MapFileTest, JsonErrorsNameTheFileAndTheValidationRulesApply) {
  Put(Path("bad.json"), "{\"frame_id\": \"a\", \"visibility\": {\"hex_side_m\": }}");
  EXPECT_THAT(ReadMapFile(Path("bad.json")).error(),
              StartsWith(Path("bad.json").string() + ": not a HybridMap in JSON: "));
  Put(Path("unknown.json"), "{\"frame_id\": \"a\", \"colour\": 3}");
  const std::string unknown = ReadMapFile(Path("unknown.json")).error();
  EXPECT_THAT(unknown, StartsWith(Path("unknown.json").string() + ": "));
  EXPECT_THAT(unknown, HasSubstr("colour"));
  // Well-formed JSON of an invalid map: the same rule as every form.
  Put(Path("invalid.json"), "{\"visibility\": {\"hex_side_m\": -1}}");
  EXPECT_EQ(
      ReadMapFile(Path("invalid.json")).error(),
      Path("invalid.json").string() + ": visibility.hex_side_m: value -1 must be finite and > 0");
}

TEST_F(MapFileTest, EqualMapsSerializeEqually) {
  // Cells inserted in another order serialize the same.
  HybridMap shuffled = map_;
  shuffled.visibility = VisibilityMap(map_.visibility.hex_side_m());
  const auto& cells = map_.visibility.cells();
  for (auto it = cells.rbegin(); it != cells.rend(); ++it) {
    for (const TxCounters& t : it->counters)
      shuffled.visibility.Add(it->cell, t.id, t.seen, t.not_seen);
  }
  EXPECT_EQ(EncodeMapFile(ToProto(shuffled)), EncodeMapFile(ToProto(map_)));
}

TEST_F(MapFileTest, TruncatedFileIsRejectedWithItsName) {
  ASSERT_TRUE(WriteMapFile(map_, Path("map.fmap")));
  const std::string full = Contents(Path("map.fmap"));
  for (const std::size_t size : {std::size_t{10}, full.size() / 2, full.size() - 1}) {
    Put(Path("cut.fmap"), full.substr(0, size));
    const auto r = ReadMapFile(Path("cut.fmap"));
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), StartsWith(Path("cut.fmap").string() + ": truncated"));
  }
}

TEST_F(MapFileTest, CorruptTrailingAndFutureFilesAreRejected) {
  ASSERT_TRUE(WriteMapFile(map_, Path("map.fmap")));
  std::string bytes = Contents(Path("map.fmap"));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  Put(Path("flip.fmap"), flipped);
  EXPECT_THAT(ReadMapFile(Path("flip.fmap")).error(), HasSubstr("corrupt: CRC-32"));
  Put(Path("tail.fmap"), bytes + "x");
  EXPECT_THAT(ReadMapFile(Path("tail.fmap")).error(), HasSubstr("trailing bytes"));
  std::string future = bytes;
  future[8] = 9;
  Put(Path("future.fmap"), future);
  EXPECT_THAT(ReadMapFile(Path("future.fmap")).error(), HasSubstr("format version 9"));
  Put(Path("noise.fmap"), "\x01\x02garbage");
  EXPECT_THAT(ReadMapFile(Path("noise.fmap")).error(), HasSubstr("not a fleetmap map file"));
  EXPECT_THAT(ReadMapFile(Path("missing.fmap")).error(), HasSubstr("cannot open"));
}

TEST_F(MapFileTest, TextSyntaxErrorsAndUnknownFieldsNameLineAndColumn) {
  Put(Path("bad.txtpb"), "frame_id: \"a\"\nvisibility { hex_side_m: }\n");
  EXPECT_THAT(ReadMapFile(Path("bad.txtpb")).error(),
              StartsWith(Path("bad.txtpb").string() + ":2:"));
  Put(Path("unknown.txtpb"), "frame_id: \"a\"\ncolour: 3\n");
  EXPECT_THAT(ReadMapFile(Path("unknown.txtpb")).error(), HasSubstr("colour"));
}

struct Corruption {
  std::string name;
  std::function<void(proto::HybridMap&)> apply;
  std::string expected;
};
void PrintTo(const Corruption& c, std::ostream* os) { *os << c.name; }

class MapValidationTest : public MapFileTest, public ::testing::WithParamInterface<Corruption> {};

TEST_P(MapValidationTest, InvalidContentIsRejectedNamingFieldAndValue) {
  proto::HybridMap message = ToProto(map_);
  GetParam().apply(message);
  // Through a file, binary: the error starts with the file name.
  const auto path = Path("invalid.fmap");
  ASSERT_TRUE(WriteFileAtomically(path, EncodeMapFile(message)));
  const Result<HybridMap> r = ReadMapFile(path);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error(), StartsWith(path.string() + ": "));
  EXPECT_THAT(r.error(), HasSubstr(GetParam().expected));
}

INSTANTIATE_TEST_SUITE_P(
    EveryRule, MapValidationTest,
    ::testing::Values(
        Corruption{
            "NaNPosition",
            [](proto::HybridMap& m) { m.mutable_transmitters(1)->mutable_position()->set_x(NAN); },
            "transmitters[1].position.x: value nan is not finite"},
        Corruption{"NegativeCounter",
                   [](proto::HybridMap& m) {
                     m.mutable_visibility()->mutable_cells(3)->set_seen(0, -1.0);
                   },
                   "visibility.cells[3].seen[0]: value -1 is negative"},
        Corruption{"InfiniteCounter",
                   [](proto::HybridMap& m) {
                     m.mutable_visibility()->mutable_cells(2)->set_not_seen(1, INFINITY);
                   },
                   "visibility.cells[2].not_seen[1]: value inf is not finite"},
        Corruption{"UnknownTransmitterId",
                   [](proto::HybridMap& m) {
                     m.mutable_visibility()->mutable_cells(0)->set_transmitter_ids(0, 999);
                   },
                   "visibility.cells[0].transmitter_ids[0]: value 999 is not the id of any"},
        // Cells after the first with the same transmitter list skip the id
        // checks (map_file.cc): a later cell whose list differs is checked.
        Corruption{"UnknownTransmitterIdInALaterCell",
                   [](proto::HybridMap& m) {
                     m.mutable_visibility()->mutable_cells(7)->set_transmitter_ids(3, 999);
                   },
                   "visibility.cells[7].transmitter_ids[3]: value 999 is not the id of any"},
        Corruption{"TransmitterTwiceInALaterCell",
                   [](proto::HybridMap& m) {
                     auto* c = m.mutable_visibility()->mutable_cells(7);
                     c->set_transmitter_ids(3, c->transmitter_ids(0));
                   },
                   "visibility.cells[7].transmitter_ids[3]: value 1 appears twice in the cell"},
        Corruption{"DuplicateCell",
                   [](proto::HybridMap& m) {
                     *m.mutable_visibility()->add_cells() = m.visibility().cells(4);
                   },
                   "duplicates visibility.cells[4]"},
        Corruption{"ZeroSide",
                   [](proto::HybridMap& m) { m.mutable_visibility()->set_hex_side_m(0); },
                   "visibility.hex_side_m: value 0 must be finite and > 0"},
        Corruption{"NegativeSide",
                   [](proto::HybridMap& m) { m.mutable_visibility()->set_hex_side_m(-2); },
                   "visibility.hex_side_m: value -2"},
        Corruption{
            "DuplicateTransmitterId",
            [](proto::HybridMap& m) { m.mutable_transmitters(3)->set_id(m.transmitters(0).id()); },
            "transmitters[3].id: value 1 duplicates transmitters[0].id"},
        Corruption{
            "UnequalCounterArrays",
            [](proto::HybridMap& m) { m.mutable_visibility()->mutable_cells(5)->add_seen(1.0); },
            "visibility.cells[5]: 4 transmitter_ids but 5 seen and 4 not_seen"},
        Corruption{"TransmitterTwiceInCell",
                   [](proto::HybridMap& m) {
                     auto* c = m.mutable_visibility()->mutable_cells(1);
                     c->set_transmitter_ids(1, c->transmitter_ids(0));
                   },
                   "appears twice in the cell"},
        Corruption{"UnknownKind",
                   [](proto::HybridMap& m) {
                     m.mutable_transmitters(0)->set_kind(static_cast<proto::TransmitterKind>(7));
                   },
                   "transmitters[0].kind: value 7 is not a TransmitterKind"},
        Corruption{
            "NotPositiveSemiDefinite",
            [](proto::HybridMap& m) {
              m.mutable_transmitters(2)->mutable_covariance()->set_xy(5.0);
            },
            "transmitters[2].covariance: (xx 0.01, xy 5, yy 0.01) is not positive semi-definite"},
        Corruption{"NegativeVariance",
                   [](proto::HybridMap& m) {
                     m.mutable_transmitters(2)->mutable_covariance()->set_yy(-1);
                   },
                   "is not positive semi-definite"},
        Corruption{"NaNClockOffset",
                   [](proto::HybridMap& m) { m.mutable_transmitters(0)->set_clock_offset_m(NAN); },
                   "transmitters[0].clock_offset_m: value nan is not finite"},
        Corruption{"NegativeParticleWeight",
                   [](proto::HybridMap& m) {
                     m.mutable_transmitters(2)->mutable_particles(1)->set_weight(-1);
                   },
                   "transmitters[2].particles[1].weight: value -1 is negative"},
        Corruption{"ZeroParticleWeights",
                   [](proto::HybridMap& m) {
                     for (auto& p : *m.mutable_transmitters(2)->mutable_particles())
                       p.set_weight(0);
                   },
                   "transmitters[2].particles: weights sum to 0"},
        Corruption{"NaNParticle",
                   [](proto::HybridMap& m) {
                     m.mutable_transmitters(2)->mutable_particles(0)->set_y(NAN);
                   },
                   "transmitters[2].particles[0].y: value nan is not finite"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST_F(MapFileTest, ExistingFileSurvivesAFailedWrite) {
  ASSERT_TRUE(WriteMapFile(map_, Path("keep.fmap")));
  const std::string before = Contents(Path("keep.fmap"));
  HybridMap bigger = map_;
  for (int q = 0; q < 2000; ++q) bigger.visibility.Add({q, 500}, bigger.transmitters[0].id, 1, 0);
  // Make the write fail half way: a file size limit below the new map's size.
  struct rlimit old_limit;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = old_limit;
  limit.rlim_cur = before.size() + 100;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  const Status status = WriteMapFile(bigger, Path("keep.fmap"));
  setrlimit(RLIMIT_FSIZE, &old_limit);
  signal(SIGXFSZ, old_handler);
  ASSERT_FALSE(status);
  EXPECT_THAT(status.error(), HasSubstr("write failed"));
  EXPECT_EQ(Contents(Path("keep.fmap")), before);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_.path()))
    files += entry.exists();
  EXPECT_EQ(files, 1) << "the temporary file was left behind";
}

TEST_F(MapFileTest, WriteIntoMissingDirectoryFailsWithItsName) {
  const Status s = WriteMapFile(map_, dir_ / "no" / "such" / "map.fmap");
  ASSERT_FALSE(s);
  EXPECT_THAT(s.error(), HasSubstr("cannot create temporary file"));
}

TEST_F(MapFileTest, ShippedExamplesAreValid) {
  for (const auto& name : {"user.txtpb", "prior.txtpb"}) {
    const auto r =
        ReadMapFile(std::filesystem::path(FLEETMAP_SOURCE_DIR) / "examples/fig3_6" / name);
    EXPECT_TRUE(r) << r.error();
  }
}

}  // namespace
}  // namespace fleetmap
