// fleetmap gnss decode LOG: the epochs of an NMEA 0183 log as JSON lines
// (docs/gnss.md), so that users can check what was read. fleetmap gnss eval
// SCENE: the mapper on a simulated scene, its accuracy against the truth.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/gnss/gnss_logger.h"
#include "core/gnss/nmea.h"
#include "core/io/atomic_file.h"
#include "core/occupancy/alternating_mapper.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/gnss_scene.h"
#include "core/occupancy/joint_occupancy.h"
#include "core/occupancy/shadow_matching.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/export/octomap_export.h"
#include "tools/render/occupancy_renderer.h"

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
// hands the epochs to sink as they complete; false on a read error.
template <typename Decoder, typename Sink>
bool DecodeLines(std::istream& in, Decoder& decoder, Sink&& sink) {
  const auto flush = [&] {
    for (GnssEpoch& e : decoder.TakeEpochs()) sink(std::move(e));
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

// Decodes a log (NMEA 0183 or GnssLogger, "auto" from its first 4 KiB),
// handing its epochs to sink; the summary line of what was read and skipped
// goes to summary. Errors name the file.
template <typename Sink>
Status ReadGnssLog(const std::string& path, std::string format, const std::string& provider,
                   Sink&& sink, std::string& summary) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error(path + ": cannot open");
  if (format == "auto") {
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    format = gnss::LooksLikeGnssLogger(head) ? "gnsslogger" : "nmea";
    in.clear();
    in.seekg(0);
  }
  std::int64_t epochs = 0;
  const auto counted = [&](GnssEpoch&& e) {
    ++epochs;
    sink(std::move(e));
  };
  bool read = false;
  if (format == "nmea") {
    gnss::NmeaDecoder nmea;
    read = DecodeLines(in, nmea, counted);
    const gnss::NmeaStats& s = nmea.stats();
    summary = fmt::format(
        "{}: NMEA, {} lines, {} sentences, {} epochs; skipped: {} bad checksums, {} "
        "malformed, {} other lines",
        path, s.lines, s.sentences, epochs, s.bad_checksum, s.malformed, s.ignored);
  } else {
    gnss::GnssLoggerDecoder logger(provider);
    read = DecodeLines(in, logger, counted);
    const gnss::GnssLoggerStats& s = logger.stats();
    summary = fmt::format(
        "{}: GnssLogger, {} lines, {} {} fixes, {} status rows, {} epochs; skipped: {} "
        "malformed rows, {} other rows, {} comments and empty lines",
        path, s.lines, s.fix_rows, provider, s.status_rows, epochs, s.malformed, s.other_rows,
        s.ignored);
  }
  if (!read) return Error(path + ": read error");
  return {};
}

// A CSV field, quoted (RFC 4180) where it holds a comma, a quote or a line
// break: run names such as "log-odds, inverse sensor model" do.
std::string CsvField(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string out = "\"";
  for (const char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The map priors beyond the paper on the command line (--prior-top,
// --coupling; docs/gnss.md), as gnss eval and gnss map take them.
struct MapPriorFlags {
  std::optional<double> top;
  double coupling = 0.0;

  bool any() const { return top || coupling > 0.0; }
  void ApplyTo(occupancy::GnssMapperOptions& options) const {
    options.prior_top = top;
    options.bp.neighbour_coupling = coupling;
  }
};

struct EvalArgs {
  std::string scene;
  std::string out;
  int particles = 30;
  int iterations = 60;
  double prior = 0.5;
  double residual_threshold = 1e-3;
  double damping = occupancy::LoopyBpOptions{}.damping;
  double log_odds_prior = 0.2;
  MapPriorFlags priors;
  int alternating_turns = 1;
  bool smoother = false;
  std::string command_line;  // for accuracy.md (GivenCommandLine, -o left out)
};

// "0.5", "0.5 at the ground falling to 0.3 at the top" (--prior-top), and
// ", neighbours coupled with J = 1" (--coupling).
std::string PriorText(double prior, const MapPriorFlags& priors) {
  std::string text =
      priors.top ? fmt::format("{:g} at the ground falling to {:g} at the top", prior, *priors.top)
                 : fmt::format("{:g}", prior);
  if (priors.coupling > 0.0) {
    text += fmt::format(", neighbours coupled with J = {:g}", priors.coupling);
  }
  return text;
}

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
  const double mask_deg = SnrReadingOptions{}.elevation_mask_deg;
  const absl::flat_hash_set<std::int64_t> in_sight = LineOfSightCells(*scene, grid, mask_deg);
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
    // Other positions the run made (the alternating mapper's filtered ones).
    std::vector<std::pair<std::string, std::vector<PositionEstimate>>> more_positions;
  };
  std::vector<Run> runs;
  // Loopy BP's iterations of the named run on stderr, on one line.
  const auto progress = [&](const std::string& name) {
    return [&seconds, name](int iteration, double residual) {
      std::cerr << fmt::format("\r{}: loopy BP iteration {:>3}, residual {:.2e} ({:.1f} s)   ",
                               name, iteration, residual, seconds())
                << std::flush;
    };
  };
  GnssMapperOptions base;
  base.bp.max_iterations = args.iterations;
  base.bp.prior_occupied = args.prior;
  args.priors.ApplyTo(base);
  const std::string prior_text = PriorText(args.prior, args.priors);
  base.bp.residual_threshold = args.residual_threshold;
  base.bp.damping = args.damping;
  base.log_odds.prior_occupied = args.log_odds_prior;
  {
    Run run;
    run.name = fmt::format("log-odds, inverse sensor model (claim 8), p0 = {:g}, raw fixes",
                           args.log_odds_prior);
    const LogOddsMap map = RunLogOddsMapper(logs, origin, grid, base);
    run.result.bp = AsBpResult(map);
    run.result.num_readings = static_cast<std::size_t>(map.num_readings());
    run.iterative = false;
    run.accuracy = EvaluateOccupancy(grid, run.result.bp, occupied, &in_sight);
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
        mode == 0 ? fmt::format("loopy BP, mapping only (raw fixes), prior {}", prior_text)
        : mode == 1
            ? fmt::format("loopy BP SLAM, K = {}, prior {}", args.particles, prior_text)
            : fmt::format("loopy BP SLAM, K = {}, hot start from the log-odds map", args.particles);
    run.positions = slam;
    options.bp.on_iteration = progress(run.name);
    run.result = RunGnssMapper(logs, origin, grid, options);
    std::cerr << "\n";
    run.accuracy = EvaluateOccupancy(grid, run.result.bp, occupied, &in_sight);
    runs.push_back(std::move(run));
  }
  // The hot-started SLAM map: the pictures and the last shadow matching.
  const std::size_t hot_index = runs.size() - 1, slam_index = runs.size() - 2;
  if (args.alternating_turns > 0) {
    // Patent method 2200: SLAM (the run above), shadow matching against its
    // map, SLAM again from the filtered positions; so many turns.
    GnssMapperOptions options = base;
    options.particles_per_fix = args.particles;
    options.bp.update_positions = true;
    Run run;
    run.name = fmt::format(
        "loopy BP SLAM, K = {}, prior {}, alternating with shadow matching{} (method 2200), {} "
        "turn{}",
        args.particles, prior_text, args.smoother ? " and smoothing" : "", args.alternating_turns,
        args.alternating_turns == 1 ? "" : "s");
    run.positions = true;
    options.bp.on_iteration = progress(run.name);
    AlternatingMapperOptions alternating;
    alternating.rounds = args.alternating_turns;
    alternating.shadow.smooth = args.smoother;
    AlternatingMapperResult r =
        RunAlternatingMapper(logs, origin, grid, options, alternating, &runs[slam_index].result);
    std::cerr << "\n";
    run.result = std::move(r.maps.back());
    for (std::size_t turn = 0; turn < r.filtered.size(); ++turn) {
      run.more_positions.emplace_back(
          fmt::format("shadow matching{} of turn {} (against the map before it)",
                      args.smoother ? " and smoothing" : "", turn + 1),
          std::move(r.filtered[turn]));
    }
    run.accuracy = EvaluateOccupancy(grid, run.result.bp, occupied, &in_sight);
    runs.push_back(std::move(run));
  }
  const Run& hot = runs[hot_index];

  // The merger's two occupancy modes with every receiver as an agent
  // (docs/gnss.md): each agent's log-odds map on its own grid, fused
  // (FuseOccupancy, the sum mode), and one loopy BP over all agents'
  // readings (JointOccupancyMapper, as the merger's first run with all of
  // them). Both on the agents' voxel lattice, so evaluated on a lattice grid
  // over the scene's box with the truth on that grid.
  const VoxelGrid lattice =
      LatticeGrid(grid.origin(),
                  grid.origin() + grid.cell_m() * Eigen::Vector3d(grid.nx(), grid.ny(), grid.nz()),
                  grid.cell_m());
  const absl::flat_hash_set<std::int64_t> lattice_occupied = TrueOccupiedCells(*scene, lattice);
  const absl::flat_hash_set<std::int64_t> lattice_in_sight =
      LineOfSightCells(*scene, lattice, mask_deg);
  const auto on_lattice = [&](const SparseOccupancyMap& m) {
    const VoxelKey o = LatticeOffset(lattice);
    std::vector<std::pair<std::int64_t, double>> cells;
    for (std::size_t i = 0; i < m.keys.size(); ++i) {
      const Eigen::Vector3i c(m.keys[i].ix - o.ix, m.keys[i].iy - o.iy, m.keys[i].iz - o.iz);
      if (!lattice.Contains(c)) continue;
      cells.emplace_back(lattice.Index(c.x(), c.y(), c.z()),
                         1.0 / (1.0 + std::exp(-static_cast<double>(m.log_odds[i]))));
    }
    std::sort(cells.begin(), cells.end());
    LoopyBpResult bp;
    for (const auto& [cell, p] : cells) {
      bp.cells.push_back(cell);
      bp.p_occupied.push_back(p);
    }
    bp.converged = true;
    return bp;
  };
  std::vector<Run> merger_runs;
  {
    const std::string frame =
        EnuFrameId(origin.latitude_deg, origin.longitude_deg, origin.height_m);
    std::vector<SparseOccupancyMap> agent_maps;
    JointOccupancyOptions joint;
    joint.particles_per_fix = args.particles;
    joint.bp = base.bp;
    joint.prior_top = base.prior_top;
    joint.cell_m = grid.cell_m();
    joint.map_height_m = scene->map_height_m;
    JointOccupancyMapper mapper("merger", joint);
    std::size_t readings = 0;
    for (const SimulatedLog& s : simulated) {
      const PreparedLog p =
          PrepareLog(s.epochs, origin, base.readings, base.covariance, /*require_time=*/true);
      if (p.fixes.empty()) continue;
      const VoxelGrid agent_grid =
          LatticeGridAroundFixes(p.fixes, 0.0, grid.cell_m(), scene->map_height_m);
      LogOddsMap map(agent_grid, base.log_odds);
      for (const SnrReading& r : p.readings) {
        map.AddReading(p.fixes[r.epoch], r.elevation_deg, r.azimuth_deg, r.f_los, r.f_nlos);
      }
      readings += p.readings.size();
      agent_maps.push_back(ToSparse(map, agent_grid, base.log_odds.prior_occupied));
      agent_maps.back().agent_id = s.receiver_id;
      agent_maps.back().frame_id = frame;
      GnssReadingsBatch batch = ReadingsBatch(p, p.usable.size(), base.covariance);
      batch.agent_id = s.receiver_id;
      batch.frame_id = frame;
      batch.revision = 1;
      if (Result<bool> added = mapper.Submit(std::move(batch)); !added) {
        std::cerr << "fleetmap gnss eval: " << added.error() << "\n";
        return 1;
      }
    }
    Result<SparseOccupancyMap> fused = FuseOccupancy(agent_maps, "merger");
    Result<JointOccupancyRun> joint_run = mapper.Run();
    if (!fused || !joint_run) {
      std::cerr << "fleetmap gnss eval: " << (fused ? joint_run.error() : fused.error()) << "\n";
      return 1;
    }
    Run sum;
    sum.name = fmt::format(
        "merger, sum mode: the {} receivers' log-odds maps (p0 = {:g}) fused, prior once",
        agent_maps.size(), args.log_odds_prior);
    sum.result.bp = on_lattice(*fused);
    sum.result.num_readings = readings;
    sum.iterative = false;
    sum.accuracy = EvaluateOccupancy(lattice, sum.result.bp, lattice_occupied, &lattice_in_sight);
    merger_runs.push_back(std::move(sum));
    Run jr;
    jr.name = fmt::format("merger, joint loopy BP mode: SLAM over all receivers' readings, K = {}",
                          args.particles);
    // The joint mode is loopy BP and takes every prior option; the title
    // names them only when one is set, so the default tables keep theirs.
    const EvalArgs defaults;
    if (args.prior != defaults.prior || args.priors.any()) {
      jr.name += ", prior " + prior_text;
    }
    jr.result.bp = on_lattice(joint_run->map);
    jr.result.bp.iterations = joint_run->iterations;
    jr.result.bp.converged = joint_run->converged;
    jr.result.bp.residual = joint_run->residual;
    jr.result.num_readings = joint_run->readings;
    jr.accuracy = EvaluateOccupancy(lattice, jr.result.bp, lattice_occupied, &lattice_in_sight);
    merger_runs.push_back(std::move(jr));
    std::cerr << fmt::format("merger modes ({:.1f} s)\n", seconds());
  }

  std::string md = fmt::format(
      "Scene `{}` ({}), seed {}: {} receivers, {} epochs, {} SNR readings; grid {} x {} x {} "
      "cells of {} m up to {} m. Made by `{}`.\n\n",
      scene->name, args.scene, scene->seed, simulated.size(), truth.size(), hot.result.num_readings,
      grid.nx(), grid.ny(), grid.nz(), grid.cell_m(), scene->map_height_m, args.command_line);
  std::string csv =
      "run,layer,height_from_m,open_observed,open_right,occupied_observed,"
      "occupied_right,auc,near_half,open_above_obstacle_observed,open_above_obstacle_right,"
      "open_in_sight_observed,open_in_sight_right\n";
  const auto table = [&](const Run& run) {
    const std::string how =
        run.iterative
            ? fmt::format("{} iterations{}, final residual {:.2e}", run.result.bp.iterations,
                          run.result.bp.converged ? " (converged)" : "", run.result.bp.residual)
            : fmt::format("one pass over {} readings", run.result.num_readings);
    md += fmt::format(
        "### {}\n\n{}\n\n| layer | height (m) | observed open | open right (P < 0.5) | observed "
        "occupied | occupied right (P >= 0.5) | AUC | within {:g} of 0.5 |\n"
        "|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        run.name, how, LayerAccuracy::kNearHalf);
    for (const LayerAccuracy& a : run.accuracy) {
      const std::string layer = a.layer < 0 ? "all" : std::to_string(a.layer);
      const std::string height = a.layer < 0 ? ""
                                             : fmt::format("{:g}–{:g}", a.layer * grid.cell_m(),
                                                           (a.layer + 1) * grid.cell_m());
      const std::int64_t observed = a.open_observed + a.occupied_observed;
      md += fmt::format("| {} | {} | {} | {:.1f}% | {} | {:.1f}% | {:.3f} | {:.1f}% |\n", layer,
                        height, a.open_observed, 100.0 * a.OpenRate(), a.occupied_observed,
                        100.0 * a.OccupiedRate(), a.auc,
                        observed ? 100.0 * double(a.near_half) / double(observed) : 0.0);
      csv += fmt::format("{},{},{},{},{},{},{},{:.4f},{},{},{},{},{}\n", CsvField(run.name), layer,
                         a.layer < 0 ? -1.0 : a.layer * grid.cell_m(), a.open_observed,
                         a.open_right, a.occupied_observed, a.occupied_right, a.auc, a.near_half,
                         a.open_above_obstacle_observed, a.open_above_obstacle_right,
                         a.open_in_sight_observed, a.open_in_sight_right);
    }
    // Where the open cells lie in the plane: over an obstacle (a true
    // occupied cell below them in their column) or not.
    const LayerAccuracy& all = run.accuracy.back();
    md += fmt::format(
        "\nOpen cells above an obstacle (a truly occupied cell below them): {} observed, "
        "{:.1f}% right; the other open cells: {} observed, {:.1f}% right. Open cells in line of "
        "sight of a receiver (a true signal path crossed them before any obstacle, so a reading "
        "could show them empty): {} observed, {:.1f}% right; the rest, reached only through an "
        "obstacle: {} observed, {:.1f}% right.\n\n",
        all.open_above_obstacle_observed, 100.0 * all.OpenAboveObstacleRate(),
        all.open_observed - all.open_above_obstacle_observed, 100.0 * all.OpenElsewhereRate(),
        all.open_in_sight_observed, 100.0 * all.OpenInSightRate(),
        all.open_observed - all.open_in_sight_observed, 100.0 * all.OpenOutOfSightRate());
  };
  for (const Run& run : runs) table(run);
  md += fmt::format(
      "## The merger's two occupancy modes, every receiver an agent\n\nOn the agents' voxel "
      "lattice: a {} x {} x {} grid over the scene's box with its own truth.\n\n",
      lattice.nx(), lattice.ny(), lattice.nz());
  for (const Run& run : merger_runs) table(run);
  md += "### Positions\n\n| | mean horizontal error (m) | reduction |\n|---|---:|---:|\n";
  std::string positions_csv = "positions,mean_horizontal_error_m,reduction\n";
  const double raw_error = MeanHorizontalError(hot.result.raw, truth);
  md += fmt::format("| raw fixes | {:.2f} | |\n", raw_error);
  positions_csv += fmt::format("raw fixes,{:.4f},0\n", raw_error);
  for (const Run& run : runs) {
    if (!run.positions) continue;
    std::vector<Eigen::Vector3d> corrected;
    for (const PositionEstimate& e : run.result.corrected) corrected.push_back(e.mean);
    const double error = MeanHorizontalError(corrected, truth);
    md += fmt::format("| corrected: {} | {:.2f} | {:.1f}% |\n", run.name, error,
                      100.0 * (1.0 - error / raw_error));
    positions_csv += fmt::format("{},{:.4f},{:.4f}\n", CsvField("corrected: " + run.name), error,
                                 1.0 - error / raw_error);
    for (const auto& [what, estimates] : run.more_positions) {
      std::vector<Eigen::Vector3d> means;
      for (const PositionEstimate& e : estimates) means.push_back(e.mean);
      const double e = MeanHorizontalError(means, truth);
      md += fmt::format("| {}: {} | {:.2f} | {:.1f}% |\n", run.name, what, e,
                        100.0 * (1.0 - e / raw_error));
      positions_csv += fmt::format("{},{:.4f},{:.4f}\n", CsvField(run.name + ": " + what), e,
                                   1.0 - e / raw_error);
    }
  }
  // Bayesian shadow matching of every receiver against a frozen map: no map
  // at all (every cell free: the readings weigh every particle alike, so
  // this is the constant-velocity filter of the fixes alone, the baseline),
  // the truth (P 0.98 / 0.02; a crisp 0.999 / 0.001 made the filter lose
  // track, docs/gnss.md), the log-odds map and the last SLAM map.
  const std::vector<std::pair<std::string, OccupancyLookup>> frozen{
      {"no map (the motion model alone)", [](std::int64_t) { return 0.0; }},
      {"the true map", [&](std::int64_t c) { return occupied.contains(c) ? 0.98 : 0.02; }},
      {"the log-odds map", FrozenMap(runs.front().result.bp)},
      {"the map of " + hot.name, FrozenMap(hot.result.bp)}};
  for (const auto& [map_name, lookup] : frozen) {
    std::vector<Eigen::Vector3d> positions;
    for (const SimulatedLog& s : simulated) {
      const ShadowMatchingResult sm = ShadowMatch(s.epochs, origin, grid, lookup, {});
      for (const PositionEstimate& e : sm.positions) positions.push_back(e.mean);
    }
    const double error = MeanHorizontalError(positions, truth);
    md += fmt::format("| Bayesian shadow matching against {} | {:.2f} | {:.1f}% |\n", map_name,
                      error, 100.0 * (1.0 - error / raw_error));
    positions_csv +=
        fmt::format("{},{:.4f},{:.4f}\n", CsvField("Bayesian shadow matching against " + map_name),
                    error, 1.0 - error / raw_error);
    std::cerr << fmt::format("shadow matching against {}: {:.2f} m ({:.1f} s)\n", map_name, error,
                             seconds());
  }
  md += fmt::format("\nComputed in {:.1f} s.\n", seconds());
  std::cout << md;
  if (!args.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.out, ec);
    // Pictures: the truth over the cells the last mapper observed, and its map.
    const LoopyBpResult& last = hot.result.bp;
    std::vector<double> truth_p;
    for (const std::int64_t c : last.cells) truth_p.push_back(occupied.contains(c) ? 1.0 : 0.0);
    for (const auto& [name, p] : {std::pair{"truth.png", &std::as_const(truth_p)},
                                  std::pair{"map.png", &last.p_occupied}}) {
      if (Status w = render::RenderOccupancySlices(grid, last.cells, *p, truth,
                                                   std::filesystem::path(args.out) / name);
          !w) {
        std::cerr << "fleetmap gnss eval: " << w.error() << "\n";
        return 1;
      }
    }
    for (const auto& [name, text] : {std::pair{"accuracy.md", md}, std::pair{"accuracy.csv", csv},
                                     std::pair{"positions.csv", positions_csv}}) {
      const std::filesystem::path path = std::filesystem::path(args.out) / name;
      if (Status w = WriteFileAtomically(path, text); !w) {
        std::cerr << "fleetmap gnss eval: " << w.error() << "\n";
        return 1;
      }
    }
  }
  return 0;
}

struct MapArgs {
  std::string log;
  std::string format = "auto";
  std::string provider = "GPS";
  std::string reference;
  std::string out;
  double cell_m = 5.0;
  double map_height_m = 30.0;
  int particles = 30;
  int iterations = 60;
  double damping = occupancy::LoopyBpOptions{}.damping;
  double prior = 0.5;
  MapPriorFlags priors;
  double uere_m = 5.0;
  std::optional<double> uere_all_m;
  bool hot_start = true;
  int alternating_turns = 0;
  bool smoother = false;
  double acceleration_sigma_mps2 = 0.5;
  std::string command_line;  // for summary.md (GivenCommandLine, -o left out)
};

// The mapper on a real log (docs/gnss.md): SLAM by loopy BP, hot-started
// from the log-odds map unless told otherwise; positions against a
// reference trajectory when one is given; the map as OctoMap and slices.
int RunGnssMap(const MapArgs& args) {
  using namespace occupancy;
  const auto started = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  std::vector<GnssEpoch> epochs;
  std::string summary;
  if (Status s = ReadGnssLog(
          args.log, args.format, args.provider,
          [&](GnssEpoch&& e) { epochs.push_back(std::move(e)); }, summary);
      !s) {
    std::cerr << "fleetmap gnss map: " << s.error() << "\n";
    return 1;
  }
  std::cerr << summary << "\n";
  const auto first_fix = std::find_if(epochs.begin(), epochs.end(),
                                      [](const GnssEpoch& e) { return e.fix.has_value(); });
  if (first_fix == epochs.end()) {
    std::cerr << "fleetmap gnss map: " << args.log << ": no epoch has a fix\n";
    return 1;
  }
  // The ENU origin: the first fix, on the ground below the antenna.
  GnssMapperOptions options;
  const EnuOrigin origin{
      first_fix->fix->latitude_deg, first_fix->fix->longitude_deg,
      first_fix->fix->altitude_ellipsoid_m.value_or(0.0) - options.antenna_height_m};
  const auto fixes = FixesInEnu(epochs, origin);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& f : fixes) {
    if (!f) continue;
    lo = lo.cwiseMin(*f);
    hi = hi.cwiseMax(*f);
  }
  const double margin = args.map_height_m;
  const Eigen::Vector3d corner(lo.x() - margin, lo.y() - margin, lo.z() - options.antenna_height_m);
  const auto count = [&](double extent) {
    return static_cast<int>(std::ceil((extent + 2 * margin) / args.cell_m));
  };
  const VoxelGrid grid(corner, args.cell_m, count(hi.x() - lo.x()), count(hi.y() - lo.y()),
                       static_cast<int>(std::ceil(args.map_height_m / args.cell_m)));
  std::cerr << fmt::format("grid {} x {} x {} cells of {} m ({:.1f} s)\n", grid.nx(), grid.ny(),
                           grid.nz(), grid.cell_m(), seconds());

  options.particles_per_fix = args.particles;
  options.bp.max_iterations = args.iterations;
  options.bp.damping = args.damping;
  options.bp.prior_occupied = args.prior;
  args.priors.ApplyTo(options);
  options.covariance.uere_m = args.uere_m;
  if (args.uere_all_m) {
    options.covariance.uere_m = options.covariance.dgps_uere_m = *args.uere_all_m;
    options.covariance.rtk_float_uere_m = options.covariance.rtk_fixed_uere_m = *args.uere_all_m;
  }
  options.hot_start_from_log_odds = args.hot_start;
  options.bp.on_iteration = [&](int iteration, double residual) {
    std::cerr << fmt::format("\rloopy BP iteration {:>3}, residual {:.2e} ({:.1f} s)   ", iteration,
                             residual, seconds())
              << std::flush;
  };
  const std::vector<ReceiverLog> logs{{epochs}};
  GnssMapperResult result;
  if (args.alternating_turns > 0) {
    // Patent method 2200: shadow matching against the map, SLAM again.
    AlternatingMapperOptions alternating;
    alternating.rounds = args.alternating_turns;
    alternating.shadow.acceleration_sigma_mps2 = args.acceleration_sigma_mps2;
    alternating.shadow.smooth = args.smoother;
    result = std::move(RunAlternatingMapper(logs, origin, grid, options, alternating).maps.back());
  } else {
    result = RunGnssMapper(logs, origin, grid, options);
  }
  std::cerr << "\n";

  // Positions against the reference, matched by UTC time of day (to 10 ms):
  // a reference may carry no date (the SPAN file's RMC sentences fail their
  // checksums), and a drive lasts less than a day.
  std::map<std::int64_t, Eigen::Vector3d> reference;
  if (!args.reference.empty()) {
    std::vector<GnssEpoch> ref_epochs;
    std::string ref_summary;
    if (Status s = ReadGnssLog(
            args.reference, "nmea", args.provider,
            [&](GnssEpoch&& e) { ref_epochs.push_back(std::move(e)); }, ref_summary);
        !s) {
      std::cerr << "fleetmap gnss map: " << s.error() << "\n";
      return 1;
    }
    std::cerr << ref_summary << "\n";
    const auto ref_fixes = FixesInEnu(ref_epochs, origin);
    for (std::size_t i = 0; i < ref_epochs.size(); ++i) {
      const auto t = ref_epochs[i].time_of_day_s;
      if (t && ref_fixes[i]) reference[std::llround(*t * 100.0)] = *ref_fixes[i];
    }
  }
  std::vector<Eigen::Vector3d> raw, corrected, truth;
  std::string csv =
      "unix_time_s,raw_e_m,raw_n_m,corrected_e_m,corrected_n_m,reference_e_m,"
      "reference_n_m\n";
  for (std::size_t i = 0; i < result.raw.size(); ++i) {
    const GnssEpoch& e = epochs[result.epoch_of[i]];
    const auto t = e.UnixTime();
    const Eigen::Vector3d& c = result.corrected[i].mean;
    std::string ref_cols = ",";
    if (e.time_of_day_s) {
      const auto it = reference.find(std::llround(*e.time_of_day_s * 100.0));
      if (it != reference.end()) {
        raw.push_back(result.raw[i]);
        corrected.push_back(c);
        truth.push_back(it->second);
        ref_cols = fmt::format("{:.3f},{:.3f}", it->second.x(), it->second.y());
      }
    }
    csv += fmt::format("{:.2f},{:.3f},{:.3f},{:.3f},{:.3f},{}\n", t.value_or(0.0),
                       result.raw[i].x(), result.raw[i].y(), c.x(), c.y(), ref_cols);
  }
  std::string how = args.hot_start ? ", hot start from the log-odds map" : "";
  if (args.alternating_turns > 0) {
    how += fmt::format(
        ", then {} turn(s) of shadow matching (acceleration sigma {} m/s^2) and SLAM again "
        "(method 2200)",
        args.alternating_turns, args.acceleration_sigma_mps2);
  }
  std::string md = fmt::format(
      "Log `{}`: {} epochs with a fix, {} SNR readings; grid {} x {} x {} cells of {} m; K = {}, "
      "UERE {}, prior {}{}; loopy BP {} iterations{}. Made by `{}`.\n\n",
      args.log, result.raw.size(), result.num_readings, grid.nx(), grid.ny(), grid.nz(),
      grid.cell_m(), args.particles,
      args.uere_all_m
          ? fmt::format("{} m for every fix", *args.uere_all_m)
          : fmt::format("{} m for plain fixes, by quality for RTK and DGPS", args.uere_m),
      PriorText(args.prior, args.priors), how, result.bp.iterations,
      result.bp.converged ? " (converged)" : "", args.command_line);
  std::int64_t occupied = 0;
  for (const double p : result.bp.p_occupied) occupied += p >= 0.5;
  md += fmt::format("Observed cells: {}, of them {} with P(occupied) >= 0.5.\n\n",
                    result.bp.cells.size(), occupied);
  if (!args.reference.empty()) {
    const double raw_error = MeanHorizontalError(raw, truth);
    const double corrected_error = MeanHorizontalError(corrected, truth);
    md += fmt::format(
        "Against the reference `{}` ({} epochs matched by time of day):\n\n| | mean horizontal "
        "error "
        "(m) |\n|---|---:|\n| raw fixes | {:.2f} |\n| corrected | {:.2f} |\n\n",
        args.reference, truth.size(), raw_error, corrected_error);
  }
  md += fmt::format("Computed in {:.1f} s.\n", seconds());
  std::cout << md;
  if (args.out.empty()) return 0;
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  const std::filesystem::path dir(args.out);
  for (const auto& [name, text] : {std::pair{"summary.md", md}, std::pair{"positions.csv", csv}}) {
    if (Status w = WriteFileAtomically(dir / name, text); !w) {
      std::cerr << "fleetmap gnss map: " << w.error() << "\n";
      return 1;
    }
  }
  if (Status w =
          exporting::WriteOctomap(grid, result.bp.cells, result.bp.p_occupied, dir / "map.bt");
      !w) {
    std::cerr << "fleetmap gnss map: " << w.error() << "\n";
    return 1;
  }
  std::vector<Eigen::Vector3d> track;
  for (const PositionEstimate& p : result.corrected) track.push_back(p.mean);
  if (Status w = render::RenderOccupancySlices(grid, result.bp.cells, result.bp.p_occupied, track,
                                               dir / "slices.png");
      !w) {
    std::cerr << "fleetmap gnss map: " << w.error() << "\n";
    return 1;
  }
  return 0;
}

struct SnrStatsArgs {
  std::string log;
  std::string scene;
  std::string format = "auto";
  std::string provider = "GPS";
};

// The spread of SNR readings below their window's strongest (docs/gnss.md,
// "How sharp is the channel"): of a real log, or of every receiver of a
// simulated scene, so that a scene's channel can be set like a receiver's.
int RunSnrStats(const SnrStatsArgs& args) {
  using namespace occupancy;
  std::vector<SnrReading> readings;
  std::string source;
  std::size_t epochs = 0;
  if (!args.scene.empty()) {
    Result<GnssScene> scene = ReadGnssSceneFile(args.scene);
    if (!scene) {
      std::cerr << "fleetmap gnss snr-stats: " << scene.error() << "\n";
      return 1;
    }
    const std::vector<SimulatedLog> simulated = SimulateGnss(*scene);
    for (const SimulatedLog& s : simulated) {
      epochs += s.epochs.size();
      std::vector<SnrReading> r = BuildSnrReadings(s.epochs, {});
      readings.insert(readings.end(), r.begin(), r.end());
    }
    source = fmt::format("scene {} ({} receivers, Rician K {}, NLOS sigma {} dB)", args.scene,
                         simulated.size(), scene->rician_k, scene->nlos_sigma_db);
  } else {
    std::vector<GnssEpoch> decoded;
    std::string summary;
    const Status read = ReadGnssLog(
        args.log, args.format, args.provider,
        [&](GnssEpoch&& e) { decoded.push_back(std::move(e)); }, summary);
    if (!read) {
      std::cerr << "fleetmap gnss snr-stats: " << read.error() << "\n";
      return 1;
    }
    std::cerr << summary << "\n";
    epochs = decoded.size();
    readings = BuildSnrReadings(decoded, {});
    source = "log " + args.log;
  }
  const SnrSpread spread = MeasureSnrSpread(readings);
  const SnrReadingOptions defaults;
  std::cout << fmt::format(
      "{}: {} epochs, {} SNR readings above the {} degree mask, Omega_hat per satellite and {} s "
      "window\n",
      source, epochs, spread.readings(), defaults.elevation_mask_deg, defaults.window_s);
  if (spread.readings() == 0) return 0;
  std::cout << fmt::format(
      "z - Omega_hat (dB): p10 {:.1f}, p25 {:.1f}, median {:.1f}, p75 {:.1f}, p90 {:.1f}\n",
      spread.Quantile(0.1), spread.Quantile(0.25), spread.Quantile(0.5), spread.Quantile(0.75),
      spread.Quantile(0.9));
  std::cout << fmt::format(
      "share at least -2 dB: {:.1f} %, at least -10 dB: {:.1f} %, below -28 dB: {:.2f} %\n",
      100.0 * spread.ShareAtLeast(-2.0), 100.0 * spread.ShareAtLeast(-10.0),
      100.0 * (1.0 - spread.ShareAtLeast(-28.0)));
  std::cout << "histogram, 2 dB bins (upper edge: share):";
  for (int top = 0; top > -40; top -= 2) {
    const double share = spread.ShareAtLeast(top - 2.0) -
                         (top == 0 ? 0.0 : spread.ShareAtLeast(static_cast<double>(top)));
    std::cout << fmt::format(" {}: {:.1f} %", top, 100.0 * share);
  }
  std::cout << fmt::format(" below -40: {:.2f} %\n", 100.0 * (1.0 - spread.ShareAtLeast(-40.0)));
  return 0;
}

// --alternating-turns of the subcommands that map (patent method 2200).
void AddAlternatingTurnsOption(CLI::App& cmd, int& turns, bool& smoother) {
  cmd.add_option("--alternating-turns", turns,
                 "turns of shadow matching against the map and loopy BP SLAM again after the "
                 "first SLAM (patent method 2200); 0: none")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  cmd.add_flag("--smoother", smoother,
               "in those turns, smooth the shadow-matching positions (a Rauch-Tung-Striebel pass "
               "over the particle filter's moments) instead of taking the filtered ones");
}

// --prior-top and --coupling of every subcommand that maps by loopy BP.
void AddMapPriorOptions(CLI::App& cmd, MapPriorFlags& priors) {
  cmd.add_option("--prior-top", priors.top,
                 "P(m = 1) at the top of the map: the prior falls linearly with height from "
                 "--prior to this (beyond the paper; docs/gnss.md)")
      ->check(CLI::Range(1e-6, 1.0 - 1e-6));
  cmd.add_option("--coupling", priors.coupling,
                 "J of a correlated map prior: a factor exp(J [m_i = m_j]) per pair of face "
                 "neighbours (0: independent cells, the paper's; docs/gnss.md)")
      ->check(CLI::Range(0.0, 20.0))
      ->capture_default_str();
}

// --damping of every subcommand that runs loopy BP.
void AddDampingOption(CLI::App& cmd, double& damping) {
  cmd.add_option("--damping", damping,
                 "rho: each factor-to-cell message is (1 - rho) the new one plus rho the old "
                 "one (the paper used 0.4; docs/gnss.md)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
}

// --format and --provider of every subcommand that reads a log.
void AddLogFormatOptions(CLI::App& cmd, std::string& format, std::string& provider) {
  cmd.add_option("--format", format, "auto (from the first 4 KiB), nmea, gnsslogger")
      ->check(CLI::IsMember({"auto", "nmea", "gnsslogger"}))
      ->capture_default_str();
  cmd.add_option("--provider", provider, "GnssLogger: the Fix rows used")->capture_default_str();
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
  AddLogFormatOptions(*decode, args->format, args->provider);
  decode->callback([args, &exit_code] {
    std::string summary;
    const Status read = ReadGnssLog(
        args->path, args->format, args->provider,
        [](GnssEpoch&& e) { std::cout << EpochJson(e).dump() << "\n"; }, summary);
    if (!read) {
      std::cerr << "fleetmap gnss decode: " << read.error() << "\n";
      exit_code = 1;
      return;
    }
    std::cerr << summary << "\n";
    exit_code = 0;
  });

  auto stats_args = std::make_shared<SnrStatsArgs>();
  CLI::App* stats = gnss->add_subcommand(
      "snr-stats",
      "How far the SNR readings of a real log, or of a simulated scene's receivers, lie below "
      "their satellite's strongest reading of the window (Omega_hat of eq. (2)): quantiles and a "
      "histogram, to compare a scene's channel with a receiver's (docs/gnss.md).");
  stats->add_option("LOG", stats_args->log, "NMEA 0183 log or GnssLogger .txt");
  stats->add_option("--scene", stats_args->scene, "a scene file instead of a log (simulated)");
  AddLogFormatOptions(*stats, stats_args->format, stats_args->provider);
  stats->callback([stats_args, &exit_code] {
    if (stats_args->log.empty() == stats_args->scene.empty()) {
      std::cerr << "fleetmap gnss snr-stats: give a LOG or --scene SCENE (one of them)\n";
      exit_code = 2;
      return;
    }
    exit_code = RunSnrStats(*stats_args);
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
  AddDampingOption(*eval, eval_args->damping);
  AddMapPriorOptions(*eval, eval_args->priors);
  eval->add_option("--log-odds-prior", eval_args->log_odds_prior,
                   "p0 of the log-odds map's inverse sensor model")
      ->check(CLI::Range(1e-6, 1.0 - 1e-6))
      ->capture_default_str();
  AddAlternatingTurnsOption(*eval, eval_args->alternating_turns, eval_args->smoother);
  eval->callback([eval, eval_args, &exit_code] {
    eval_args->command_line = GivenCommandLine(*eval, {"--out"});
    exit_code = RunGnssEval(*eval_args);
  });

  auto map_args = std::make_shared<MapArgs>();
  CLI::App* map = gnss->add_subcommand(
      "map",
      "Map a real log (NMEA 0183 or GnssLogger with satellites): loopy BP SLAM hot-started from "
      "the incremental log-odds map; positions against a reference trajectory (--reference); "
      "with -o DIR: summary.md, positions.csv, map.bt (OctoMap) and slices.png (docs/gnss.md).");
  map->add_option("LOG", map_args->log, "the receiver's log")->required();
  AddLogFormatOptions(*map, map_args->format, map_args->provider);
  map->add_option("--reference", map_args->reference,
                  "NMEA log of a reference trajectory (GGA and RMC), matched by time");
  map->add_option("-o,--out", map_args->out, "output directory");
  map->add_option("--cell-m", map_args->cell_m, "cell size")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  map->add_option("--map-height-m", map_args->map_height_m, "height of the map above the ground")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  map->add_option("--particles", map_args->particles, "K, particles per fix")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  map->add_option("--iterations", map_args->iterations, "loopy BP iterations at most")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  AddDampingOption(*map, map_args->damping);
  map->add_option("--prior", map_args->prior, "P(m = 1) where the log-odds map says nothing")
      ->check(CLI::Range(1e-6, 1.0 - 1e-6))
      ->capture_default_str();
  AddMapPriorOptions(*map, map_args->priors);
  map->add_option(
         "--uere", map_args->uere_m,
         "user-equivalent range error of plain (quality 1) fixes, m: C_t = (HDOP x "
         "UERE)^2 / 2 per axis where the log has no GST; RTK and DGPS fixes have their own")
      ->check(CLI::Range(0.001, 100.0))
      ->capture_default_str();
  map->add_option("--uere-all", map_args->uere_all_m,
                  "one UERE for fixes of every quality (RTK and DGPS too)")
      ->check(CLI::Range(0.001, 100.0));
  map->add_flag("!--no-hot-start", map_args->hot_start, "start loopy BP from the flat prior");
  AddAlternatingTurnsOption(*map, map_args->alternating_turns, map_args->smoother);
  map->add_option("--acceleration-sigma", map_args->acceleration_sigma_mps2,
                  "shadow matching's white acceleration noise per axis, m/s^2 (0.5 walking; "
                  "more for vehicles)")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  map->callback([map, map_args, &exit_code] {
    map_args->command_line = GivenCommandLine(*map, {"--out"});
    exit_code = RunGnssMap(*map_args);
  });
}

}  // namespace fleetmap::tools
