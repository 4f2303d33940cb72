// fleetmap gnss decode LOG: the epochs of an NMEA 0183 log as JSON lines
// (docs/gnss.md), so that users can check what was read. fleetmap gnss eval
// SCENE: the mapper on a simulated scene, its accuracy against the truth.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/gnss/gnss_logger.h"
#include "core/gnss/nmea.h"
#include "core/io/atomic_file.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/gnss_scene.h"
#include "tools/commands.h"

namespace fleetmap::tools {
namespace {

using gnss::GnssEpoch;

template <typename T>
void Put(nlohmann::json& j, const char* key, const std::optional<T>& v) {
  if (v) j[key] = *v;
}

nlohmann::json EpochJson(const GnssEpoch& e) {
  nlohmann::json j;
  if (const std::string t = e.TimeString(); !t.empty()) j["time"] = t;
  Put(j, "unix_time_s", e.UnixTime());
  if (e.fix) {
    nlohmann::json fix;
    fix["latitude_deg"] = e.fix->latitude_deg;
    fix["longitude_deg"] = e.fix->longitude_deg;
    Put(fix, "altitude_msl_m", e.fix->altitude_msl_m);
    Put(fix, "geoid_separation_m", e.fix->geoid_separation_m);
    Put(fix, "altitude_ellipsoid_m", e.fix->altitude_ellipsoid_m);
    fix["quality"] = e.fix->quality;
    Put(fix, "satellites_used", e.fix->satellites_used);
    Put(fix, "horizontal_accuracy_m", e.fix->horizontal_accuracy_m);
    j["fix"] = fix;
  }
  nlohmann::json uncertainty = nlohmann::json::object();
  Put(uncertainty, "hdop", e.hdop);
  Put(uncertainty, "pdop", e.pdop);
  Put(uncertainty, "vdop", e.vdop);
  if (e.gst) {
    nlohmann::json gst = nlohmann::json::object();
    Put(gst, "rms_m", e.gst->rms_m);
    Put(gst, "semi_major_m", e.gst->semi_major_m);
    Put(gst, "semi_minor_m", e.gst->semi_minor_m);
    Put(gst, "orientation_deg", e.gst->orientation_deg);
    Put(gst, "sigma_latitude_m", e.gst->sigma_latitude_m);
    Put(gst, "sigma_longitude_m", e.gst->sigma_longitude_m);
    Put(gst, "sigma_altitude_m", e.gst->sigma_altitude_m);
    uncertainty["gst"] = gst;
  }
  if (!uncertainty.empty()) j["uncertainty"] = uncertainty;
  nlohmann::json sats = nlohmann::json::array();
  for (const gnss::SatelliteInView& s : e.satellites) {
    nlohmann::json o;
    o["constellation"] = gnss::ConstellationName(s.constellation);
    o["svid"] = s.svid;
    o["talker"] = s.talker;
    o["nmea_id"] = s.nmea_id;
    if (s.signal_id != 0) o["signal_id"] = s.signal_id;
    Put(o, "elevation_deg", s.elevation_deg);
    Put(o, "azimuth_deg", s.azimuth_deg);
    Put(o, "snr_dbhz", s.snr_dbhz);
    Put(o, "carrier_frequency_hz", s.carrier_frequency_hz);
    sats.push_back(o);
  }
  j["satellites"] = sats;
  return j;
}

// Feeds every line to the decoder (NmeaDecoder or GnssLoggerDecoder) and
// prints the epochs as they complete; false on a read error.
template <typename Decoder>
bool DecodeLines(std::istream& in, Decoder& decoder, std::int64_t& epochs) {
  const auto flush = [&] {
    for (const GnssEpoch& e : decoder.TakeEpochs()) {
      std::cout << EpochJson(e).dump() << "\n";
      ++epochs;
    }
  };
  std::string line;
  while (std::getline(in, line)) {
    decoder.AddLine(line);
    flush();
  }
  if (in.bad()) return false;
  decoder.Finish();
  flush();
  return true;
}

struct EvalArgs {
  std::string scene;
  std::string out;
  int particles = 30;
  int iterations = 60;
  double prior = 0.5;
  double residual_threshold = 1e-3;
  double log_odds_prior = 0.2;
};

// The accuracy tables of one scene (docs/gnss.md).
int RunGnssEval(const EvalArgs& args) {
  using namespace occupancy;
  const auto started = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  Result<GnssScene> scene = ReadGnssSceneFile(args.scene);
  if (!scene) {
    std::cerr << "fleetmap gnss eval: " << scene.error() << "\n";
    return 1;
  }
  const std::vector<SimulatedLog> simulated = SimulateGnss(*scene);
  const VoxelGrid grid = SceneGrid(*scene);
  const absl::flat_hash_set<std::int64_t> occupied = TrueOccupiedCells(*scene, grid);
  std::vector<ReceiverLog> logs;
  std::vector<Eigen::Vector3d> truth;
  for (const SimulatedLog& s : simulated) {
    logs.push_back({s.epochs});
    truth.insert(truth.end(), s.truth.begin(), s.truth.end());
  }
  std::cerr << fmt::format(
      "{}: {} receivers, {} epochs; grid {} x {} x {} cells of {} m, {} occupied ({:.1f} s)\n",
      args.scene, simulated.size(), truth.size(), grid.nx(), grid.ny(), grid.nz(), grid.cell_m(),
      occupied.size(), seconds());
  const EnuOrigin origin{scene->origin_latitude_deg, scene->origin_longitude_deg,
                         scene->origin_height_m};

  struct Run {
    std::string name;
    GnssMapperResult result;
    std::vector<LayerAccuracy> accuracy;
    bool positions = false;  // SLAM: corrected positions to report
    bool iterative = true;   // loopy BP (the log-odds map is one pass)
  };
  std::vector<Run> runs;
  GnssMapperOptions base;
  base.bp.max_iterations = args.iterations;
  base.bp.prior_occupied = args.prior;
  base.bp.residual_threshold = args.residual_threshold;
  base.log_odds.prior_occupied = args.log_odds_prior;
  {
    Run run;
    run.name = fmt::format("log-odds, inverse sensor model (claim 8), p0 = {:g}, raw fixes",
                           args.log_odds_prior);
    const LogOddsMap map = RunLogOddsMapper(logs, origin, grid, base);
    run.result.bp = AsBpResult(map);
    run.result.num_readings = static_cast<std::size_t>(map.num_readings());
    run.iterative = false;
    run.accuracy = EvaluateOccupancy(grid, run.result.bp, occupied);
    std::cerr << fmt::format("{}: {} readings ({:.1f} s)\n", run.name, map.num_readings(),
                             seconds());
    runs.push_back(std::move(run));
  }
  for (int mode = 0; mode < 3; ++mode) {
    GnssMapperOptions options = base;
    const bool slam = mode > 0;
    // K = 1 places the one particle at the fix itself (Sobol point 1 is the
    // centre), so "mapping only" maps from the raw fixes.
    options.particles_per_fix = slam ? args.particles : 1;
    options.bp.update_positions = slam;
    options.hot_start_from_log_odds = mode == 2;
    Run run;
    run.name =
        mode == 0 ? fmt::format("loopy BP, mapping only (raw fixes), prior {:g}", args.prior)
        : mode == 1
            ? fmt::format("loopy BP SLAM, K = {}, prior {:g}", args.particles, args.prior)
            : fmt::format("loopy BP SLAM, K = {}, hot start from the log-odds map", args.particles);
    run.positions = slam;
    options.bp.on_iteration = [&](int iteration, double residual) {
      std::cerr << fmt::format("\r{}: loopy BP iteration {:>3}, residual {:.2e} ({:.1f} s)   ",
                               run.name, iteration, residual, seconds())
                << std::flush;
    };
    run.result = RunGnssMapper(logs, origin, grid, options);
    std::cerr << "\n";
    run.accuracy = EvaluateOccupancy(grid, run.result.bp, occupied);
    runs.push_back(std::move(run));
  }

  std::string md = fmt::format(
      "Scene `{}` ({}), seed {}: {} receivers, {} epochs, {} SNR readings; grid {} x {} x {} "
      "cells of {} m up to {} m. Made by `fleetmap gnss eval {}`.\n\n",
      scene->name, args.scene, scene->seed, simulated.size(), truth.size(),
      runs.back().result.num_readings, grid.nx(), grid.ny(), grid.nz(), grid.cell_m(),
      scene->map_height_m, args.scene);
  std::string csv =
      "run,layer,height_from_m,open_observed,open_right,occupied_observed,"
      "occupied_right,auc\n";
  for (const Run& run : runs) {
    const std::string how =
        run.iterative
            ? fmt::format("{} iterations{}, final residual {:.2e}", run.result.bp.iterations,
                          run.result.bp.converged ? " (converged)" : "", run.result.bp.residual)
            : fmt::format("one pass over {} readings", run.result.num_readings);
    md += fmt::format(
        "### {}\n\n{}\n\n| layer | height (m) | observed open | open right (P < 0.5) | observed "
        "occupied | occupied right (P >= 0.5) | AUC |\n|---:|---:|---:|---:|---:|---:|---:|\n",
        run.name, how);
    for (const LayerAccuracy& a : run.accuracy) {
      const std::string layer = a.layer < 0 ? "all" : std::to_string(a.layer);
      const std::string height = a.layer < 0 ? ""
                                             : fmt::format("{:g}–{:g}", a.layer * grid.cell_m(),
                                                           (a.layer + 1) * grid.cell_m());
      md += fmt::format("| {} | {} | {} | {:.1f}% | {} | {:.1f}% | {:.3f} |\n", layer, height,
                        a.open_observed, 100.0 * a.OpenRate(), a.occupied_observed,
                        100.0 * a.OccupiedRate(), a.auc);
      csv += fmt::format("{},{},{},{},{},{},{},{:.4f}\n", run.name, layer,
                         a.layer < 0 ? -1.0 : a.layer * grid.cell_m(), a.open_observed,
                         a.open_right, a.occupied_observed, a.occupied_right, a.auc);
    }
    md += "\n";
  }
  md += "### Positions\n\n| | mean horizontal error (m) | reduction |\n|---|---:|---:|\n";
  const double raw_error = MeanHorizontalError(runs.back().result.raw, truth);
  md += fmt::format("| raw fixes | {:.2f} | |\n", raw_error);
  for (const Run& run : runs) {
    if (!run.positions) continue;
    std::vector<Eigen::Vector3d> corrected;
    for (const PositionEstimate& e : run.result.corrected) corrected.push_back(e.mean);
    const double error = MeanHorizontalError(corrected, truth);
    md += fmt::format("| corrected: {} | {:.2f} | {:.1f}% |\n", run.name, error,
                      100.0 * (1.0 - error / raw_error));
  }
  md += fmt::format("\nComputed in {:.1f} s.\n", seconds());
  std::cout << md;
  if (!args.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.out, ec);
    for (const auto& [name, text] :
         {std::pair{"accuracy.md", md}, std::pair{"accuracy.csv", csv}}) {
      const std::filesystem::path path = std::filesystem::path(args.out) / name;
      if (Status w = WriteFileAtomically(path, text); !w) {
        std::cerr << "fleetmap gnss eval: " << w.error() << "\n";
        return 1;
      }
    }
  }
  return 0;
}

}  // namespace

void RegisterGnssCommand(CLI::App& app, int& exit_code) {
  CLI::App* gnss = app.add_subcommand("gnss", "GNSS logs (docs/gnss.md).");
  gnss->require_subcommand(1);
  struct Args {
    std::string path;
    std::string format = "auto";
    std::string provider = "GPS";
  };
  auto args = std::make_shared<Args>();
  CLI::App* decode = gnss->add_subcommand(
      "decode",
      "Decode an NMEA 0183 or Android GnssLogger log and print its epochs as JSON lines (time, "
      "fix and its uncertainty, satellites with constellation, id, elevation, azimuth, SNR); a "
      "summary with the lines skipped (bad checksums, malformed rows) goes to stderr.");
  decode->add_option("LOG", args->path, "NMEA 0183 log or GnssLogger .txt")->required();
  decode->add_option("--format", args->format, "auto (from the first lines), nmea, gnsslogger")
      ->check(CLI::IsMember({"auto", "nmea", "gnsslogger"}))
      ->capture_default_str();
  decode->add_option("--provider", args->provider, "GnssLogger: the Fix rows used")
      ->capture_default_str();
  decode->callback([args, &exit_code] {
    std::ifstream in(args->path, std::ios::binary);
    if (!in) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": cannot open\n";
      exit_code = 1;
      return;
    }
    std::string format = args->format;
    if (format == "auto") {
      std::string head(4096, '\0');
      in.read(head.data(), static_cast<std::streamsize>(head.size()));
      head.resize(static_cast<std::size_t>(in.gcount()));
      format = gnss::LooksLikeGnssLogger(head) ? "gnsslogger" : "nmea";
      in.clear();
      in.seekg(0);
    }
    std::int64_t epochs = 0;
    bool read = false;
    std::string summary;
    if (format == "nmea") {
      gnss::NmeaDecoder nmea;
      read = DecodeLines(in, nmea, epochs);
      const gnss::NmeaStats& s = nmea.stats();
      summary = fmt::format(
          "{}: NMEA, {} lines, {} sentences, {} epochs; skipped: {} bad checksums, {} "
          "malformed, {} other lines\n",
          args->path, s.lines, s.sentences, epochs, s.bad_checksum, s.malformed, s.ignored);
    } else {
      gnss::GnssLoggerDecoder logger(args->provider);
      read = DecodeLines(in, logger, epochs);
      const gnss::GnssLoggerStats& s = logger.stats();
      summary = fmt::format(
          "{}: GnssLogger, {} lines, {} {} fixes, {} status rows, {} epochs; skipped: {} "
          "malformed rows, {} other rows, {} comments and empty lines\n",
          args->path, s.lines, s.fix_rows, args->provider, s.status_rows, epochs, s.malformed,
          s.other_rows, s.ignored);
    }
    if (!read) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": read error\n";
      exit_code = 1;
      return;
    }
    std::cerr << summary;
    exit_code = 0;
  });

  auto eval_args = std::make_shared<EvalArgs>();
  CLI::App* eval = gnss->add_subcommand(
      "eval",
      "Simulate a GNSS scene (config/gnss/*.txtpb), map it from the simulated logs by loopy BP "
      "(mapping only from the raw fixes, and SLAM), and print the map's accuracy against the "
      "truth per height layer and the position errors (docs/gnss.md).");
  eval->add_option("SCENE", eval_args->scene, "scene file")->required();
  eval->add_option("-o,--out", eval_args->out, "directory for accuracy.md and accuracy.csv");
  eval->add_option("--particles", eval_args->particles, "K, particles per fix (SLAM)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  eval->add_option("--iterations", eval_args->iterations, "loopy BP iterations at most")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  eval->add_option("--prior", eval_args->prior, "P(m = 1) of every cell before the readings")
      ->check(CLI::Range(1e-6, 1.0 - 1e-6))
      ->capture_default_str();
  eval->add_option("--residual-threshold", eval_args->residual_threshold,
                   "R_th: stop when the mean belief residual falls below it (0: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  eval->add_option("--log-odds-prior", eval_args->log_odds_prior,
                   "p0 of the log-odds map's inverse sensor model")
      ->check(CLI::Range(1e-6, 1.0 - 1e-6))
      ->capture_default_str();
  eval->callback([eval_args, &exit_code] { exit_code = RunGnssEval(*eval_args); });
}

}  // namespace fleetmap::tools
