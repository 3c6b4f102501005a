#pragma once
// Decoding of `cohex serve`'s request bodies: JSON text in, a typed request or an error out.
// Pure functions (no model, no I/O, no global state), so that any byte string can be fed to
// them (fuzz target) and every refusal is an HTTP status with {"error", "field"}.

#include <optional>
#include <string>
#include <vector>

#include "explain/episode.h"

namespace cohex::serve {

/// Why a request was refused: the HTTP status, the message (in the words of the CLI's own
/// errors: `request: pairs[2]: missing required key "premise"`) and the field it is about as a
/// path into the body ("pairs[2].premise"; empty when it is about the body as a whole).
struct RequestError {
  int status = 400;   // 400 bad request, 413 too many pairs
  std::string error;  // what was wrong and what was expected
  std::string field;  // path of the offending field, "" for none
};

/// One (premise, hypothesis) pair of a classify request.
struct RequestPair {
  std::string premise;
  std::string hypothesis;
  std::string premise_type;  // "plan", "observation" or "" (for the rule checker only)
};

/// POST /v1/classify's body: {"pairs": [{"premise", "hypothesis", "premise_type"?}, ...],
/// "rules_first"?: bool, "free_text"?: bool}.
struct ClassifyRequest {
  std::vector<RequestPair> pairs;
  bool rules_first = false;  // the rule checker labels each pair it reads (eval --rules-first)
  bool free_text = false;    // with rules_first: also read free text by its cues
};

/// Limits the decoder enforces.
struct DecodeLimits {
  int max_pairs = 64;  // pairs per classify request; more is a 413
  int max_depth = 64;  // nesting of arrays and objects in the body; deeper is a 400
};

/// A decoded request or the reason it was refused (exactly one of the two is set).
template <typename T>
struct Decoded {
  std::optional<T> value;
  RequestError error;  // meaningful when !value
};

/// Decodes a classify body. Refuses (400, with the field) a body that is not JSON or not an
/// object, a missing, empty or non-array "pairs", a pair that is not an object, a missing or
/// non-string premise/hypothesis, a premise_type other than plan/observation, an unknown key,
/// free_text without rules_first; refuses more than limits.max_pairs pairs with 413. Never
/// throws.
Decoded<ClassifyRequest> decode_classify(const std::string& body, const DecodeLimits& limits);

/// Decodes an explain body: one episode object in the format `cohex explain --episode` reads
/// (explain/episode.h), or {"episode": {...}, "rules_first"?: bool, "free_text"?: bool}.
struct ExplainRequest {
  explain::Episode episode;
  bool rules_first = false;  // as `cohex explain --rules-first`
  bool free_text = false;    // as `cohex explain --free-text`
};

/// Decodes an explain body (see ExplainRequest), or episode `index` of an array of them (as
/// `cohex datagen --episodes` writes; an index outside it is a 400 about "index"); errors are
/// the episode reader's, as 400 with the field it names. Never throws.
Decoded<ExplainRequest> decode_explain(const std::string& body,
                                       const DecodeLimits& limits,
                                       int index = 0);

/// The nesting depth of the JSON text's arrays and objects (brackets outside strings), so that
/// a body like "[[[[…" is refused before a recursive parser or destructor sees it.
int json_depth(const std::string& text);

}  // namespace cohex::serve
