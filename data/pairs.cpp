#include "data/pairs.h"

#include <fmt/ranges.h>

#include <algorithm>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/strings.h"
#include "data/dataset.h"

namespace cohex::data {

const std::vector<std::string> kPaperUnseenTaskTypes = {"make salad", "warm water", "store egg"};

namespace {

bool is_lower(char c) { return c >= 'a' && c <= 'z'; }
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }

// make_splits.py's constants (utils/ME_constants.py).
constexpr const char* kActionPrefix = "Robot attempts to ";
constexpr const char* kObservationPrefix = "Robot sees ";

}  // namespace

std::string task_type_of(const std::string& task_id) {
  const std::string name = task_id.substr(0, task_id.find('-'));
  // The boundaries of the regex
  // `.+?(?:(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])|$)`: lower→Upper, and Upper→Upper
  // when a lower-case letter follows.
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    if (i > 0) {
      bool lower_upper = is_lower(name[i - 1]) && is_upper(name[i]);
      bool acronym_end = is_upper(name[i - 1]) && is_upper(name[i]) && i + 1 < name.size() &&
                         is_lower(name[i + 1]);
      if (lower_upper || acronym_end) out += ' ';
    }
    out += name[i];
  }
  return lower(out);  // Python's str.lower() on the ASCII datasets
}

std::string observation_premise(const Triplet& t) {
  return kActionPrefix + t.action + ". " + kObservationPrefix +
         fmt::format("{}", fmt::join(t.observation, ", ")) + ".";
}

std::string plan_premise(const Triplet& t) {
  // Plan_prefix_template = 'To [TASK], robot has this plan - '; the joined steps are lower-cased
  // (the task type already is).
  return "To " + task_type_of(t.task_id) + ", robot has this plan - " +
         lower(fmt::format("{}", fmt::join(t.plan_until_failure, ", "))) + ".";
}

uint64_t pair_key_hash(const std::string& key) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : key) h = (h ^ c) * 0x100000001b3ULL;
  uint64_t z = h ^ (key.size() + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<PairRecord> triplet_pairs(const Triplet& t) {
  const std::string task_type = task_type_of(t.task_id);
  return {{t.task_id, task_type, "observation", observation_premise(t), t.explanation, t.l_obs_exp},
          {t.task_id, task_type, "plan", plan_premise(t), t.explanation, t.l_plan_exp}};
}

std::vector<PairRecord> parse_pairs_any(const std::string& text,
                                        const std::string& source,
                                        const std::string& role) {
  const FileKind kind = sniff_file_kind(text);
  switch (kind) {
    case FileKind::kPairsJsonl:
    case FileKind::kJsonLinesOther:
      return parse_pairs_jsonl(text, source);
    case FileKind::kSplitTsv:
    case FileKind::kTwoColumnTsv:  // parse_pairs_tsv says why it holds no labels
    case FileKind::kTextOther:
    case FileKind::kEmpty:
      return parse_pairs_tsv(text, source);
    case FileKind::kJsonMalformed:
      // The parser of its layout names the line or byte.
      if (first_content_char(text) == '{') return parse_pairs_jsonl(text, source);
      [[fallthrough]];
    case FileKind::kTripletsArray:
    case FileKind::kTripletsLines:
    case FileKind::kJsonOther: {
      std::vector<PairRecord> pairs;
      for (const Triplet& t : parse_triplets_any(text, source, role)) {
        for (auto& p : triplet_pairs(t)) pairs.push_back(std::move(p));
      }
      return pairs;
    }
    case FileKind::kCsv:
      throw UserError(wrong_kind_message(source, kind, role, kExpectedPairs) +
                      " (cohex's split files separate columns by tabs)");
    default:
      throw UserError(wrong_kind_message(source, kind, role, kExpectedPairs));
  }
}

std::vector<PairRecord> read_pairs_file(const std::string& path, const std::string& role) {
  check_exists(path, role);
  return parse_pairs_any(read_file(path), path, role);
}

PairSets build_pairs(const std::vector<Triplet>& robofail,
                     const std::vector<Triplet>& counterfactual,
                     const PairOptions& options) {
  auto unseen = [&](const Triplet& t) {
    const auto& types = options.unseen_task_types;
    return std::find(types.begin(), types.end(), task_type_of(t.task_id)) != types.end();
  };
  PairSets sets;
  auto add = [](std::vector<PairRecord>* to, const Triplet& t) {
    for (auto& p : triplet_pairs(t)) to->push_back(std::move(p));
  };
  for (const auto& t : robofail) {
    // Only annotated RoboFail records are used (make_splits.py: `if 'comment' in data`).
    if (!t.comment) continue;
    add(unseen(t) ? &sets.test_only : &sets.pool, t);
  }
  for (const auto& t : counterfactual) {
    bool hold_out = options.hold_out_unseen_counterfactuals && unseen(t);
    add(hold_out ? &sets.test_only : &sets.pool, t);
  }
  return sets;
}

}  // namespace cohex::data
