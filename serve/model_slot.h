#pragma once
// The model `cohex serve` answers with, and its atomic replacement (SIGHUP, /v1/admin/reload):
// a loaded folder is immutable once published; a request holds the snapshot it started with, so
// a reload never shows it a half-loaded model and never fails it.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "model/auto.h"
#include "model/quantize.h"

namespace cohex::serve {

/// One loaded and warmed model folder.
struct ServedModel {
  std::string dir;                   // the folder, as given
  model::LoadedModel loaded;         // classifier and tokenizer
  Json config;                       // config.json as read
  std::string fingerprint;           // sha256 over the folder's files (name and content)
  int max_length = 512;              // effective truncation length (predict's rule)
  std::vector<std::string> keys;     // prediction_keys: C/E/N or the model's own names
  std::vector<Coherence> coherence;  // per output index; empty when labels do not map
  double load_seconds = 0;           // reading, building and the warm-up forward pass
  std::chrono::system_clock::time_point loaded_at;
};

/// Loads `dir` (model::load_pretrained), fingerprints it and runs one warm-up forward pass.
/// `max_length` as `cohex predict --max-length` (0: none), `quantize` as its --quantize.
/// UserError naming the folder and the file on failure.
std::shared_ptr<ServedModel> load_served_model(const std::string& dir,
                                               int max_length,
                                               model::Quantize quantize = model::Quantize::kNone);

/// sha256 of "NAME SHA256\n" over the regular files directly in `dir`, sorted by name.
std::string folder_fingerprint(const std::string& dir);

/// The published model. current() and publish() are safe from any thread.
class ModelSlot {
 public:
  std::shared_ptr<ServedModel> current() const;
  void publish(std::shared_ptr<ServedModel> model);

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<ServedModel> model_;
};

}  // namespace cohex::serve
