#include "generator/scale.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_set>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/labels.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "generator/plain_space.h"
#include "generator/unobserved_claims.h"

namespace cohex::generator {

using data::format_triplet_element;
using data::format_triplet_line;
using data::observation_premise;
using data::pair_key_hash;
using data::plan_premise;
using data::validate_triplet;

namespace {

// splitmix64 of a running hash and one more value: the seeds of layouts, injections and draws.
uint64_t mix(uint64_t h, uint64_t v) {
  uint64_t z = h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The explanation phrasings a config draws for a family: cohex's, then the authors' templates
// when it takes any.
int phrasings_of(const GeneratorConfig& config, Family f) {
  return phrasing_count(f) + (config.authors_phrasing_share > 0 ? authors_phrasing_count(f) : 0);
}

uint64_t mix_all(std::initializer_list<uint64_t> values) {
  uint64_t h = 0x243f6a8885a308d3ULL;
  for (uint64_t v : values) h = mix(h, v);
  return h;
}

size_t family_index(Family f) {
  return static_cast<size_t>(std::find(kAllFamilies.begin(), kAllFamilies.end(), f) -
                             kAllFamilies.begin());
}

// `q` units over `n` slots, the remainder to the slots after `offset` (so that no phrasing is
// always the one with an extra record).
std::vector<int> split_even(int q, int n, int offset) {
  std::vector<int> out(static_cast<size_t>(n), n > 0 ? q / n : 0);
  for (int j = 0; n > 0 && j < q % n; ++j) out[static_cast<size_t>((offset + j) % n)]++;
  return out;
}

std::string base36(uint64_t v, int width) {
  static const char* const kDigits = "0123456789abcdefghijklmnopqrstuvwxyz";
  std::string s(static_cast<size_t>(width), '0');
  for (int i = width - 1; i >= 0; --i, v /= 36) s[static_cast<size_t>(i)] = kDigits[v % 36];
  return s;
}

// One candidate of a cell: injection `injection` of layout `layout` of the task.
struct Entry {
  uint32_t layout;
  uint32_t injection;
};

// The deck of one (task, family, variant) cell.
struct CellDeck {
  size_t task = 0;  // index into Deck::tasks
  Family family = Family::kActionFailed;
  bool contradicting = false;
  std::vector<Entry> entries;
  long long union_entries = 0;  // distinct entries of the family's _e and _c cells together
};

// The expanded variants of a selected task.
struct TaskDeck {
  const TaskSpec* task = nullptr;
  std::vector<TaskVariant> variants;
};

// The partitions: one per (family, phrasing); phrasings are cohex's, then the authors'.
struct Partition {
  Family family;
  int phrasing;  // < cohex_phrasings: explain(); else explain_authors(phrasing - cohex)
  int cohex_phrasings;
};

class Deck {
 public:
  // With `complete` false, a task's deck stops growing once every cell has comfortably more
  // entries than config.count asks of it (deterministic: layouts are visited in order).
  Deck(const GeneratorConfig& config,
       const std::vector<TaskSpec>& library,
       int workers,
       bool complete);

  const GeneratorConfig& config;
  std::vector<TaskDeck> tasks;
  std::vector<CellDeck> cells;  // task-major, kAllFamilies × {_e, _c}
  std::vector<double> weights;  // per cell
  std::vector<Partition> partitions;
  // Whether some task's deck stopped before its last layout.
  bool stopped_early() const { return stopped_early_; }

  int layouts() const { return config.scale_options.scene_layouts; }
  mutable std::atomic<bool> stopped_early_{false};

  Scene layout_scene(size_t task, uint32_t layout) const {
    const TaskDeck& t = tasks[task];
    const TaskVariant& v = t.variants[layout / static_cast<uint32_t>(layouts())];
    Rng rng(mix_all({config.seed, 0x1a7, task, layout}));
    Scene scene = randomize_scene(v.scene, *t.task, config.extra_objects, &rng);
    set_background_states(&scene, v.plan, config.background_state_share, &rng);
    return scene;
  }

  // Every injection of the layout (only_attempt < 0) or the one that was that attempt.
  std::vector<Injection> injections(const CellDeck& cell,
                                    uint32_t layout,
                                    int only_attempt = -1) const {
    const TaskVariant& v = variant(cell.task, layout);
    Rng rng(mix_all(
        {config.seed, 0x171, cell.task, layout, family_index(cell.family), cell.contradicting}));
    return enumerate_injections(layout_scene(cell.task, layout), v.plan, v.goal, cell.family,
                                cell.contradicting, config.injection, &rng, only_attempt);
  }

  const TaskVariant& variant(size_t task, uint32_t layout) const {
    return tasks[task].variants[layout / static_cast<uint32_t>(layouts())];
  }

  // Quotas per cell and partition for `count` records: cell quotas by apportion_cells, each
  // split over its family's phrasings (authors_phrasing_share of it over the authors').
  // quota[cell][phrasing].
  std::vector<std::vector<int>> quotas(int count) const;

  // Whether every partition's quotas fit the cells' entries.
  bool fits(const std::vector<std::vector<int>>& q) const;

  void build_task(size_t t, const std::vector<long long>& need, std::vector<CellDeck>* out) const;
  int phrasings(Family f) const { return phrasings_of(config, f); }
  // Cell quotas: apportion_cells, then what a task cannot supply moved to the other tasks of
  // the same family and variant (by weight, as far as their decks go). Empty when impossible.
  std::vector<int> cell_quotas(int count) const;
};

Deck::Deck(const GeneratorConfig& c,
           const std::vector<TaskSpec>& library,
           int workers,
           bool complete)
    : config(c) {
  std::vector<const TaskSpec*> selected = selected_tasks(config, library);
  weights = cell_weights(config, library, selected);
  for (const TaskSpec* t : selected) tasks.push_back({t, {}});
  for (Family f : kAllFamilies) {
    int cohex = phrasing_count(f);
    int authors = config.authors_phrasing_share > 0 ? authors_phrasing_count(f) : 0;
    for (int p = 0; p < cohex + authors; ++p) partitions.push_back({f, p, cohex});
  }
  // What each cell needs: its share of the count over its phrasings, with a margin for
  // entries whose observations give another label.
  std::vector<int> q0 = apportion_cells(weights, tasks.size(), config.count);
  std::vector<long long> need(q0.size(), -1);  // -1: every layout
  if (!complete) {
    for (size_t i = 0; i < q0.size(); ++i) {
      Family f = kAllFamilies[(i % 10) / 2];
      need[i] = static_cast<long long>(1.5 * q0[i] / phrasings(f)) + 3;
    }
  }
  // Tasks are independent: built on `workers` threads, joined in task order.
  std::vector<std::vector<CellDeck>> per_task(tasks.size());
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t t = next++; t < tasks.size(); t = next++) {
      try {
        tasks[t].variants = expand_variants(*tasks[t].task, config.scale_options.expansion);
        build_task(t,
                   std::vector<long long>(need.begin() + static_cast<long>(10 * t),
                                          need.begin() + static_cast<long>(10 * t + 10)),
                   &per_task[t]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < std::max(1, workers); ++w) threads.emplace_back(work);
  work();
  for (auto& th : threads) th.join();
  if (error) std::rethrow_exception(error);
  for (auto& v : per_task) {
    for (auto& cell : v) cells.push_back(std::move(cell));
  }
}

void Deck::build_task(size_t t,
                      const std::vector<long long>& need,
                      std::vector<CellDeck>* out) const {
  const TaskSpec& task = *tasks[t].task;
  const uint32_t n_layouts =
      static_cast<uint32_t>(tasks[t].variants.size()) * static_cast<uint32_t>(layouts());
  std::vector<std::unordered_set<uint64_t>> seen(10), family_seen(5);
  for (size_t i = 0; i < 10; ++i) {
    CellDeck cell;
    cell.task = t;
    cell.family = kAllFamilies[i / 2];
    cell.contradicting = i % 2 == 1;
    out->push_back(std::move(cell));
  }
  auto satisfied = [&](size_t i) {
    const size_t pair = i & ~size_t{1};
    return need[i] >= 0 && static_cast<long long>(seen[i].size()) >= need[i] &&
           static_cast<long long>(family_seen[i / 2].size()) >= need[pair] + need[pair + 1];
  };
  for (uint32_t layout = 0; layout < n_layouts; ++layout) {
    bool all = true;
    for (size_t i = 0; i < 10; ++i) {
      if (satisfied(i)) continue;
      all = false;
      CellDeck& cell = (*out)[i];
      const Family f = cell.family;
      for (const Injection& inj : injections(cell, layout)) {
        // What the plan pair of every phrasing depends on: the plan until the explained step
        // and the explanations.
        std::string sig;
        for (const std::string& step : plan_until_failure_text(inj, config.plan_style)) {
          sig += step + '\n';
        }
        for (int p = 0; p < phrasing_count(f); ++p) sig += explain(inj, task.name, p) + '\n';
        if (config.authors_phrasing_share > 0) {
          for (int p = 0; p < authors_phrasing_count(f); ++p) {
            sig += explain_authors(inj, task.name, p).value_or("-") + '\n';
          }
        }
        uint64_t h = pair_key_hash(sig);
        family_seen[i / 2].insert(h);
        if (seen[i].insert(h).second) {
          cell.entries.push_back({layout, static_cast<uint32_t>(inj.attempt)});
        }
      }
    }
    if (all) {
      stopped_early_ = stopped_early_ || layout + 1 < n_layouts;
      break;
    }
  }
  for (size_t i = 0; i < 10; ++i) {
    (*out)[i].union_entries = static_cast<long long>(family_seen[i / 2].size());
  }
}

std::vector<int> Deck::cell_quotas(int count) const {
  std::vector<int> q = apportion_cells(weights, tasks.size(), count);
  std::vector<long long> cap(q.size());
  for (size_t c = 0; c < q.size(); ++c) {
    const double w = weights[c], wp = weights[c ^ 1];
    long long share =
        w + wp > 0 ? static_cast<long long>(cells[c].union_entries * w / (w + wp)) : 0;
    cap[c] = phrasings(cells[c].family) *
             std::min<long long>(static_cast<long long>(cells[c].entries.size()), share);
  }
  for (size_t column = 0; column < 10; ++column) {
    long long excess = 0;
    for (size_t c = column; c < q.size(); c += 10) {
      if (q[c] > cap[c]) {
        excess += q[c] - cap[c];
        q[c] = static_cast<int>(cap[c]);
      }
    }
    while (excess > 0) {
      double slack_weight = 0;
      for (size_t c = column; c < q.size(); c += 10) {
        if (q[c] < cap[c] && weights[c] > 0) slack_weight += weights[c];
      }
      if (slack_weight <= 0) return {};
      // The excess to the cells with room, by weight; a unit each when the shares round to 0.
      long long given = 0;
      for (size_t c = column; c < q.size(); c += 10) {
        if (q[c] >= cap[c] || weights[c] <= 0) continue;
        long long add = std::min<long long>(
            cap[c] - q[c], static_cast<long long>(excess * weights[c] / slack_weight));
        q[c] += static_cast<int>(add);
        given += add;
      }
      for (size_t c = column; given == 0 && c < q.size(); c += 10) {
        if (q[c] >= cap[c] || weights[c] <= 0) continue;
        q[c]++;
        given = 1;
      }
      excess -= given;
    }
  }
  for (size_t c = 0; c < q.size(); ++c) {
    if (q[c] > cap[c]) return {};
  }
  return q;
}

std::vector<std::vector<int>> Deck::quotas(int count) const {
  std::vector<int> q = cell_quotas(count);
  if (q.empty()) return {};
  std::vector<std::vector<int>> out(cells.size());
  for (size_t c = 0; c < cells.size(); ++c) {
    const Family f = cells[c].family;
    const int cohex = phrasing_count(f);
    const int authors = config.authors_phrasing_share > 0 ? authors_phrasing_count(f) : 0;
    const int theirs =
        authors > 0 ? static_cast<int>(q[c] * config.authors_phrasing_share + 0.5) : 0;
    const int offset = static_cast<int>(c * 7);
    out[c] = split_even(q[c] - theirs, cohex, offset);
    for (int v : split_even(theirs, authors, offset)) out[c].push_back(v);
  }
  return out;
}

bool Deck::fits(const std::vector<std::vector<int>>& q) const {
  if (q.empty()) return false;
  for (size_t c = 0; c + 1 < cells.size(); c += 2) {  // the _e and _c cells of a family
    for (size_t p = 0; p < q[c].size(); ++p) {
      if (q[c][p] > static_cast<long long>(cells[c].entries.size()) ||
          q[c + 1][p] > static_cast<long long>(cells[c + 1].entries.size()) ||
          q[c][p] + q[c + 1][p] > cells[c].union_entries) {
        return false;
      }
    }
  }
  return true;
}

// The largest count up to `want` whose quotas fit.
int max_count(const Deck& deck, int want) {
  if (deck.fits(deck.quotas(want))) return want;
  int lo = 0, hi = want;  // fits(lo), !fits(hi)
  while (hi - lo > 1) {
    int mid = lo + (hi - lo) / 2;
    (deck.fits(deck.quotas(mid)) ? lo : hi) = mid;
  }
  return lo;
}

// What one partition made.
struct PartitionOutput {
  std::vector<std::string> records;  // formatted
  std::map<std::string, int> rejected;
  std::vector<std::string> warnings;
};

// Makes the records of partition `pi`: each of its cells' entries in a random order, its
// records' cells in a random order; what a cell cannot supply, the partition's other cells of
// the same variant do. `made` counts the records as they come.
class PartitionMaker {
 public:
  PartitionMaker(const Deck& deck,
                 const std::vector<std::vector<int>>& quotas,
                 size_t pi,
                 TripletFormat format,
                 std::atomic<long long>* made)
      : deck_(deck),
        config_(deck.config),
        part_(deck.partitions[pi]),
        pi_(pi),
        format_(format),
        made_(made) {
    // Index of this partition's phrasing among the family's phrasings.
    const size_t phr = static_cast<size_t>(part_.phrasing);
    for (size_t c = 0; c < deck.cells.size(); ++c) {
      if (deck.cells[c].family != part_.family || quotas[c][phr] == 0) continue;
      Cursor cur{c, {}, 0, 0};
      cur.order.resize(deck.cells[c].entries.size());
      for (uint32_t i = 0; i < cur.order.size(); ++i) cur.order[i] = i;
      Rng rng(mix_all({config_.seed, 0x0de, c, pi}));
      rng.shuffle(&cur.order);
      for (int k = 0; k < quotas[c][phr]; ++k) {
        slots_.push_back(static_cast<uint32_t>(cursors_.size()));
      }
      cursors_.push_back(std::move(cur));
    }
    Rng slot_rng(mix_all({config_.seed, 0x5107, pi}));
    slot_rng.shuffle(&slots_);
  }

  PartitionOutput run() {
    for (size_t s = 0; s < slots_.size(); ++s) {
      if (!make_one(cursors_[slots_[s]], s)) cursors_[slots_[s]].missing++;
    }
    lend_shortfalls();
    for (const Cursor& cur : cursors_) {
      if (cur.missing == 0) continue;
      const CellDeck& cell = deck_.cells[cur.cell];
      out_.warnings.push_back(deck_.tasks[cell.task].task->name + " " +
                              family_variant_name(cell.family, cell.contradicting) + ": " +
                              std::to_string(cur.missing) + " record(s) could not be generated");
    }
    return std::move(out_);
  }

 private:
  // One of the partition's cells, with its entries in a random order.
  struct Cursor {
    size_t cell;
    std::vector<uint32_t> order;
    size_t next = 0;
    int missing = 0;
  };

  // One record of the cursor's cell, the partition's record `s`: the cell's next entries are
  // tried until one gives the cell's label and new pairs; false when they run out.
  bool make_one(Cursor& cur, size_t s) {
    const CellDeck& cell = deck_.cells[cur.cell];
    while (cur.next < cur.order.size()) {
      if (make_from(cell, cell.entries[cur.order[cur.next++]], s)) return true;
    }
    return false;
  }

  // The partition's phrasing of `inj`, or none (counted) when the authors' template it names
  // cannot phrase the claim.
  std::optional<std::string> explanation_of(const Injection& inj, const std::string& task_name) {
    if (part_.phrasing < part_.cohex_phrasings) return explain(inj, task_name, part_.phrasing);
    if (auto theirs = explain_authors(inj, task_name, part_.phrasing - part_.cohex_phrasings)) {
      return theirs;
    }
    out_.rejected["no authors' template for the claim"]++;
    return std::nullopt;
  }

  // Record `s` from deck entry `e` of `cell`: the entry's injection replayed and phrased, then
  // up to observation_draws observations until one gives the cell's label and a new pair.
  bool make_from(const CellDeck& cell, const Entry& e, size_t s) {
    const TaskSpec& task = *deck_.tasks[cell.task].task;
    const Coherence expected = cell.contradicting ? Coherence::kC : Coherence::kE;
    const std::string fv = family_variant_name(cell.family, cell.contradicting);
    std::vector<Injection> cands = deck_.injections(cell, e.layout, static_cast<int>(e.injection));
    auto found = std::find_if(cands.begin(), cands.end(), [&](const Injection& x) {
      return x.attempt == static_cast<int>(e.injection);
    });
    if (found == cands.end()) throw std::logic_error("scale: a deck entry did not replay");
    const Injection& inj = *found;
    const std::optional<std::string> explanation = explanation_of(inj, task.name);
    if (!explanation) return false;
    const std::string task_id =
        task.task_type + "-" + base36(pi_, 3) + base36(s, 5) + "-autogen_" + fv;
    Triplet probe;
    probe.task_id = task_id;
    probe.plan_until_failure = plan_until_failure_text(inj, config_.plan_style);
    const uint64_t plan_key = pair_key_hash(plan_premise(probe) + "\t" + *explanation);
    if (seen_.count(plan_key)) {
      out_.rejected["duplicate (premise, hypothesis) pair"]++;
      return false;
    }
    const TaskVariant& variant = deck_.variant(cell.task, e.layout);
    const std::string variant_id =
        variant.id + "#" + std::to_string(e.layout % static_cast<uint32_t>(deck_.layouts()));
    Rng rng(mix_all({config_.seed, 0x0b5, pi_, s, e.layout, e.injection}));
    for (int draw = 0; draw < config_.scale_options.observation_draws; ++draw) {
      std::vector<ObservationItem> items = observe_explained_step(inj, config_.observation, &rng);
      hide_claim_evidence(inj, config_.missing_c_unobserved_share, &rng, &items);
      auto [plan_v, obs_v] = label_record(inj.episode, inj.explained_step, items, {inj.claim});
      Coherence label = compose({plan_v.label, obs_v.label});
      if (label != expected) {
        out_.rejected[std::string("rule label ") + to_string(label) + " for " + fv]++;
        continue;
      }
      Triplet t =
          build_triplet(inj, items, *explanation, plan_v, obs_v, config_.plan_style, variant_id);
      t.task_id = task_id;
      const uint64_t obs_key = pair_key_hash(observation_premise(t) + "\t" + *explanation);
      if (seen_.count(obs_key)) {
        out_.rejected["duplicate (premise, hypothesis) pair"]++;
        continue;
      }
      seen_.insert(plan_key);
      seen_.insert(obs_key);
      validate_triplet(t, "generated record " + task_id);
      out_.records.push_back(format_ == TripletFormat::kJsonLines ? format_triplet_line(t)
                                                                  : format_triplet_element(t));
      ++*made_;
      return true;
    }
    return false;
  }

  // What a cell could not supply, the partition's other tasks of the same variant do (after
  // its shuffled records), so that the partition holds its quota.
  void lend_shortfalls() {
    size_t extra = slots_.size();
    for (Cursor& cur : cursors_) {
      const bool c = deck_.cells[cur.cell].contradicting;
      while (cur.missing > 0) {
        bool made = false;
        for (Cursor& other : cursors_) {
          if (&other == &cur || deck_.cells[other.cell].contradicting != c) continue;
          if ((made = make_one(other, extra))) break;
        }
        if (!made) break;
        ++extra;
        cur.missing--;
      }
    }
  }

  const Deck& deck_;
  const GeneratorConfig& config_;
  const Partition& part_;
  const size_t pi_;
  const TripletFormat format_;
  std::atomic<long long>* made_;
  std::vector<Cursor> cursors_;
  std::vector<uint32_t> slots_;        // the cursor of each of the partition's records
  std::unordered_set<uint64_t> seen_;  // both pairs' keys
  PartitionOutput out_;
};

// Makes the records of partition `pi`; `made` counts them as they come.
PartitionOutput make_partition(const Deck& deck,
                               const std::vector<std::vector<int>>& quotas,
                               size_t pi,
                               TripletFormat format,
                               std::atomic<long long>* made) {
  return PartitionMaker(deck, quotas, pi, format, made).run();
}

void check_scale(const GeneratorConfig& config) {
  if (!config.scale) throw UserError("datagen config: generate_at_scale needs a \"scale\" object");
}

std::string beyond_space_message(const Deck& deck, int fit) {
  return fmt::format(
      "datagen config: {} distinct triplets requested, but its tasks, variants and families "
      "can produce at most {} (the distinct space of every task and family: cohex data stats "
      "CONFIG); lower --count to {} or add tasks or variety (\"scale\")",
      deck.config.count, fit, fit);
}

void check_run(const ScaleRun& run) {
  if (run.shards < 1 || run.shard < 0 || run.shard >= run.shards) {
    throw UserError("--shard: K/N needs 0 <= K < N (got " + std::to_string(run.shard) + "/" +
                    std::to_string(run.shards) + ")");
  }
  if (run.workers < 1) throw UserError("--workers must be >= 1");
}

// The deck to generate from: one that may stop early, or, where that one does not fit
// config.count, the complete one. UserError when not even that fits.
std::unique_ptr<Deck> fitting_deck(const GeneratorConfig& config,
                                   const std::vector<TaskSpec>& library,
                                   int workers) {
  auto deck = std::make_unique<Deck>(config, library, workers, false);
  if (max_count(*deck, config.count) < config.count && deck->stopped_early()) {
    // The decks stopped early only where they had enough: the complete one says what fits.
    deck = std::make_unique<Deck>(config, library, workers, true);
  }
  const int fit = max_count(*deck, config.count);
  if (fit < config.count) throw UserError(beyond_space_message(*deck, fit));
  return deck;
}

// The partitions of one shard: contiguous runs of partitions of about equal records.
struct ShardPlan {
  std::vector<size_t> mine;  // this shard's partitions, in order
  long long planned = 0;     // their records
  long long earlier = 0;     // the records of the shards before it
};

ShardPlan plan_shard(const Deck& deck,
                     const std::vector<std::vector<int>>& quotas,
                     const ScaleRun& run) {
  // Partition quotas: each partition's phrasing among its family's, over the family's cells.
  std::vector<long long> part_quota(deck.partitions.size(), 0);
  std::vector<size_t> phr_of(deck.partitions.size());
  {
    std::map<Family, size_t> k;
    for (size_t p = 0; p < deck.partitions.size(); ++p) phr_of[p] = k[deck.partitions[p].family]++;
  }
  for (size_t c = 0; c < deck.cells.size(); ++c) {
    for (size_t p = 0; p < deck.partitions.size(); ++p) {
      if (deck.partitions[p].family == deck.cells[c].family) part_quota[p] += quotas[c][phr_of[p]];
    }
  }
  long long total = 0;
  for (long long q : part_quota) total += q;
  ShardPlan plan;
  long long before = 0;
  for (size_t p = 0; p < deck.partitions.size(); ++p) {
    long long shard = std::min<long long>(run.shards - 1, before * run.shards / total);
    if (shard == run.shard) {
      plan.mine.push_back(p);
      plan.planned += part_quota[p];
    } else if (shard < run.shard) {
      plan.earlier += part_quota[p];
    }
    before += part_quota[p];
  }
  return plan;
}

// Makes the shard's partitions on `workers` threads, in order, at most 2 × workers ahead of
// the writer (flat memory), and writes them to `writer` in partition order from the calling
// thread, adding their rejections and warnings to `report`. Rethrows a worker's exception.
void write_partitions(const Deck& deck,
                      const std::vector<std::vector<int>>& quotas,
                      const ShardPlan& plan,
                      TripletFormat format,
                      int workers,
                      TripletStreamWriter* writer,
                      GenerationReport* report,
                      const std::function<void(long long, long long)>& on_progress) {
  const std::vector<size_t>& mine = plan.mine;
  std::vector<std::optional<PartitionOutput>> done(mine.size());
  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<size_t> next{0};
  std::atomic<long long> made{0};
  size_t written = 0;
  std::exception_ptr error;
  const size_t window = 2 * static_cast<size_t>(workers);
  auto work = [&] {
    for (size_t j = next++; j < mine.size(); j = next++) {
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait(lock, [&] { return j < written + window || error; });
        if (error) return;
      }
      try {
        PartitionOutput out = make_partition(deck, quotas, mine[j], format, &made);
        std::lock_guard<std::mutex> lock(mutex);
        done[j] = std::move(out);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
      cv.notify_all();
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(work);
  try {
    while (written < mine.size()) {
      PartitionOutput out;
      {
        std::unique_lock<std::mutex> lock(mutex);
        while (!done[written] && !error) {
          cv.wait_for(lock, std::chrono::milliseconds(200));
          if (on_progress) on_progress(made.load(), plan.planned);
        }
        if (error) break;
        out = std::move(*done[written]);
        done[written].reset();
      }
      for (const std::string& r : out.records) writer->add(r);
      for (const auto& [why, n] : out.rejected) report->rejected[why] += n;
      for (auto& w : out.warnings) report->warnings.push_back(std::move(w));
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++written;
      }
      cv.notify_all();
      if (on_progress) on_progress(made.load(), plan.planned);
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error) error = std::current_exception();
  }
  cv.notify_all();
  for (auto& th : threads) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

SpaceEstimate estimate_space(const GeneratorConfig& config, const std::vector<TaskSpec>& library) {
  check_scale(config);
  Deck deck(config, library, 1, true);
  SpaceEstimate est;
  for (const TaskDeck& t : deck.tasks) est.variants += static_cast<long long>(t.variants.size());
  std::vector<int> q = deck.cell_quotas(config.count);
  if (q.empty()) q = apportion_cells(deck.weights, deck.tasks.size(), config.count);
  for (size_t c = 0; c < deck.cells.size(); ++c) {
    const CellDeck& cell = deck.cells[c];
    SpaceRow row;
    row.task = deck.tasks[cell.task].task->name;
    row.cell = family_variant_name(cell.family, cell.contradicting);
    row.entries = static_cast<long long>(cell.entries.size());
    row.phrasings = deck.phrasings(cell.family);
    row.capacity = row.entries * row.phrasings;
    row.quota = q[c];
    est.rows.push_back(row);
  }
  long long total = 0;
  for (const SpaceRow& r : est.rows) total += r.capacity;
  est.max_count = max_count(deck, static_cast<int>(std::min<long long>(total, INT32_MAX)));
  return est;
}

GenerationReport generate_at_scale(const GeneratorConfig& config,
                                   const std::vector<TaskSpec>& library,
                                   const ScaleRun& run,
                                   const std::function<void(long long, long long)>& on_progress) {
  check_scale(config);
  check_run(run);
  const std::unique_ptr<Deck> deck = fitting_deck(config, library, run.workers);
  const auto quotas = deck->quotas(config.count);
  const ShardPlan plan = plan_shard(*deck, quotas, run);
  GenerationReport report;
  report.requested = static_cast<int>(plan.planned);
  const TripletFormat format = triplet_format_for(run.out);
  TripletStreamWriter writer(run.out, format, {plan.earlier == 0, run.shard == run.shards - 1});
  write_partitions(*deck, quotas, plan, format, run.workers, &writer, &report, on_progress);
  writer.commit();
  report.generated = static_cast<int>(writer.count());
  return report;
}

SpaceEstimate config_space(const std::string& config_path) {
  const GeneratorConfig config = read_generator_config(config_path);
  const std::vector<TaskSpec> library = read_generator_library(config);
  if (config.scale) return estimate_space(config, library);
  // The plain generator: every plan pair its variants, failures and phrasings admit
  // (plain_space.h), which is what its refusal counts.
  const PlainSpace plain = plain_space(config, library);
  SpaceEstimate est;
  est.scale = false;
  est.variants = plain.variants;
  est.max_count = plain.max_count;
  const std::vector<int> q = plain.tasks.empty()
                                 ? std::vector<int>{}
                                 : apportion_cells(plain.weights, plain.tasks.size(), config.count);
  for (size_t c = 0; c < plain.cell_keys.size(); ++c) {
    const Family f = kAllFamilies[(c % 10) / 2];
    SpaceRow row;
    row.task = plain.tasks[c / 10];
    row.cell = family_variant_name(f, c % 2 == 1);
    row.entries = plain.cell_injections[c];
    row.phrasings = phrasings_of(config, f);
    row.capacity = static_cast<long long>(plain.cell_keys[c].size());
    row.quota = q.empty() ? 0 : q[c];
    est.rows.push_back(row);
  }
  return est;
}

bool is_generator_config_file(const std::string& path) {
  // One JSON object, not a record: JSON Lines (pairs, triplets, predictions) also start with
  // '{', but their first line is a record (core/file_kind.h tells them apart).
  return detect_file_kind(path) == FileKind::kGeneratorConfig;
}

}  // namespace cohex::generator
