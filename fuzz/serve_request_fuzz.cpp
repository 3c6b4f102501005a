// Fuzz target: the request decoder of `cohex serve` (serve/request.h), every input decoded both
// as a POST /v1/classify body and as a POST /v1/explain body (at index 0 and at an index chosen
// by the input's length), with a small --max-pairs so that the 413 path is reached.
// Invariants: the decoders never throw; each returns either a request or an error, never both
// and never neither; an error is a 400 or (too many pairs) a 413 whose message names the body
// ("request") and whose field is a path into it; a decoded classify request has 1 to max_pairs
// pairs, a premise_type the rule checker reads and free_text only with rules_first; a decoded
// episode's failure step lies in its plan with a scene graph after each step up to it.

#include <string>

#include "fuzz/fuzz_util.h"
#include "serve/request.h"

namespace {

using cohex::fuzz::check;

template <typename T>
void check_error_shape(const cohex::serve::Decoded<T>& d, bool may_be_413) {
  if (d.value) return;
  const cohex::serve::RequestError& e = d.error;
  check(e.status == 400 || (may_be_413 && e.status == 413), "a refusal that is not a 400 or 413");
  check(e.error.rfind("request", 0) == 0, "a refusal whose message does not name the request");
  check(e.field.find('\n') == std::string::npos, "a field path with a newline");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cohex;
  const std::string body = fuzz::bytes_of(data, size);
  serve::DecodeLimits limits;
  limits.max_pairs = 4;
  limits.max_depth = 16;
  check(serve::json_depth(body) >= 0, "a negative nesting depth");

  const auto classify = serve::decode_classify(body, limits);
  check_error_shape(classify, true);
  if (classify.value) {
    const serve::ClassifyRequest& r = *classify.value;
    check(!r.pairs.empty() && r.pairs.size() <= static_cast<size_t>(limits.max_pairs),
          "a classify request with no pairs or more than max_pairs");
    check(!r.free_text || r.rules_first, "free_text accepted without rules_first");
    for (const auto& p : r.pairs) {
      check(p.premise_type.empty() || p.premise_type == "plan" || p.premise_type == "observation",
            "a premise_type other than plan or observation");
    }
  } else if (classify.error.status == 413) {
    check(classify.error.field == "pairs", "a 413 about another field than pairs");
  }
  auto& tally = fuzz::tally();
  ++(classify.value ? tally.read : tally.refused);

  // An array body is read at an index (?index): 0, and -1 to 1 by the input's length, so that
  // out-of-range indices are reached too.
  const auto explain = serve::decode_explain(body, limits);
  check_error_shape(explain, false);
  const auto at_index = serve::decode_explain(body, limits, static_cast<int>(size % 3) - 1);
  check_error_shape(at_index, false);
  if (explain.value) {
    const explain::Episode& e = explain.value->episode;
    check(e.failure_step >= 0 && e.failure_step < static_cast<int>(e.plan.size()),
          "an episode whose failure step is not a plan step");
    check(e.after.size() > static_cast<size_t>(e.failure_step),
          "an episode without a scene graph after each step up to the failure");
    check(!explain.value->free_text || explain.value->rules_first,
          "free_text accepted without rules_first");
  }
  ++(explain.value ? tally.read : tally.refused);
  return 0;
}
