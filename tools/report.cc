#include "tools/report.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

namespace fleetmap::tools {
namespace {

double Degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

std::string_view KindName(TransmitterKind kind) {
  switch (kind) {
    case TransmitterKind::kPhysical:
      return "physical";
    case TransmitterKind::kVirtual:
      return "virtual";
    case TransmitterKind::kUnknown:
      break;
  }
  return "unknown";
}

nlohmann::json MismatchJson(const VisibilityMismatch& m) {
  nlohmann::json j{
      {"n_common", m.n_common}, {"n_marked", m.n_marked}, {"n_informative", m.n_informative}};
  j["v_ratio"] = m.v_ratio() ? nlohmann::json(*m.v_ratio()) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json AssociationsJson(const std::vector<Association>& associations) {
  nlohmann::json j = nlohmann::json::array();
  for (const Association& a : associations) {
    j.push_back({{"user_id", a.user_id}, {"prior_id", a.prior_id}});
  }
  return j;
}

std::string AssociationsText(const std::vector<Association>& associations) {
  std::string text;
  for (const Association& a : associations) {
    if (!text.empty()) text += ", ";
    text += fmt::format("{}<-{}", a.user_id, a.prior_id);
  }
  return text;
}

std::string MismatchText(const VisibilityMismatch& m) {
  if (!m.v_ratio()) return "V_ratio n/a (no common hexagon)";
  return fmt::format("V_ratio {:.3f} ({} of {} common hexagons marked)", *m.v_ratio(), m.n_marked,
                     m.n_common);
}

}  // namespace

nlohmann::json ToJson(const Rigid2d& t) {
  return {{"rotation_deg", Degrees(t.angle())},
          {"translation_m", {t.translation().x(), t.translation().y()}}};
}

nlohmann::json ToJson(const MatchResult& r, const MatchingOptions& o) {
  nlohmann::json j;
  j["verdict"] = std::string(MatchVerdictName(r.verdict));
  j["reason"] = r.reason;
  j["method"] = std::string(MatchingMethodName(r.method));
  if (r.method == MatchingMethod::kStandard) j["nt"] = o.nt;
  j["check_stage"] = r.check_stage;
  j["h_threshold"] = o.h_threshold;
  j["v_threshold"] = o.v_threshold;
  j["max_list_size"] = o.max_list_size;
  j["num_reliable_user"] = r.num_reliable_user;
  j["num_reliable_prior"] = r.num_reliable_prior;
  j["num_candidates"] = r.candidates.size();
  j["candidates_tried"] = r.tried.size();
  nlohmann::json tried = nlohmann::json::array();
  for (const CandidateCheck& c : r.tried) {
    const MatchCandidate& cand = r.candidates[c.candidate_index];
    tried.push_back({{"rank", c.candidate_index + 1},
                     {"criterion", cand.criterion},
                     {"residual_rms_m", cand.residual_rms_m},
                     {"user_from_prior", ToJson(cand.user_from_prior)},
                     {"associations", AssociationsJson(cand.associations)},
                     {"mismatch", MismatchJson(c.mismatch)},
                     {"outcome", std::string(CheckOutcomeName(c.outcome))}});
  }
  j["tried"] = tried;
  if (r.verdict == MatchVerdict::kMerged) {
    j["user_from_prior"] = ToJson(r.user_from_prior);
    j["associations"] = AssociationsJson(r.associations);
    j["mismatch"] = MismatchJson(r.mismatch);
    j["accepted_rank"] = *r.accepted_candidate + 1;
  }
  return j;
}

std::string MatchText(const MatchResult& r, const MatchingOptions& o) {
  std::ostringstream out;
  out << "method: " << MatchingMethodName(r.method);
  if (r.method == MatchingMethod::kStandard) out << " (NT=" << o.nt << ")";
  out << ", check stage: ";
  if (r.check_stage) {
    out << fmt::format("on (H_threshold {}, V_threshold {}, N_list {})", o.h_threshold,
                       o.v_threshold, o.max_list_size);
  } else {
    out << "off";
  }
  out << "\nreliable transmitters (std <= " << o.reliable_max_std_m << " m): user "
      << r.num_reliable_user << ", prior " << r.num_reliable_prior << "\n";
  out << "candidates: " << r.candidates.size() << " in the list, " << r.tried.size() << " tried\n";
  for (const CandidateCheck& c : r.tried) {
    const MatchCandidate& cand = r.candidates[c.candidate_index];
    out << fmt::format(
        "  #{:<3} {} {:<9.4g} rot {:8.3f} deg  t ({:.3f}, {:.3f}) m  {}  -> {}\n",
        c.candidate_index + 1, r.method == MatchingMethod::kStandard ? "cost" : "count",
        cand.criterion, Degrees(cand.user_from_prior.angle()),
        cand.user_from_prior.translation().x(), cand.user_from_prior.translation().y(),
        MismatchText(c.mismatch), CheckOutcomeName(c.outcome));
  }
  out << "verdict: " << MatchVerdictName(r.verdict) << ": " << r.reason << "\n";
  if (r.verdict == MatchVerdict::kMerged) {
    out << fmt::format("user_from_prior: rotation {:.3f} deg, translation ({:.3f}, {:.3f}) m\n",
                       Degrees(r.user_from_prior.angle()), r.user_from_prior.translation().x(),
                       r.user_from_prior.translation().y());
    out << "associations (user<-prior): " << AssociationsText(r.associations) << "\n";
    out << MismatchText(r.mismatch) << "\n";
  }
  return out.str();
}

nlohmann::json MapSummaryJson(const HybridMap& map, double reliable_max_std_m) {
  nlohmann::json j{{"agent_id", map.agent_id},
                   {"frame_id", map.frame_id},
                   {"revision", map.revision},
                   {"creation_time_unix_ns", map.creation_time_unix_ns},
                   {"hex_side_m", map.visibility.hex_side_m()},
                   {"num_cells", map.visibility.num_cells()},
                   {"num_transmitters", map.transmitters.size()}};
  const auto totals = map.visibility.Totals();
  nlohmann::json txs = nlohmann::json::array();
  for (const Transmitter& t : map.transmitters) {
    const auto it = totals.find(t.id);
    nlohmann::json tj{{"id", t.id},
                      {"kind", std::string(KindName(t.kind))},
                      {"position_m", {t.position.x(), t.position.y()}},
                      {"std_m", PositionStdDev(t)},
                      {"reliable", IsReliable(t, reliable_max_std_m)},
                      {"num_particles", t.particles.size()},
                      {"seen_total", it == totals.end() ? 0.0 : it->second.first},
                      {"not_seen_total", it == totals.end() ? 0.0 : it->second.second}};
    if (t.clock_offset_m) tj["clock_offset_m"] = *t.clock_offset_m;
    txs.push_back(tj);
  }
  j["transmitters"] = txs;
  return j;
}

std::string MapSummaryText(const HybridMap& map, double reliable_max_std_m) {
  std::ostringstream out;
  out << fmt::format("agent \"{}\", frame \"{}\", revision {}, created {} ns\n", map.agent_id,
                     map.frame_id, map.revision, map.creation_time_unix_ns);
  out << fmt::format(
      "visibility: {} hexagons of side {} m ({:.1f} m^2)\n", map.visibility.num_cells(),
      map.visibility.hex_side_m(),
      static_cast<double>(map.visibility.num_cells()) * map.visibility.grid().CellArea());
  out << fmt::format("transmitters: {}\n", map.transmitters.size());
  out << fmt::format("  {:>4}  {:<8}  {:>20}  {:>7}  {:<8}  {:>9}  {:>10}  {:>10}\n", "id", "kind",
                     "position (m)", "std (m)", "reliable", "particles", "W_Y total", "W_N total");
  const auto totals = map.visibility.Totals();
  for (const Transmitter& t : map.transmitters) {
    const auto it = totals.find(t.id);
    out << fmt::format(
        "  {:>4}  {:<8}  ({:>8.3f}, {:>8.3f})  {:>7.3f}  {:<8}  {:>9}  {:>10.2f}  "
        "{:>10.2f}\n",
        t.id, KindName(t.kind), t.position.x(), t.position.y(), PositionStdDev(t),
        IsReliable(t, reliable_max_std_m) ? "yes" : "no", t.particles.size(),
        it == totals.end() ? 0.0 : it->second.first, it == totals.end() ? 0.0 : it->second.second);
  }
  return out.str();
}

}  // namespace fleetmap::tools
