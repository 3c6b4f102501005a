#include "serve/service.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/sha256.h"
#include "core/strings.h"
#include "explain/degenerate.h"
#include "explain/model_classifier.h"
#include "explain/refine.h"
#include "explain/rules_classifier.h"
#include "explain/run_explain.h"
#include "model/pair_io.h"
#include "rules/rule_checker.h"
#include "serve_openapi.h"
#include "serve_page.h"

namespace cohex::serve {

namespace {

constexpr const char* kJson = "application/json";

void send_json(httplib::Response& res, int status, const OrderedJson& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n", kJson);
}

// Compares two strings in time that depends on neither: their SHA-256 digests, byte by byte,
// without an early exit (so a wrong key's length or prefix is not told by the answer's time).
bool digests_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;  // both are 64 hex digits: never differs
  unsigned char diff = 0;
  for (size_t k = 0; k < a.size(); ++k) diff |= static_cast<unsigned char>(a[k] ^ b[k]);
  return diff == 0;
}

std::string iso_time(std::chrono::system_clock::time_point t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The request's deadline passed while an explain request waited for the model.
struct DeadlineExceeded : std::runtime_error {
  DeadlineExceeded() : std::runtime_error("deadline") {}
};

// The explanation procedure's classifier, through the batcher: each pair waits its turn with
// the classify requests, on the request's model snapshot.
class BatchedClassifier : public explain::PairClassifier {
 public:
  BatchedClassifier(Batcher& batcher,
                    std::shared_ptr<ServedModel> model,
                    Clock::time_point deadline)
      : batcher_(batcher), model_(std::move(model)), deadline_(deadline) {}

  explain::PairLabel classify(const std::string& premise, const std::string& hypothesis) override {
    const size_t length =
        model_->loaded.tokenizer->encode_pair(premise, hypothesis, model_->max_length)
            .input_ids.size();
    auto ticket = batcher_.submit(model_, {{premise, hypothesis}}, {length});
    if (!ticket) throw QueueFull();
    if (!ticket->wait_until(deadline_)) throw DeadlineExceeded();
    if (!ticket->error().empty()) throw std::runtime_error(ticket->error());
    return explain::pair_label_of(ticket->predictions().at(0), model_->coherence);
  }

  struct QueueFull : std::runtime_error {
    QueueFull() : std::runtime_error("queue full") {}
  };

 private:
  Batcher& batcher_;
  std::shared_ptr<ServedModel> model_;
  Clock::time_point deadline_;
};

}  // namespace

void send_error(httplib::Response& res,
                int status,
                const std::string& error,
                const std::string& field) {
  OrderedJson body;
  body["error"] = error;
  body["field"] = field.empty() ? OrderedJson(nullptr) : OrderedJson(field);
  send_json(res, status, body);
}

const std::vector<Route>& routes() {
  static const std::vector<Route> kRoutes = {
      {"POST", "/v1/classify", true, &Service::classify},
      {"POST", "/v1/explain", true, &Service::explain},
      {"GET", "/v1/model", true, &Service::model_info},
      {"POST", "/v1/admin/reload", true, &Service::reload},
      {"GET", "/healthz", false, &Service::healthz},
      {"GET", "/readyz", false, &Service::readyz},
      {"GET", "/metrics", false, &Service::metrics},
      {"GET", "/openapi.json", false, &Service::openapi},
      {"GET", "/", false, &Service::page},
  };
  return kRoutes;
}

Service::Service(const ServeOptions& options) : options_(options) {
  limits_.max_pairs = options.max_pairs;
  if (!options.api_key_file.empty()) {
    check_exists(options.api_key_file, "--api-key-file");
    const std::string key = trim(read_file(options.api_key_file));
    if (key.empty())
      throw UserError("--api-key-file " + options.api_key_file + ": the file is empty");
    key_digest_ = sha256_hex(key);
  }
  auto model = load_served_model(options.model, options.max_length, options.quantize);
  metrics_.set_model_load_seconds(model->load_seconds);
  slot_.publish(std::move(model));
  BatchOptions batch;
  batch.max_batch = options.max_batch;
  batch.max_wait = std::chrono::milliseconds(options.max_wait_ms);
  batch.queue = options.queue;
  batch.bucket_tokens = options.bucket_tokens;
  batch.wait = options.batch_wait;
  batcher_ = std::make_unique<Batcher>(batch, &metrics_);
}

bool Service::key_ok(const httplib::Request& req) const {
  std::string given = req.get_header_value("X-API-Key");
  const std::string auth = req.get_header_value("Authorization");
  if (given.empty() && auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
  return !given.empty() && digests_equal(sha256_hex(trim(given)), key_digest_);
}

void Service::dispatch(const Route& route, const httplib::Request& req, httplib::Response& res) {
  if (route.needs_key && !key_digest_.empty() && !key_ok(req)) {
    res.set_header("WWW-Authenticate", "Bearer");
    send_error(res, 401,
               std::string(route.path) +
                   ": this server needs its API key (--api-key-file), in an \"Authorization: "
                   "Bearer KEY\" or \"X-API-Key: KEY\" header");
    return;
  }
  metrics_.set_in_flight(++in_flight_);
  try {
    (this->*route.handler)(req, res);
  } catch (const DeadlineExceeded&) {
    send_error(res, 504,
               fmt::format("{}: not answered within the server's deadline of {} ms (--deadline-ms)",
                           route.path, options_.deadline_ms));
  } catch (const BatchedClassifier::QueueFull&) {
    res.set_header("Retry-After", "1");
    send_error(res, 503,
               fmt::format("{}: the server's queue is full ({} pairs, --queue); retry later",
                           route.path, options_.queue));
  } catch (const std::exception& e) {
    send_error(res, 500, std::string(route.path) + ": internal error: " + e.what());
  }
  metrics_.set_in_flight(--in_flight_);
}

void Service::classify(const httplib::Request& req, httplib::Response& res) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.deadline_ms);
  Batcher::Arrival arrival(*batcher_);
  Decoded<ClassifyRequest> decoded = decode_classify(req.body, limits_);
  if (!decoded.value) {
    return send_error(res, decoded.error.status, decoded.error.error, decoded.error.field);
  }
  const ClassifyRequest& request = *decoded.value;
  std::shared_ptr<ServedModel> served = slot_.current();
  std::vector<std::pair<std::string, std::string>> pairs;
  std::vector<size_t> lengths;
  for (const RequestPair& p : request.pairs) {
    lengths.push_back(
        served->loaded.tokenizer->encode_pair(p.premise, p.hypothesis, served->max_length)
            .input_ids.size());
    pairs.emplace_back(p.premise, p.hypothesis);
  }
  auto ticket = batcher_->submit(served, std::move(pairs), lengths, &arrival);
  if (!ticket) throw BatchedClassifier::QueueFull();
  if (!ticket->wait_until(deadline)) throw DeadlineExceeded();
  if (!ticket->error().empty()) throw std::runtime_error(ticket->error());
  rules::RuleCheckOptions check;
  check.free_text = request.free_text;
  OrderedJson results = OrderedJson::array();
  for (size_t k = 0; k < request.pairs.size(); ++k) {
    OrderedJson r = model::prediction_json(ticket->predictions()[k], served->keys);
    if (request.rules_first) {
      const RequestPair& p = request.pairs[k];
      PairRecord record;
      record.premise_type = p.premise_type;
      record.premise = p.premise;
      record.hypothesis = p.hypothesis;
      const rules::RuleCheck rule = rules::check_pair(record, check);
      r["rule_read"] = rule.label.has_value();
      r["rule_reason"] = rule.reason;
      r["fallback_label"] = r["label"];
      if (rule.label) r["label"] = to_string(*rule.label);
    }
    results.push_back(std::move(r));
  }
  OrderedJson body;
  body["results"] = std::move(results);
  body["model_fingerprint"] = served->fingerprint;
  send_json(res, 200, body);
}

void Service::explain(const httplib::Request& req, httplib::Response& res) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(options_.deadline_ms);
  const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
  if (format != "json" && format != "svg" && format != "html") {
    return send_error(res, 400, "format: expected json, svg or html (got \"" + format + "\")",
                      "format");
  }
  int index = 0;
  if (req.has_param("index")) {
    const std::string text = req.get_param_value("index");
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value < 0 || value > 1000000) {
      return send_error(res, 400, "index: expected an episode number from 0 (got \"" + text + "\")",
                        "index");
    }
    index = static_cast<int>(value);
  }
  Decoded<ExplainRequest> decoded = decode_explain(req.body, limits_, index);
  if (!decoded.value) {
    return send_error(res, decoded.error.status, decoded.error.error, decoded.error.field);
  }
  std::shared_ptr<ServedModel> served = slot_.current();
  if (served->coherence.empty()) {
    return send_error(res, 409,
                      served->dir +
                          ": /v1/explain needs a model whose labels name coherence classes "
                          "(entailment/neutral/contradiction or E/N/C)");
  }
  const ExplainRequest& request = *decoded.value;
  BatchedClassifier model(*batcher_, served, deadline);
  explain::RulesFirstOptions rules_options;
  rules_options.free_text = request.free_text;
  explain::RulesFirstClassifier rules_first(model, rules_options);
  explain::PairClassifier& classifier = request.rules_first
                                            ? static_cast<explain::PairClassifier&>(rules_first)
                                            : static_cast<explain::PairClassifier&>(model);
  explain::ExplainOptions options;
  options.model = served->dir;
  options.episode = "request";
  options.max_length = served->max_length;
  options.rules_first = request.rules_first;
  options.rules_free_text = request.free_text;
  const explain::ExplanationResult result =
      explain::explain_episode(request.episode, classifier, options.refine);
  const std::string warning = explain::degeneracy_warning(explain::model_degeneracy({&result}));
  explain::ExplanationFiles files =
      explain::render_explanation(request.episode, result, options, 0, warning);
  res.status = 200;
  if (format == "svg") {
    res.set_content(files.svg, "image/svg+xml");
  } else if (format == "html") {
    res.set_content(files.html, "text/html; charset=utf-8");
  } else {
    res.set_content(files.json, kJson);
  }
}

void Service::model_info(const httplib::Request&, httplib::Response& res) {
  std::shared_ptr<ServedModel> served = slot_.current();
  OrderedJson body;
  body["dir"] = served->dir;
  body["fingerprint"] = served->fingerprint;
  body["model_type"] = served->loaded.model->config().model_type;
  body["labels"] = served->loaded.model->config().id2label;
  body["keys"] = served->keys;
  body["max_length"] = served->max_length;
  body["quantize"] = model::quantize_name(options_.quantize);
  body["load_seconds"] = served->load_seconds;
  body["loaded_at"] = iso_time(served->loaded_at);
  body["config"] = served->config;
  send_json(res, 200, body);
}

void Service::healthz(const httplib::Request&, httplib::Response& res) {
  send_json(res, 200, {{"status", "ok"}});
}

void Service::readyz(const httplib::Request&, httplib::Response& res) {
  if (draining_) return send_json(res, 503, {{"status", "draining"}});
  send_json(res, 200, {{"status", "ready"}, {"fingerprint", slot_.current()->fingerprint}});
}

void Service::metrics(const httplib::Request&, httplib::Response& res) {
  metrics_.set_queue_depth(batcher_->depth());
  res.status = 200;
  res.set_content(metrics_.exposition(), "text/plain; version=0.0.4; charset=utf-8");
}

void Service::openapi(const httplib::Request&, httplib::Response& res) {
  res.status = 200;
  res.set_content(kOpenApiJson, kJson);
}

void Service::page(const httplib::Request&, httplib::Response& res) {
  res.status = 200;
  res.set_content(kPageHtml, "text/html; charset=utf-8");
}

std::string Service::reload_model() {
  std::lock_guard<std::mutex> lock(reload_mutex_);
  try {
    auto model = load_served_model(options_.model, options_.max_length, options_.quantize);
    const std::string fingerprint = model->fingerprint;
    metrics_.set_model_load_seconds(model->load_seconds);
    slot_.publish(std::move(model));
    metrics_.record_reload(true);
    std::fprintf(stderr, "cohex serve: reloaded %s (fingerprint %s)\n", options_.model.c_str(),
                 fingerprint.substr(0, 12).c_str());
    return "";
  } catch (const std::exception& e) {
    metrics_.record_reload(false);
    const std::string why =
        fmt::format("reload of {} failed, still serving the model of fingerprint {}: {}",
                    options_.model, slot_.current()->fingerprint.substr(0, 12), e.what());
    std::fprintf(stderr, "cohex serve: %s\n", why.c_str());
    return why;
  }
}

void Service::reload(const httplib::Request&, httplib::Response& res) {
  const std::string why = reload_model();
  if (!why.empty()) return send_error(res, 500, why);
  std::shared_ptr<ServedModel> served = slot_.current();
  send_json(res, 200,
            {{"status", "reloaded"},
             {"fingerprint", served->fingerprint},
             {"load_seconds", served->load_seconds}});
}

}  // namespace cohex::serve
