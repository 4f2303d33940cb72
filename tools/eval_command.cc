#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "core/evaluation/thesis_evaluation.h"
#include "core/io/atomic_file.h"
#include "core/scenario/scenario.h"
#include "core/visibility/mismatch_evaluator.h"
#include "tools/cli_checks.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/matching_flags.h"
#include "tools/render/chart.h"
#include "tools/sensor_flags.h"

namespace fleetmap::tools {
namespace {

// Thesis 002, Tables 4.1 and 4.2: successful / total per row, for comparison.
struct ThesisRow {
  int successful;
  int total;
};
const std::map<std::string, ThesisRow>& ThesisTable() {
  static const auto* table = new std::map<std::string, ThesisRow>{
      {"1|Rotation", {19, 105}},
      {"1|Rotation + Check stage", {40, 105}},
      {"1|Standard, NT = 2", {31, 105}},
      {"1|Standard, NT = 2 + Check stage", {61, 105}},
      {"1|Standard, NT = 3", {27, 102}},
      {"1|Standard, NT = 3 + Check stage", {80, 102}},
      {"1|Standard, NT = 4", {32, 94}},
      {"1|Standard, NT = 4 + Check stage", {79, 94}},
      {"2|Standard, NT = 2 + Check stage", {52, 105}},
      {"2|Standard, NT = 3 + Check stage", {72, 102}},
      {"2|Standard, NT = 4 + Check stage", {73, 94}},
      {"0.5|Standard, NT = 2 + Check stage", {65, 105}},
      {"0.5|Standard, NT = 3 + Check stage", {82, 102}},
      {"0.5|Standard, NT = 4 + Check stage", {80, 94}},
  };
  return *table;
}

// The thesis' row of the same method and hexagon side; nullptr where the
// thesis has none, or the scenario is not the thesis' room
// (Scenario::thesis_room): its numbers say nothing about another floor plan.
const ThesisRow* FindThesisRow(const TableRow& row, bool thesis_room) {
  if (!thesis_room) return nullptr;
  const auto it = ThesisTable().find(fmt::format("{:g}|{}", row.hex_side_m, row.label));
  return it == ThesisTable().end() ? nullptr : &it->second;
}

std::string ThesisCell(const TableRow& row, bool thesis_room) {
  const ThesisRow* thesis = FindThesisRow(row, thesis_room);
  if (thesis == nullptr) return "-";
  return fmt::format("{}/{} ({:.2f}%)", thesis->successful, thesis->total,
                     100.0 * thesis->successful / thesis->total);
}

std::string MarkdownTable(const std::vector<TableRow>& rows, bool with_hex, bool thesis_room) {
  std::string out = with_hex ? "| NT | Hexagon side | " : "| Map matching method | ";
  out +=
      "Successful | Unsuccessful | Total | Success rate | Merged right | Wrong merges accepted | "
      "Excluded | Thesis (its room, Fig. 4.1) |\n";
  out += with_hex ? "|---:|---:|" : "|---|";
  out += "---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const TableRow& r : rows) {
    if (with_hex) {
      out += fmt::format("| {} | {:g} m | ", r.label.substr(r.label.find("NT = ") + 5, 1),
                         r.hex_side_m);
    } else {
      out += "| " + r.label + " | ";
    }
    out += fmt::format("{} | {} | {} | {:.2f}% | {} | {} | {} | {} |\n", r.successful,
                       r.unsuccessful, r.total(), 100.0 * r.success_rate(), r.merged_right(),
                       r.wrong_merges, r.excluded, ThesisCell(r, thesis_room));
  }
  return out;
}

// Why the rows failed, and how often nothing could check the accepted match.
std::string ReasonsTable(const std::vector<TableRow>& rows) {
  const std::vector<std::string> kinds{"wrong association", "not associated: duplicated",
                                       "combined transmitter off",
                                       "check stage lost a right merge"};
  std::string out =
      "| Configuration | Hexagon side | Merged on the first candidate | "
      "Accepted without overlap |";
  for (const std::string& k : kinds) out += " Failed: " + k + " |";
  out += "\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const TableRow& r : rows) {
    out += fmt::format("| {} | {:g} m | {} | {} |", r.label, r.hex_side_m, r.accepted_first,
                       r.accepted_without_overlap);
    for (const std::string& k : kinds) {
      const auto it = r.failure_reasons.find(k);
      out += fmt::format(" {} |", it == r.failure_reasons.end() ? 0 : it->second);
    }
    out += "\n";
  }
  return out;
}

// The rows, the thesis' row beside each (empty where it has none or the
// scenario is not its room, so that scripts comparing with the thesis read
// its numbers from here) and the successes that combined the maps. Columns
// are only ever appended.
std::string Csv(const std::vector<TableRow>& rows, bool thesis_room) {
  std::string out =
      "method,hex_side_m,check_stage,successful,unsuccessful,total,success_rate,wrong_merges,"
      "excluded,thesis_successful,thesis_total,merged_right\n";
  for (const TableRow& r : rows) {
    const ThesisRow* thesis = FindThesisRow(r, thesis_room);
    out += fmt::format("\"{}\",{:g},{},{},{},{},{:.4f},{},{},{},{},{}\n", r.label, r.hex_side_m,
                       r.check_stage, r.successful, r.unsuccessful, r.total(), r.success_rate(),
                       r.wrong_merges, r.excluded,
                       thesis ? std::to_string(thesis->successful) : std::string(),
                       thesis ? std::to_string(thesis->total) : std::string(), r.merged_right());
  }
  return out;
}

// "m (lo–hi)" of the values, the median of an even count the lower middle
// one; "–" for none.
std::string MedianAndRange(std::vector<int> values) {
  if (values.empty()) return "–";
  std::sort(values.begin(), values.end());
  return fmt::format("{} ({}–{})", values[(values.size() - 1) / 2], values.front(), values.back());
}

// What the SLAM maps are like (evaluation only): per track's map its
// transmitters, those reliable for matching (3.3.1), how far the reliable
// ones lie from the truth, and its hexagons per size; the markdown table
// and the CSV.
std::pair<std::string, std::string> MapsTables(const std::vector<EvaluationMap>& maps,
                                               const EvaluationTruth& truth,
                                               double reliable_max_std_m) {
  std::string md = fmt::format(
      "| Map | Transmitters | Reliable (std <= {:g} m) | Mean error, reliable (m) | "
      "Worst, reliable (m) | Reliable more than {:g} m off | Hexagons |\n"
      "|---|---:|---:|---:|---:|---:|---|\n",
      reliable_max_std_m, truth.error_m);
  std::string csv = "map,transmitters,reliable,mean_error_m,worst_error_m,off,hexagons\n";
  double sum_of_means = 0.0;
  int with_reliable = 0;
  for (const EvaluationMap& map : maps) {
    if (map.is_truth) continue;
    const std::vector<TransmitterError> errors =
        TransmitterErrors(map.per_hex.front(), map.world_from_map, truth);
    double sum = 0.0, worst = 0.0;
    int reliable = 0, off = 0;
    for (const TransmitterError& e : errors) {
      if (e.std_m > reliable_max_std_m) continue;
      ++reliable;
      sum += e.error_m;
      worst = std::max(worst, e.error_m);
      if (e.error_m > truth.error_m) ++off;
    }
    const double mean = reliable > 0 ? sum / reliable : 0.0;
    if (reliable > 0) {
      sum_of_means += mean;
      ++with_reliable;
    }
    std::vector<std::string> hexagons;
    for (const HybridMap& m : map.per_hex) {
      hexagons.push_back(
          fmt::format("{:g} m: {}", m.visibility.hex_side_m(), m.visibility.num_cells()));
    }
    md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {} | {} |\n", map.name, errors.size(),
                      reliable, mean, worst, off, fmt::join(hexagons, ", "));
    csv += fmt::format("\"{}\",{},{},{:.3f},{:.3f},{},\"{}\"\n", map.name, errors.size(), reliable,
                       mean, worst, off, fmt::join(hexagons, "; "));
  }
  md += fmt::format(
      "\nMean over the {} maps with a reliable transmitter of their mean error: "
      "{:.2f} m.\n",
      with_reliable, with_reliable > 0 ? sum_of_means / with_reliable : 0.0);
  return {md, csv};
}

// The evidence bound of every check-stage row: the most successes a method
// that never merges wrongly could reach on what the maps hold.
std::string EvidenceBoundTable(const std::vector<TableRow>& rows) {
  std::string out =
      "| Configuration | Hexagon side | Success rate | Wrong merges accepted | Plain method right, "
      "evidence ambiguous | Hexagons a right candidate compared there: median (range) | "
      "Evidence bound | Evidence bound, unassociated transmitters' visibility counted | Total |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const auto rate = [](int n, int total) { return total == 0 ? 0.0 : 100.0 * n / total; };
  for (const TableRow& r : rows) {
    if (!r.check_stage) continue;
    out += fmt::format(
        "| {} | {:g} m | {:.2f}% | {} | {} | {} | {}/{} ({:.2f}%) | {}/{} ({:.2f}%) | {} |\n",
        r.label, r.hex_side_m, 100.0 * r.success_rate(), r.wrong_merges, r.ambiguous_right,
        MedianAndRange(r.ambiguous_right_compared), r.evidence_bound, r.total(),
        rate(r.evidence_bound, r.total()), r.evidence_bound_unassociated, r.total(),
        rate(r.evidence_bound_unassociated, r.total()), r.total());
  }
  return out;
}

// Every wrong merge a check-stage row accepted: the pairs a fleet must never
// merge, to look at one by one (fleetmap slam and fleetmap match rebuild
// them).
std::string WrongMergesTable(const std::vector<TableRow>& rows) {
  std::string out =
      "| Configuration | Hexagon side | User map | Prior map | Candidate taken | "
      "Rotation error | Largest transmitter displacement | Why it failed |\n"
      "|---|---:|---|---|---:|---:|---:|---|\n";
  int listed = 0;
  std::set<std::string> seen;  // Table 4.2 repeats Table 4.1's rows at 1 m
  for (const TableRow& r : rows) {
    if (!r.check_stage || !seen.insert(fmt::format("{}|{:g}", r.label, r.hex_side_m)).second) {
      continue;
    }
    for (const TableRow::WrongMerge& w : r.wrong_merge_pairs) {
      out += fmt::format("| {} | {:g} m | {} | {} | {} | {:.1f}° | {:.1f} m | {} |\n", r.label,
                         r.hex_side_m, w.user, w.prior, w.rank, w.rotation_error_deg,
                         w.placement_error_m, w.reasons);
      ++listed;
    }
  }
  if (listed == 0) out += "| none | | | | | | | |\n";
  return out;
}

// One JSON object per line: a check-stage row's pair and its candidates
// (ThesisEvaluationOptions::record_candidates).
// Table 4.2 repeats Table 4.1's standard rows at 1 m: each row once.
std::string CandidatesJsonLines(const std::vector<TableRow>& rows) {
  std::string out;
  std::set<std::pair<std::string, double>> written;
  for (const TableRow& r : rows) {
    if (!written.emplace(r.label, r.hex_side_m).second) continue;
    for (const PairEvidence& p : r.pair_evidence) {
      nlohmann::json line;
      line["configuration"] = r.label;
      line["hex_side_m"] = r.hex_side_m;
      line["user"] = p.user;
      line["prior"] = p.prior;
      line["plain_right"] = p.plain_right;
      line["accepted"] = p.accepted ? nlohmann::json(*p.accepted) : nlohmann::json(nullptr);
      line["wrong_merge"] = p.wrong_merge;
      nlohmann::json& candidates = line["candidates"] = nlohmann::json::array();
      for (const CandidateEvidence& c : p.candidates) {
        candidates.push_back({{"right", c.right},
                              {"associations", c.associations},
                              {"compared", c.compared},
                              {"observed", c.observed},
                              {"informative", c.informative},
                              {"marked", c.marked},
                              {"unassociated_seen", c.unassociated_seen},
                              {"unclear", c.unclear},
                              {"rotation_error_deg", c.rotation_error_deg},
                              {"placement_error_m", c.placement_error_m},
                              {"user_from_prior",
                               {c.user_from_prior.angle(), c.user_from_prior.translation().x(),
                                c.user_from_prior.translation().y()}}});
      }
      line["apart_m"] = p.apart_m;
      nlohmann::json& positions = line["prior_positions"] = nlohmann::json::array();
      for (const Eigen::Vector2d& q : p.prior_positions) positions.push_back({q.x(), q.y()});
      out += line.dump() + "\n";
    }
  }
  return out;
}

std::string EvidenceBoundCsv(const std::vector<TableRow>& rows) {
  std::string out =
      "method,hex_side_m,successful,total,success_rate,wrong_merges,ambiguous_right,"
      "evidence_bound,evidence_bound_rate,evidence_bound_unassociated\n";
  for (const TableRow& r : rows) {
    if (!r.check_stage) continue;
    out += fmt::format(
        "\"{}\",{:g},{},{},{:.4f},{},{},{},{:.4f},{}\n", r.label, r.hex_side_m, r.successful,
        r.total(), r.success_rate(), r.wrong_merges, r.ambiguous_right, r.evidence_bound,
        r.total() == 0 ? 0.0 : double(r.evidence_bound) / r.total(), r.evidence_bound_unassociated);
  }
  return out;
}

// One point of the list-size sweep (Fig. 4.7).
struct SweepPoint {
  int nt;
  int n_list;
  double success_rate;
  double combined_rate;  // successful combined maps / total
};

// One point of Fig. 4.8.
struct CheckStageTiming {
  std::string map;
  double hex_side_m;
  std::size_t n_hex;
  std::size_t transmitters;
  double us_per_candidate;
};

// Each map against itself turned by 30 degrees about its hexagons' centre:
// a candidate where hexagons re-bin on the fixed grid and collide, as real
// ones do; every transmitter associated with itself.
std::vector<CheckStageTiming> TimeCheckStage(const std::vector<EvaluationMap>& maps,
                                             double h_threshold) {
  std::vector<CheckStageTiming> out;
  for (const EvaluationMap& m : maps) {
    for (const HybridMap& map : m.per_hex) {
      const VisibilityMap& v = map.visibility;
      if (v.empty()) continue;
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const VisibilityMap::Cell& c : v.cells()) centre += v.grid().CellCenter(c.cell);
      centre /= static_cast<double>(v.num_cells());
      const double angle = 30.0 * std::numbers::pi / 180.0;
      const Rigid2d turn = Rigid2d(angle, centre) * Rigid2d(0.0, -centre);
      std::vector<Association> associations;
      for (const Transmitter& t : map.transmitters) associations.push_back({t.id, t.id});
      VisibilityMismatchEvaluator evaluator(v, v, h_threshold);
      std::vector<double> us;
      for (int i = 0; i < 25; ++i) {
        const auto start = std::chrono::steady_clock::now();
        // Evaluate is not inline here (another library): the call stays.
        (void)evaluator.Evaluate(turn, associations);
        us.push_back(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
                .count());
      }
      std::nth_element(us.begin(), us.begin() + 12, us.end());
      out.push_back({m.name, v.hex_side_m(), v.num_cells(), map.transmitters.size(), us[12]});
    }
  }
  return out;
}

// fig_4_7.png: success rate and successful combined maps against N_list;
// fig_4_8.png: check-stage time against N_hex, one series per hexagon side.
Status DrawFigures(const std::filesystem::path& dir, const std::vector<SweepPoint>& sweep,
                   const std::vector<CheckStageTiming>& timings) {
  render::LineChart fig47{"Fig. 4.7: standard method + check stage, hexagon side 1 m",
                          "N_list (list size)",
                          "fraction of the pairs",
                          /*log_x=*/true,
                          /*log_y=*/false,
                          {}};
  for (const int nt : {3, 4}) {
    render::ChartSeries success{fmt::format("success rate, NT = {}", nt), {}, {}, true};
    render::ChartSeries combined{
        fmt::format("successful combined maps, NT = {}", nt), {}, {}, true};
    for (const SweepPoint& p : sweep) {
      if (p.nt != nt) continue;
      success.x.push_back(p.n_list);
      success.y.push_back(p.success_rate);
      combined.x.push_back(p.n_list);
      combined.y.push_back(p.combined_rate);
    }
    fig47.series.push_back(std::move(success));
    fig47.series.push_back(std::move(combined));
  }
  fig47.legend_bottom_right = true;
  render::LineChart fig48{"Fig. 4.8: check-stage time per candidate",
                          "N_hex (hexagons)",
                          "microseconds per candidate",
                          /*log_x=*/true,
                          /*log_y=*/true,
                          {}};
  std::map<double, render::ChartSeries> by_side;
  for (const CheckStageTiming& t : timings) {
    render::ChartSeries& series = by_side[t.hex_side_m];
    series.name = fmt::format("hexagon side {:g} m", t.hex_side_m);
    series.lines = false;
    series.x.push_back(static_cast<double>(t.n_hex));
    series.y.push_back(std::max(t.us_per_candidate, 0.01));
  }
  for (auto& [side, series] : by_side) fig48.series.push_back(std::move(series));
  if (Status s = render::WriteLineChart(dir / "fig_4_7.png", fig47); !s) return s;
  if (Status s = render::WriteLineChart(dir / "fig_4_8.png", fig48); !s) return s;
  return {};
}

}  // namespace

void RegisterEvalCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scenario_path = DefaultScenarioPath();
    std::string out_dir;
    ThesisEvaluationOptions options;
    MatchingFlags matching;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "The thesis' evaluation (4.1-4.2): Channel-SLAM maps of every track plus the true map, all "
      "pairs matched by the rotation and standard (NT = 2, 3, 4) methods with and without the "
      "check stage, judged by the success criterion; prints and writes Tables 4.1 and 4.2.");
  cmd->add_option("--scenario", args->scenario_path, "scenario file")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "seed of the whole run")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option(
      "-o,--out", args->out_dir,
      "write the tables (table_4_1, table_4_2, failure_reasons, evidence_bound, fig_4_7, fig_4_8, "
      "maps "
      "as .md and .csv, wrong_merges.md) and the pictures fig_4_7.png and fig_4_8.png into this "
      "directory");
  cmd->add_flag("--candidates", args->options.record_candidates,
                "also write candidates.jsonl: per check-stage row and pair, every candidate of "
                "the plain method's list with its evidence (associations, compared, observed, "
                "informative and marked hexagons, error from the truth, its transform) and how far "
                "apart the candidates place the prior map, for studying selection rules offline")
      ->needs("--out");
  AddMatchingFlags(*cmd, args->matching);
  AddTrackRunFlags(*cmd, args->options);
  cmd->callback([args, cmd, &exit_code] {
    exit_code = 1;
    if (Status s = ValidateTrackRunOptions(args->options); !s) {
      std::cerr << "fleetmap eval: " << s.error() << "\n";
      return;
    }
    const Result<MatchingOptions> matching = ResolveMatchingOptions(args->matching, *cmd);
    if (!matching) {
      std::cerr << "fleetmap eval: " << matching.error() << "\n";
      return;
    }
    args->options.matching = *matching;
    Result<Scenario> scenario = ReadScenarioFile(args->scenario_path);
    if (!scenario) {
      std::cerr << "fleetmap eval: " << scenario.error() << "\n";
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    const ScenarioGeometry geometry(*scenario);
    const std::vector<EvaluationMap> maps = BuildEvaluationMaps(
        geometry, args->options, [&](int done, int total, const std::string& name) {
          std::cerr << fmt::format("[{:6.1f} s] map {:2d}/{}: {}\n", elapsed(), done, total, name);
        });
    const EvaluationTruth truth = SceneTruth(geometry);

    const auto& sides = args->options.slam.hex_sides_m;
    const auto index_of = [&](double side) {
      return static_cast<std::size_t>(std::find(sides.begin(), sides.end(), side) - sides.begin());
    };
    const std::size_t pairs = maps.size() * (maps.size() - 1) / 2;
    std::vector<TableRow> table_41, table_42;
    for (const MethodConfig config :
         {MethodConfig{MatchingMethod::kRotation, 0}, MethodConfig{MatchingMethod::kStandard, 2},
          MethodConfig{MatchingMethod::kStandard, 3}, MethodConfig{MatchingMethod::kStandard, 4}}) {
      MethodConfig c = config;
      if (c.method == MatchingMethod::kRotation) c.nt = args->options.matching.nt;
      for (const TableRow& row : EvaluatePairs(maps, index_of(1.0), c, args->options, truth)) {
        table_41.push_back(row);
      }
      std::cerr << fmt::format("[{:6.1f} s] {} pairs matched: {}\n", elapsed(), pairs, c.Label());
    }
    for (const double side : {2.0, 1.0, 0.5}) {
      for (const int nt : {2, 3, 4}) {
        const auto rows =
            EvaluatePairs(maps, index_of(side), MethodConfig{MatchingMethod::kStandard, nt},
                          args->options, truth);
        table_42.push_back(rows[1]);
      }
      std::cerr << fmt::format("[{:6.1f} s] hex side {} m done\n", elapsed(), side);
    }
    // Fig. 4.7: the standard method with the check stage against N_list.
    std::string sweep =
        "| NT | N_list | Success rate | Successful combined maps | Wrong merges accepted |\n"
        "|---:|---:|---:|---:|---:|\n";
    std::string sweep_csv =
        "nt,n_list,successful,total,success_rate,combined_successful,wrong_merges\n";
    std::vector<SweepPoint> sweep_csv_rows;
    for (const int nt : {3, 4}) {
      for (const int n_list : {1, 2, 3, 5, 10, 20, 30, 50, 100, 150, 200, 250}) {
        ThesisEvaluationOptions swept = args->options;
        swept.evidence_bound = false;  // not in the sweep's table
        swept.matching.max_list_size = n_list;
        swept.matching.candidate_pool_size = std::max(swept.matching.candidate_pool_size, n_list);
        const TableRow row = EvaluatePairs(
            maps, index_of(1.0), MethodConfig{MatchingMethod::kStandard, nt}, swept, truth)[1];
        const int combined_ok = row.merged_right();
        sweep += fmt::format(
            "| {} | {} | {:.2f}% | {:.2f}% | {} |\n", nt, n_list, 100.0 * row.success_rate(),
            row.total() == 0 ? 0.0 : 100.0 * combined_ok / row.total(), row.wrong_merges);
        sweep_csv += fmt::format("{},{},{},{},{:.4f},{},{}\n", nt, n_list, row.successful,
                                 row.total(), row.success_rate(), combined_ok, row.wrong_merges);
        sweep_csv_rows.push_back({nt, n_list, row.success_rate(),
                                  row.total() == 0 ? 0.0 : double(combined_ok) / row.total()});
      }
    }
    std::cerr << fmt::format("[{:6.1f} s] list-size sweep done\n", elapsed());
    // Fig. 4.8: check-stage time per candidate against N_hex, on every map
    // of the protocol at every hexagon size.
    const std::vector<CheckStageTiming> timings =
        TimeCheckStage(maps, args->options.matching.h_threshold);
    std::string fig48 =
        "Check-stage time per candidate (VisibilityMismatchEvaluator::Evaluate) against the "
        "number of hexagons: each map against itself turned by 30 degrees about its centre, "
        "every transmitter associated with itself; median of 25 evaluations, one core.\n\n"
        "| map | hexagon side (m) | N_hex | transmitters | microseconds per candidate |\n"
        "|---|---:|---:|---:|---:|\n";
    std::string fig48_csv = "map,hex_side_m,n_hex,transmitters,us_per_candidate\n";
    for (const CheckStageTiming& t : timings) {
      fig48 += fmt::format("| {} | {:g} | {} | {} | {:.1f} |\n", t.map, t.hex_side_m, t.n_hex,
                           t.transmitters, t.us_per_candidate);
      fig48_csv += fmt::format("\"{}\",{:g},{},{},{:.2f}\n", t.map, t.hex_side_m, t.n_hex,
                               t.transmitters, t.us_per_candidate);
    }
    std::cerr << fmt::format("[{:6.1f} s] check-stage timing done\n", elapsed());
    const std::string header = fmt::format(
        "Scenario {}, seed {}, {} maps ({} tracks and the true map), {} pairs; "
        "V_threshold {}, H_threshold {}, N_list {}. Made by `{}`.{}\n\n",
        scenario->name, args->options.seed, maps.size(), maps.size() - 1, pairs,
        args->options.matching.v_threshold, args->options.matching.h_threshold,
        args->options.matching.max_list_size, GivenCommandLine(*cmd, {"--out"}),
        scenario->thesis_room ? ""
                              : " The thesis' rows are not shown beside ours: this scenario is "
                                "not the thesis' room (`thesis_room`, idl/scenario.proto).");
    const std::string t41 = MarkdownTable(table_41, false, scenario->thesis_room);
    const std::string t42 = MarkdownTable(table_42, true, scenario->thesis_room);
    std::vector<TableRow> all = table_41;
    all.insert(all.end(), table_42.begin(), table_42.end());
    const std::string reasons = ReasonsTable(all);
    const std::string bound = EvidenceBoundTable(all);
    const std::string wrong = WrongMergesTable(all);
    const auto [maps_md, maps_csv] =
        MapsTables(maps, truth, args->options.matching.reliable_max_std_m);
    std::cout << header << "Table 4.1 (hexagon side 1 m)\n\n"
              << t41 << "\nTable 4.2 (standard method "
              << "with the check stage)\n\n"
              << t42 << "\nFailure reasons (a pair can fail for several)\n\n"
              << reasons
              << "\nEvidence bound (the most successes a method that never merges wrongly "
                 "could reach on the maps' evidence)\n\n"
              << bound << "\nFig. 4.7 (standard method + check stage, hexagon side 1 m)\n\n"
              << sweep << "\nFig. 4.8\n\n"
              << fig48 << "\nThe SLAM maps (errors from the truth, evaluation only)\n\n"
              << maps_md;
    if (!args->out_dir.empty()) {
      std::filesystem::create_directories(args->out_dir);
      const std::filesystem::path dir = args->out_dir;
      std::vector<std::pair<std::string, std::string>> files{
          {"table_4_1.md", header + t41},
          {"table_4_2.md", header + t42},
          {"failure_reasons.md", header + reasons},
          {"evidence_bound.md", header + bound},
          {"evidence_bound.csv", EvidenceBoundCsv(all)},
          {"wrong_merges.md", header + wrong},
          {"fig_4_7.md", header + sweep},
          {"fig_4_7.csv", sweep_csv},
          {"fig_4_8.md", header + fig48},
          {"fig_4_8.csv", fig48_csv},
          {"table_4_1.csv", Csv(table_41, scenario->thesis_room)},
          {"table_4_2.csv", Csv(table_42, scenario->thesis_room)},
          {"maps.md", header + maps_md},
          {"maps.csv", maps_csv}};
      if (args->options.record_candidates) {
        files.emplace_back("candidates.jsonl", CandidatesJsonLines(all));
      }
      for (const auto& [name, text] : files) {
        if (Status s = WriteFileAtomically(dir / name, text); !s) {
          std::cerr << "fleetmap eval: " << s.error() << "\n";
          return;
        }
      }
      if (Status st = DrawFigures(dir, sweep_csv_rows, timings); !st) {
        std::cerr << "fleetmap eval: " << st.error() << "\n";
        return;
      }
      std::cerr << "wrote the tables and figures to " << args->out_dir << "\n";
    }
    std::cerr << fmt::format("done in {:.1f} s\n", elapsed());
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools
