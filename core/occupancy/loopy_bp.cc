#include "core/occupancy/loopy_bp.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/common/huge_page_allocator.h"
#include "core/common/result.h"

namespace fleetmap::occupancy {
namespace {

// Messages towards a cell that is certainly empty would make gamma / u(0)
// divide by zero; beliefs never reach exactly 0 or 1 in floating point.
constexpr double kMinMessage = 1e-12;
// Below this a ray's gamma is recomputed in logs (doubles underflow at 1e-308).
constexpr double kTinyGamma = 1e-200;
// Every message and message ratio here lies in [1e-12, 1e12], so a product of
// kChunk of them stays inside the normal doubles (1e+-288): a sum of
// logarithms is taken as the logarithm of such products, one log per kChunk
// terms instead of one per term.
constexpr int kChunk = 24;

// A sum of logarithms of terms in [kMinMessage, 1 / kMinMessage], kept as
// the logarithm of the products of kChunk terms.
class LogSum {
 public:
  void Add(double x) {
    product_ *= x;
    if (++terms_ == kChunk) {
      sum_ += std::log(product_);
      product_ = 1.0;
      terms_ = 0;
    }
  }
  double Value() const { return terms_ > 0 ? sum_ + std::log(product_) : sum_; }

 private:
  double sum_ = 0.0, product_ = 1.0;
  int terms_ = 0;
};

// The cells' log odds are summed over blocks of edges, each in its own
// accumulators, and the blocks' sums added in block order: the same result
// for any number of threads. Up to 8 blocks, fewer where there are few edges
// per cell (every block's accumulators cover all cells).
std::size_t NumEdgeBlocks(std::size_t num_edges, std::size_t num_cells) {
  return std::clamp<std::size_t>(num_edges / std::max<std::size_t>(1, 4 * num_cells), 1, 8);
}

// prod over j < length of u[ray[j]], in four independent products: one
// chain of multiplications would wait on each one's latency.
template <typename Index>
double RayProduct(const double* u, const Index* ray, std::size_t length) {
  double g0 = 1.0, g1 = 1.0, g2 = 1.0, g3 = 1.0;
  std::size_t j = 0;
  for (; j + 4 <= length; j += 4) {
    g0 *= u[ray[j]];
    g1 *= u[ray[j + 1]];
    g2 *= u[ray[j + 2]];
    g3 *= u[ray[j + 3]];
  }
  for (; j < length; ++j) g0 *= u[ray[j]];
  return (g0 * g1) * (g2 * g3);
}

// Compressed rows: the members of row i are items[begin[i] .. begin[i + 1]).
struct Rows {
  std::vector<std::size_t> begin;
  std::vector<std::uint32_t> items;
  std::size_t size(std::size_t i) const { return begin[i + 1] - begin[i]; }
  const std::uint32_t* row(std::size_t i) const { return items.data() + begin[i]; }
};

// The rows of `key` (one key per item, in [0, num_keys)) listing the items.
Rows Transpose(const std::vector<std::uint32_t>& key, std::size_t num_keys) {
  Rows rows;
  rows.begin.assign(num_keys + 1, 0);
  for (const std::uint32_t k : key) ++rows.begin[k + 1];
  for (std::size_t i = 0; i < num_keys; ++i) rows.begin[i + 1] += rows.begin[i];
  rows.items.resize(key.size());
  std::vector<std::size_t> next(rows.begin.begin(), rows.begin.end() - 1);
  for (std::size_t i = 0; i < key.size(); ++i) {
    rows.items[next[key[i]]++] = static_cast<std::uint32_t>(i);
  }
  return rows;
}

}  // namespace

double LoopyBpResult::Occupancy(std::int64_t cell) const {
  const auto it = std::lower_bound(cells.begin(), cells.end(), cell);
  if (it == cells.end() || *it != cell) return -1.0;
  return p_occupied[static_cast<std::size_t>(it - cells.begin())];
}

LoopyBpResult RunLoopyBp(const std::vector<int>& num_particles,
                         const std::vector<SnrFactor>& factors, const LoopyBpOptions& options) {
  FLEETMAP_CHECK(options.damping >= 0.0 && options.damping < 1.0, "damping must be in [0, 1)");
  FLEETMAP_CHECK(options.prior_occupied > 0.0 && options.prior_occupied < 1.0,
                 "prior_occupied must be in (0, 1)");
  FLEETMAP_CHECK(options.num_threads >= 0, "num_threads must be >= 0");
  FLEETMAP_CHECK(std::isfinite(options.neighbour_coupling) && options.neighbour_coupling >= 0.0,
                 "neighbour_coupling must be finite and >= 0");
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
  LoopyBpResult result;
  const std::size_t num_epochs = num_particles.size();
  const std::size_t num_factors = factors.size();

  // Cells: every cell some ray crosses, numbered densely in ascending order;
  // ray_edges holds every ray cell's number for now.
  // The large arrays (per ray cell, edge or ray) in huge pages where the
  // kernel gives them (core/common/huge_page_allocator.h).
  HugePageVector<std::size_t> ray_begin;  // per (f, k), into ray_edges
  HugePageVector<std::uint32_t> ray_edges;
  std::vector<std::size_t> factor_ray(num_factors + 1, 0);  // first (f, k) of factor f
  std::vector<std::uint32_t> factor_epoch(num_factors);
  {
    std::size_t num_rays = 0, num_ray_cells = 0;
    std::int64_t lowest = std::numeric_limits<std::int64_t>::max(), highest = -lowest;
    for (const SnrFactor& factor : factors) {
      num_rays += factor.num_rays();
      num_ray_cells += factor.cells.size();
      for (const std::int64_t c : factor.cells) {
        lowest = std::min(lowest, c);
        highest = std::max(highest, c);
      }
    }
    // Cells of a grid (a dense range of ids, as VoxelGrid's) are numbered
    // through an array over the range, others through a hash map.
    const std::uint64_t span =
        static_cast<std::uint64_t>(highest) - static_cast<std::uint64_t>(lowest);  // no overflow
    const bool dense =
        num_ray_cells > 0 && span < std::uint64_t{1} << 26 && span < 4 * num_ray_cells + 1024;
    constexpr std::uint32_t kUnnumbered = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> dense_number(dense ? static_cast<std::size_t>(span) + 1 : 0,
                                            kUnnumbered);
    ray_begin.reserve(num_rays + 1);
    ray_edges.reserve(num_ray_cells);
    absl::flat_hash_map<std::int64_t, std::uint32_t> number;
    struct CachedNumber {
      std::int64_t cell = 0;
      std::uint32_t number = kUnnumbered;
    };
    std::vector<CachedNumber> cache(4096);
    for (std::size_t f = 0; f < num_factors; ++f) {
      const SnrFactor& factor = factors[f];
      FLEETMAP_CHECK(factor.epoch >= 0 && static_cast<std::size_t>(factor.epoch) < num_epochs,
                     "factor epoch out of range");
      FLEETMAP_CHECK(static_cast<int>(factor.num_rays()) == num_particles[factor.epoch],
                     "a factor needs one ray per particle of its epoch");
      FLEETMAP_CHECK(std::is_sorted(factor.ray_end.begin(), factor.ray_end.end()) &&
                         (factor.ray_end.empty() ? factor.cells.empty()
                                                 : factor.ray_end.back() == factor.cells.size()),
                     "a factor's ray ends must ascend to its number of cells");
      FLEETMAP_CHECK(std::isfinite(factor.f_los) && std::isfinite(factor.f_nlos) &&
                         factor.f_los >= 0.0 && factor.f_nlos >= 0.0 &&
                         factor.f_los + factor.f_nlos > 0.0,
                     "factor densities must be finite, >= 0 and not both 0");
      factor_ray[f] = ray_begin.size();
      factor_epoch[f] = static_cast<std::uint32_t>(factor.epoch);
      for (std::size_t k = 0; k < factor.num_rays(); ++k) {
        const std::span<const std::int64_t> ray = factor.ray(k);
        ray_begin.push_back(ray_edges.size());
        if (dense) {
          for (const std::int64_t c : ray) {
            std::uint32_t& n = dense_number[static_cast<std::size_t>(
                static_cast<std::uint64_t>(c) - static_cast<std::uint64_t>(lowest))];
            if (n == kUnnumbered) {
              n = static_cast<std::uint32_t>(result.cells.size());
              result.cells.push_back(c);
            }
            ray_edges.push_back(n);
          }
          continue;
        }
        for (const std::int64_t c : ray) {
          // The rays of a reading cross mostly the same cells: a small
          // direct-mapped cache in front of the hash map takes most look-ups.
          CachedNumber& cached = cache[static_cast<std::uint64_t>(c) % cache.size()];
          if (cached.cell != c || cached.number == kUnnumbered) {
            const auto [it, added] =
                number.try_emplace(c, static_cast<std::uint32_t>(result.cells.size()));
            if (added) result.cells.push_back(c);
            cached = {c, it->second};
          }
          ray_edges.push_back(cached.number);
        }
      }
    }
    FLEETMAP_CHECK(result.cells.size() < std::numeric_limits<std::uint32_t>::max(),
                   "too many cells");
    std::vector<std::uint32_t> order(result.cells.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return result.cells[a] < result.cells[b]; });
    std::vector<std::uint32_t> rank(order.size());
    std::vector<std::int64_t> sorted(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      rank[order[i]] = static_cast<std::uint32_t>(i);
      sorted[i] = result.cells[order[i]];
    }
    result.cells = std::move(sorted);
    for (std::uint32_t& c : ray_edges) c = rank[c];
  }
  factor_ray[num_factors] = ray_begin.size();
  ray_begin.push_back(ray_edges.size());
  const std::size_t num_cells = result.cells.size();

  // Edges (f, i) for i in M(f) = U_k M(f, k), numbered factor by factor; the
  // rays' cells become edge numbers relative to their factor's first edge.
  std::vector<std::size_t> edge_begin(num_factors + 1, 0);
  HugePageVector<std::uint32_t> edge_cell;
  {
    // slot[c]: cell c's edge in the factor stamp[c] (no factor yet: -1).
    std::vector<std::size_t> stamp(num_cells, std::numeric_limits<std::size_t>::max());
    std::vector<std::uint32_t> slot(num_cells);
    for (std::size_t f = 0; f < num_factors; ++f) {
      edge_begin[f] = edge_cell.size();
      std::uint32_t ne = 0;
      for (std::size_t j = ray_begin[factor_ray[f]]; j < ray_begin[factor_ray[f + 1]]; ++j) {
        const std::uint32_t c = ray_edges[j];
        if (stamp[c] != f) {
          stamp[c] = f;
          slot[c] = ne++;
          edge_cell.push_back(c);
        }
        ray_edges[j] = slot[c];
      }
    }
  }
  edge_begin[num_factors] = edge_cell.size();
  const std::size_t num_edges = edge_cell.size();
  // Where every factor has fewer than 2^16 edges (rays of K particles
  // through a city: hundreds), the rays' edge numbers are kept in 16 bits:
  // the messages' passes over the rays read half the memory.
  std::size_t widest = 0;
  for (std::size_t f = 0; f < num_factors; ++f) {
    widest = std::max(widest, edge_begin[f + 1] - edge_begin[f]);
  }
  HugePageVector<std::uint16_t> narrow_ray_edges;
  if (widest <= std::numeric_limits<std::uint16_t>::max()) {
    narrow_ray_edges.assign(ray_edges.begin(), ray_edges.end());
  }
  result.num_ray_cells = static_cast<std::int64_t>(ray_edges.size());
  if (!narrow_ray_edges.empty()) HugePageVector<std::uint32_t>().swap(ray_edges);
  result.num_edges = static_cast<std::int64_t>(num_edges);
  // The factors of every epoch, for its beliefs; blocks of edges for the cells'.
  const Rows epoch_factors = Transpose(factor_epoch, num_epochs);
  const std::size_t num_blocks = NumEdgeBlocks(num_edges, num_cells);
  std::vector<std::size_t> block_edge(num_blocks + 1);
  for (std::size_t block = 0; block <= num_blocks; ++block) {
    block_edge[block] = num_edges * block / num_blocks;
  }
  std::vector<std::vector<LogSum>> block_sums(num_blocks);

  // Prior log odds log P(m = 1) / P(m = 0) per cell.
  std::vector<double> prior_log_odds(num_cells);
  for (std::size_t c = 0; c < num_cells; ++c) {
    double p = options.prior_occupied;
    if (const auto it = options.prior_map.find(result.cells[c]); it != options.prior_map.end()) {
      p = std::clamp(it->second, kMinMessage, 1.0 - kMinMessage);
    }
    prior_log_odds[c] = std::log(p) - std::log1p(-p);
  }

  // Messages: U_{f->i}(0) per edge (U(1) = 1 - U(0)), u_{i->f}(0) per edge,
  // V_{f->t}(x^k) and v_{t->f}(x^k) per (f, k). Flat to start.
  HugePageVector<double> U0(num_edges, 0.5), u0(num_edges, 0.5), q(num_edges);
  HugePageVector<double> V(ray_begin.size() - 1), v(ray_begin.size() - 1);
  for (std::size_t f = 0; f < num_factors; ++f) {
    const double k = static_cast<double>(factors[f].num_rays());
    for (std::size_t r = factor_ray[f]; r < factor_ray[f + 1]; ++r) V[r] = v[r] = 1.0 / k;
  }

  if (!options.initial_beliefs.empty()) {
    std::vector<std::uint32_t> degree(num_cells, 0);
    for (const std::uint32_t c : edge_cell) ++degree[c];
    std::vector<double> start(num_cells, 0.5);  // U_{f->i}(0) of the cell's edges
    for (std::size_t c = 0; c < num_cells; ++c) {
      const auto it = options.initial_beliefs.find(result.cells[c]);
      if (it == options.initial_beliefs.end()) continue;
      const double p = std::clamp(it->second, kMinMessage, 1.0 - kMinMessage);
      const double share = (std::log(p) - std::log1p(-p) - prior_log_odds[c]) / degree[c];
      start[c] = 1.0 / (1.0 + std::exp(share));
    }
    for (std::size_t e = 0; e < num_edges; ++e) U0[e] = start[edge_cell[e]];
  }

  // The correlated prior's pairs (both cells observed, by dense number),
  // their messages to either cell in log odds, and every cell's log odds of
  // the last iteration, from which the next messages are computed.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  if (options.neighbour_coupling > 0.0) {
    const auto number_of = [&](std::int64_t cell) -> std::int64_t {
      const auto it = std::lower_bound(result.cells.begin(), result.cells.end(), cell);
      return it == result.cells.end() || *it != cell ? -1 : it - result.cells.begin();
    };
    for (const auto& [a, b] : options.neighbour_pairs) {
      const std::int64_t na = number_of(a), nb = number_of(b);
      if (na >= 0 && nb >= 0 && na != nb) {
        pairs.emplace_back(static_cast<std::uint32_t>(na), static_cast<std::uint32_t>(nb));
      }
    }
  }
  // The Potts message 2 atanh(a tanh(l/2)), a = tanh(J/2), is odd in l and,
  // with E = exp(-|l|), equals sign(l) log(((1+a) + (1-a)E) / ((1-a) +
  // (1+a)E)): one exponential and one logarithm instead of tanh and atanh,
  // finite for every l (E in [0, 1]).
  const double coupling_tanh = std::tanh(options.neighbour_coupling / 2.0);
  const double plus = 1.0 + coupling_tanh, minus = 1.0 - coupling_tanh;
  std::vector<double> to_first(pairs.size(), 0.0), to_second(pairs.size(), 0.0);
  std::vector<double> pair_in(pairs.empty() ? 0 : num_cells, 0.0);
  std::vector<double> last_log_odds(pairs.empty() ? 0 : num_cells);
  for (std::size_t c = 0; c < last_log_odds.size(); ++c) last_log_odds[c] = prior_log_odds[c];
  const auto pair_message = [plus, minus](double cavity_log_odds) {
    const double e = std::exp(-std::abs(cavity_log_odds));
    return std::copysign(std::log((plus + minus * e) / (minus + plus * e)), cavity_log_odds);
  };

  std::vector<double> odds(num_cells), belief(num_cells), previous(num_cells, -1.0);
  std::vector<double> change(std::max(num_cells, num_epochs));
  result.particle_weights.resize(num_epochs);
  for (std::size_t t = 0; t < num_epochs; ++t) {
    result.particle_weights[t].assign(static_cast<std::size_t>(num_particles[t]),
                                      1.0 / std::max(1, num_particles[t]));
  }

  // Step 2 for one factor: factor-to-variable messages, with damping. The
  // rays' edge numbers in 16 or 32 bits.
  struct Scratch {
    std::vector<double> vun, acc_v, acc_vg, acc_tiny, acc_tiny_vg;
  };
  const double rho = options.damping;
  const auto factor_messages = [&](std::size_t f, const auto* ray_edges_of_factors, Scratch& s) {
    const double scale = std::max(factors[f].f_los, factors[f].f_nlos);
    const double l = factors[f].f_los / scale, n = factors[f].f_nlos / scale;
    const std::size_t first = factor_ray[f], last = factor_ray[f + 1];
    const std::size_t e0 = edge_begin[f], ne = edge_begin[f + 1] - e0;
    const double* u = u0.data() + e0;  // this factor's u_{i->f}(0) by local edge
    // U_{f->i}(m) = alpha + beta(m) for every i in M(f), with
    //   beta(0) = sum_{k: i in M(f,k)} v^k (n + gamma^k_i (l - n)),
    //   beta(1) = n sum_{k: i in M(f,k)} v^k,
    //   alpha = sum_{k: i not in M(f,k)} v^k V^k,
    // and gamma^k_i = gamma^k / u_{i->f}(0): per cell only the sums of
    // v^k and of v^k gamma^k over the rays through it are needed, the
    // division by u_{i->f}(0) is taken once per edge. Each ray's sums are
    // added right after its gamma^k, while its cells are in cache.
    s.vun.resize(last - first);
    s.acc_v.assign(ne, 0.0);
    s.acc_vg.assign(ne, 0.0);
    bool any_tiny = false;
    double vsum = 0.0, s_all = 0.0;  // sum_k V^k before normalization, sum_k v^k V^k
    for (std::size_t r = first; r < last; ++r) {
      const auto* ray = ray_edges_of_factors + ray_begin[r];
      const std::size_t length = ray_begin[r + 1] - ray_begin[r];
      // gamma^k = prod over the ray of u_{j->f}(0): a product, in logs
      // only when it comes near underflow, where gamma^k / u_i(0) must
      // still be exact.
      double g = RayProduct(u, ray, length);
      double lg = NAN;
      if (g < kTinyGamma) {
        lg = 0.0;
        for (std::size_t j = 0; j < length; ++j) lg += std::log(u[ray[j]]);
        g = std::exp(lg);
        if (!any_tiny) {
          s.acc_tiny.assign(ne, 0.0);     // sum of v^k gamma^k_i over tiny rays, from logs
          s.acc_tiny_vg.assign(ne, 0.0);  // sum of v^k gamma^k over tiny rays
          any_tiny = true;
        }
      }
      const double vk = v[r], vg = vk * g;
      s.vun[r - first] = n + g * (l - n);  // V^k before normalization
      vsum += s.vun[r - first];
      s_all += vk * s.vun[r - first];
      if (std::isnan(lg)) {
        for (std::size_t j = 0; j < length; ++j) {
          s.acc_v[ray[j]] += vk;
          s.acc_vg[ray[j]] += vg;
        }
      } else {
        for (std::size_t j = 0; j < length; ++j) {
          const std::size_t i = ray[j];
          s.acc_v[i] += vk;
          s.acc_tiny[i] += vk * std::min(1.0, std::exp(lg - std::log(u[i])));
          s.acc_tiny_vg[i] += vg;
        }
      }
    }
    for (std::size_t r = first; r < last; ++r) {
      V[r] = (1.0 - rho) * s.vun[r - first] / vsum + rho * V[r];
    }
    for (std::size_t i = 0; i < ne; ++i) {
      // sum of v^k gamma^k_i, at most sum of v^k (gamma^k_i <= 1)
      double vg_without = s.acc_vg[i] / u[i];
      double vg_with = s.acc_vg[i];
      if (any_tiny) {
        vg_without += s.acc_tiny[i];
        vg_with += s.acc_tiny_vg[i];
      }
      vg_without = std::min(vg_without, s.acc_v[i]);
      const double alpha = std::max(0.0, s_all - (n * s.acc_v[i] + (l - n) * vg_with));
      const double b1 = alpha + n * s.acc_v[i];
      const double b0 = b1 + (l - n) * vg_without;
      const double fresh = b0 + b1 > 0.0 ? b0 / (b0 + b1) : 0.5;
      U0[e0 + i] = (1.0 - rho) * fresh + rho * U0[e0 + i];
    }
  };

  for (int iteration = 0;; ++iteration) {
    // Step 0: the correlated prior's messages, from the last iteration's log
    // odds (each without the message it got from the same pair).
    // Each pair's two messages depend on that pair alone (in parallel); the
    // sums per cell are taken after, in pair order, so that the result is
    // the same for any number of threads.
    if (!pairs.empty()) {
#pragma omp parallel for num_threads(threads) schedule(static)
      for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto [a, b] = pairs[p];
        const double fresh_to_second = pair_message(last_log_odds[a] - to_first[p]);
        const double fresh_to_first = pair_message(last_log_odds[b] - to_second[p]);
        to_second[p] = (1.0 - rho) * fresh_to_second + rho * to_second[p];
        to_first[p] = (1.0 - rho) * fresh_to_first + rho * to_first[p];
      }
      std::fill(pair_in.begin(), pair_in.end(), 0.0);
      for (std::size_t p = 0; p < pairs.size(); ++p) {
        pair_in[pairs[p].first] += to_first[p];
        pair_in[pairs[p].second] += to_second[p];
      }
    }
    // Step 1: beliefs and variable-to-factor messages. A cell's odds are its
    // prior odds times prod_f q_f with q_f = U_{f->i}(1) / U_{f->i}(0); the
    // message to f takes q_f back out: u_{i->f}(0) = q_f / (q_f + odds).
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (std::size_t block = 0; block < num_blocks; ++block) {
      // Edges in order, their cells' accumulators scattered (they fit in
      // cache; gathering each cell's edges instead misses it on every edge).
      std::vector<LogSum>& sums = block_sums[block];
      sums.assign(num_cells, LogSum{});
      for (std::size_t e = block_edge[block]; e < block_edge[block + 1]; ++e) {
        q[e] = std::max(1.0 - U0[e], kMinMessage) / std::max(U0[e], kMinMessage);
        sums[edge_cell[e]].Add(q[e]);
      }
    }
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t c = 0; c < num_cells; ++c) {
      double log_odds = prior_log_odds[c];
      for (std::size_t block = 0; block < num_blocks; ++block) {
        log_odds += block_sums[block][c].Value();
      }
      if (!pairs.empty()) {
        log_odds += pair_in[c];
        last_log_odds[c] = log_odds;
      }
      odds[c] = std::exp(log_odds);  // 0 or infinite at the extremes: u0 is then 1 or 0
      belief[c] = 1.0 / (1.0 + std::exp(-log_odds));
      change[c] = previous[c] >= 0.0 ? 2.0 * std::abs(belief[c] - previous[c]) : 0.0;
    }
    double residual_sum = 0.0;
    for (std::size_t c = 0; c < num_cells; ++c) residual_sum += change[c];
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t e = 0; e < num_edges; ++e) {
      u0[e] = std::max(q[e] / (q[e] + odds[edge_cell[e]]), kMinMessage);
    }
    if (options.update_positions) {
      // b_t(x^k) proportional to prod_f V_{f->t}(x^k) (the g_t are flat), and
      // v_{t->f}(x^k) = b_t(x^k) / V_{f->t}(x^k), normalized.
#pragma omp parallel for num_threads(threads) schedule(static)
      for (std::size_t t = 0; t < num_epochs; ++t) {
        std::vector<double>& b = result.particle_weights[t];
        const std::uint32_t* fs = epoch_factors.row(t);
        const std::size_t nf = epoch_factors.size(t);
        change[t] = 0.0;
        if (b.empty() || nf == 0) continue;
        std::vector<double> lb(b.size());
        for (std::size_t k = 0; k < b.size(); ++k) {
          LogSum sum;
          for (std::size_t j = 0; j < nf; ++j)
            sum.Add(std::max(V[factor_ray[fs[j]] + k], kMinMessage));
          lb[k] = sum.Value();
        }
        const double top = *std::max_element(lb.begin(), lb.end());
        double sum = 0.0;
        for (double& x : lb) sum += x = std::exp(x - top);
        for (std::size_t k = 0; k < b.size(); ++k) {
          const double fresh = lb[k] / sum;
          change[t] += std::abs(fresh - b[k]);
          b[k] = fresh;
        }
      }
      for (std::size_t t = 0; t < num_epochs; ++t) residual_sum += change[t];
#pragma omp parallel for num_threads(threads) schedule(static)
      for (std::size_t f = 0; f < num_factors; ++f) {
        const std::vector<double>& b = result.particle_weights[factor_epoch[f]];
        // The largest b^k / V^k is at least 1 / K: the sum never underflows.
        double sum = 0.0;
        for (std::size_t r = factor_ray[f], k = 0; r < factor_ray[f + 1]; ++r, ++k) {
          sum += v[r] = b[k] / std::max(V[r], kMinMessage);
        }
        for (std::size_t r = factor_ray[f]; r < factor_ray[f + 1]; ++r) v[r] /= sum;
      }
    }
    previous = belief;
    const std::size_t num_variables = num_cells + (options.update_positions ? num_epochs : 0);
    result.residual =
        iteration == 0
            ? INFINITY
            : residual_sum / static_cast<double>(std::max<std::size_t>(1, num_variables));
    result.iterations = iteration;
    if (options.on_iteration) options.on_iteration(iteration, result.residual);
    if (iteration > 0 && result.residual < options.residual_threshold) {
      result.converged = true;
      break;
    }
    if (iteration == options.max_iterations) break;

      // Step 2: factor-to-variable messages; each factor's own.
#pragma omp parallel num_threads(threads)
    {
      Scratch scratch;
#pragma omp for schedule(dynamic, 256)
      for (std::size_t f = 0; f < num_factors; ++f) {
        if (narrow_ray_edges.empty()) {
          factor_messages(f, ray_edges.data(), scratch);
        } else {
          factor_messages(f, narrow_ray_edges.data(), scratch);
        }
      }
    }
  }
  result.p_occupied = belief;
  return result;
}

PositionEstimate EstimatePosition(const std::vector<Eigen::Vector3d>& particles,
                                  const std::vector<double>& weights) {
  FLEETMAP_CHECK(particles.size() == weights.size() && !particles.empty(),
                 "EstimatePosition: one weight per particle");
  PositionEstimate e;
  double sum = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    e.mean += weights[k] * particles[k];
    sum += weights[k];
  }
  e.mean /= sum;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const Eigen::Vector3d d = particles[k] - e.mean;
    e.covariance += weights[k] / sum * d * d.transpose();
  }
  return e;
}

}  // namespace fleetmap::occupancy
