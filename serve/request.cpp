#include "serve/request.h"

#include <exception>
#include <regex>

#include "core/error.h"
#include "core/json_fields.h"
#include "core/json_scan.h"

namespace cohex::serve {

namespace {

constexpr const char* kBody = "request";

RequestError bad(std::string error, std::string field, int status = 400) {
  return RequestError{status, std::move(error), std::move(field)};
}

// "pairs[2]" from JsonFields' where "request: pairs[2]" and a key: "pairs[2].premise".
std::string field_path(const std::string& where, const std::string& key) {
  const std::string prefix = std::string(kBody) + ": ";
  std::string base = where.rfind(prefix, 0) == 0 ? where.substr(prefix.size()) : "";
  if (key.empty()) return base;
  return base.empty() ? key : base + "." + key;
}

// The field a UserError of the episode reader names: a JsonFields key, else the first
// `field "X"` of its message, else "episode" (the body's episode as a whole).
std::string field_of(const UserError& e, const std::string& episode_key) {
  if (const auto* k = dynamic_cast<const KeyError*>(&e)) {
    return episode_key.empty() ? k->key() : episode_key + "." + k->key();
  }
  static const std::regex kField(R"(field \"([^\"]+)\")");
  std::smatch m;
  const std::string what = e.what();
  if (std::regex_search(what, m, kField)) {
    return episode_key.empty() ? m[1].str() : episode_key + "." + m[1].str();
  }
  return episode_key.empty() ? "episode" : episode_key;
}

// The body as a JSON object, or the error: too deep, not JSON, not an object.
std::optional<Json> parse_body(const std::string& body,
                               const DecodeLimits& limits,
                               RequestError* error) {
  if (json_depth(body) > limits.max_depth) {
    *error = bad(std::string(kBody) + ": nested deeper than " + std::to_string(limits.max_depth) +
                     " arrays or objects",
                 "");
    return std::nullopt;
  }
  try {
    Json doc = parse_json(body, kBody);
    if (!doc.is_object()) {
      *error = bad(std::string(kBody) + ": expected a JSON object, got " + doc.type_name(), "");
      return std::nullopt;
    }
    return doc;
  } catch (const UserError& e) {
    *error = bad(e.what(), "");
    return std::nullopt;
  }
}

RequestPair decode_pair(const Json& item, const std::string& where) {
  if (!item.is_object()) {
    throw KeyError(where, "", "expected an object with \"premise\" and \"hypothesis\"",
                   std::string(", got ") + item.type_name());
  }
  RequestPair pair;
  JsonFields f(item, where);
  f.require("premise", &pair.premise);
  f.require("hypothesis", &pair.hypothesis);
  f.get("premise_type", &pair.premise_type);
  if (!pair.premise_type.empty() && pair.premise_type != "plan" &&
      pair.premise_type != "observation") {
    throw KeyError(where, "premise_type", "key \"premise_type\"",
                   " must be \"plan\" or \"observation\" (got \"" + pair.premise_type + "\")");
  }
  f.finish();
  return pair;
}

ClassifyRequest decode_classify_doc(const Json& doc) {
  ClassifyRequest request;
  JsonFields f(doc, kBody);
  f.get("rules_first", &request.rules_first);
  f.get("free_text", &request.free_text);
  Json pairs;
  f.require("pairs", &pairs);
  if (!pairs.is_array()) {
    throw KeyError(kBody, "pairs", "key \"pairs\"",
                   std::string(" must be an array of {\"premise\", \"hypothesis\"} objects (got ") +
                       pairs.type_name() + ")");
  }
  if (pairs.empty()) throw KeyError(kBody, "pairs", "key \"pairs\"", " is empty");
  for (size_t k = 0; k < pairs.size(); ++k) {
    request.pairs.push_back(
        decode_pair(pairs[k], std::string(kBody) + ": pairs[" + std::to_string(k) + "]"));
  }
  f.finish();
  if (request.free_text && !request.rules_first) {
    throw KeyError(kBody, "free_text", "key \"free_text\"",
                   " reads free text for rules_first; give both");
  }
  return request;
}

}  // namespace

int json_depth(const std::string& text) {
  int depth = 0;
  int deepest = 0;
  for_each_json_bracket(text, 0, [&](size_t, char c) {
    if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else {
      --depth;
    }
    return true;
  });
  return deepest;
}

Decoded<ClassifyRequest> decode_classify(const std::string& body, const DecodeLimits& limits) {
  Decoded<ClassifyRequest> out;
  std::optional<Json> doc = parse_body(body, limits, &out.error);
  if (!doc) return out;
  // Too many pairs is the server's limit, not a malformed body: 413 before anything is read.
  auto pairs = doc->find("pairs");
  if (pairs != doc->end() && pairs->is_array() &&
      pairs->size() > static_cast<size_t>(limits.max_pairs)) {
    out.error = bad(std::string(kBody) + ": key \"pairs\" has " + std::to_string(pairs->size()) +
                        " pairs, more than the server's " + std::to_string(limits.max_pairs) +
                        " per request (--max-pairs)",
                    "pairs", 413);
    return out;
  }
  try {
    out.value = decode_classify_doc(*doc);
  } catch (const KeyError& e) {
    out.error = bad(e.what(), field_path(e.where(), e.key()));
  } catch (const UserError& e) {
    out.error = bad(e.what(), "");
  } catch (const std::exception& e) {
    out.error = bad(std::string(kBody) + ": " + e.what(), "");
  }
  return out;
}

Decoded<ExplainRequest> decode_explain(const std::string& body,
                                       const DecodeLimits& limits,
                                       int index) {
  Decoded<ExplainRequest> out;
  // An array of episodes (as `cohex datagen --episodes` writes): its episode `index`.
  const size_t first = body.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && body[first] == '[' && json_depth(body) <= limits.max_depth) {
    Json array = Json::parse(body, nullptr, false);
    if (array.is_array()) {
      if (index < 0 || static_cast<size_t>(index) >= array.size()) {
        out.error = bad(std::string(kBody) + ": index " + std::to_string(index) +
                            " is out of range: the array holds " + std::to_string(array.size()) +
                            " episodes",
                        "index");
        return out;
      }
      return decode_explain(array[static_cast<size_t>(index)].dump(), limits, 0);
    }
  }
  std::optional<Json> doc = parse_body(body, limits, &out.error);
  if (!doc) return out;
  // {"episode": {...}, options} or the episode object itself.
  const bool wrapped = doc->contains("episode") && (*doc)["episode"].is_object();
  const std::string episode_key = wrapped ? "episode" : "";
  try {
    ExplainRequest request;
    if (wrapped) {
      JsonFields f(*doc, kBody);
      f.object("episode");
      f.get("rules_first", &request.rules_first);
      f.get("free_text", &request.free_text);
      f.finish();
      if (request.free_text && !request.rules_first) {
        throw KeyError(kBody, "free_text", "key \"free_text\"",
                       " reads free text for rules_first; give both");
      }
    }
    request.episode = explain::parse_episode(wrapped ? (*doc)["episode"] : *doc,
                                             std::string(kBody) + (wrapped ? ": episode" : ""));
    out.value = std::move(request);
  } catch (const KeyError& e) {
    const bool outer = e.where() == kBody;
    out.error = bad(e.what(), outer ? e.key() : field_of(e, episode_key));
  } catch (const UserError& e) {
    out.error = bad(e.what(), field_of(e, episode_key));
  } catch (const std::exception& e) {
    out.error = bad(std::string(kBody) + ": " + e.what(), episode_key);
  }
  return out;
}

}  // namespace cohex::serve
