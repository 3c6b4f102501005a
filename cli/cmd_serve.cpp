// `cohex serve`: a model folder behind HTTP, for a robot stack to call (docs/serve.md).

#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "model/quantize.h"
#include "serve/server.h"

namespace cohex::cli {

void add_serve_command(CLI::App& app) {
  auto opts = std::make_shared<serve::ServeOptions>();
  auto* sub = app.add_subcommand(
      "serve",
      "Serve a model folder over HTTP (JSON in and out; docs/serve.md): POST /v1/classify "
      "(premise/hypothesis pairs, as cohex predict), POST /v1/explain (an episode, as cohex "
      "explain), GET /v1/model, /healthz, /readyz, /metrics (Prometheus), /openapi.json. "
      "Concurrent requests share forward passes; SIGTERM/SIGINT drain, SIGHUP reloads the "
      "folder");
  sub->add_option("--model", opts->model,
                  "Hugging Face model folder (config.json, weights, tokenizer files), loaded "
                  "again on SIGHUP or POST /v1/admin/reload")
      ->required();
  sub->add_option("--host", opts->host, "address to listen on (loopback unless told otherwise)")
      ->capture_default_str();
  sub->add_option("--port", opts->port, "TCP port; 0 = any free port (printed when bound)")
      ->capture_default_str()
      ->check(number_in_range(0, 65535));
  sub->add_option("--max-batch", opts->max_batch,
                  "pairs per forward pass at most; 1 = no batching (each pair's probabilities "
                  "then bit-identical to cohex predict --batch-size 1's)")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-wait-ms", opts->max_wait_ms,
                  "how long a pair waits for others to share its forward pass")
      ->capture_default_str()
      ->check(non_negative_number());
  const std::map<std::string, serve::BatchWait> waits = {{"arriving", serve::BatchWait::kArriving},
                                                         {"always", serve::BatchWait::kAlways}};
  sub->add_option("--batch-wait", opts->batch_wait,
                  "when a pair waits --max-wait-ms for others: arriving (while another request "
                  "is being read and tokenised; a lone client waits not at all) or always")
      ->transform(CLI::CheckedTransformer(waits, CLI::ignore_case))
      ->default_str("arriving");
  sub->add_option("--bucket-tokens", opts->bucket_tokens,
                  "pairs share a forward pass when their token lengths round up to the same "
                  "multiple of this (padding stays under it); 1 = equal lengths only")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--queue", opts->queue,
                  "pairs waiting for the model at most; a request that does not fit gets 503 "
                  "with Retry-After")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--deadline-ms", opts->deadline_ms,
                  "a request not answered within this many milliseconds gets 504")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-body-bytes", opts->max_body_bytes, "larger request bodies get 413")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-pairs", opts->max_pairs,
                  "pairs per classify request at most; more gets 413")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--max-length", opts->max_length,
                  "truncate each pair (longest_first) to this many tokens, special tokens "
                  "included; 0 = no truncation")
      ->capture_default_str()
      ->check(non_negative_number());
  add_quantize_option(sub, &opts->quantize);
  sub->add_option("--api-key-file", opts->api_key_file,
                  "file holding an API key: /v1/* then answer 401 without \"Authorization: "
                  "Bearer KEY\" or \"X-API-Key: KEY\"");
  sub->add_option("--drain-s", opts->drain_s,
                  "on SIGTERM/SIGINT: stop accepting, answer every accepted request and exit 0 "
                  "within this many seconds (exit 1 if some are still open)")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_option("--http-threads", opts->http_threads,
                  "connections served at once (a keep-alive connection holds one)")
      ->capture_default_str()
      ->check(positive_number());
  sub->callback([opts] {
    const int status = serve::run_serve(*opts);
    if (status != 0) std::exit(status);
  });
}

}  // namespace cohex::cli
