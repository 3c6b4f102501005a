#include "serve/model_slot.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "core/sha256.h"
#include "model/classifier.h"
#include "model/pair_io.h"
#include "model/predict.h"

namespace cohex::serve {

namespace fs = std::filesystem;

std::string folder_fingerprint(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  std::string listing;
  for (const std::string& name : names) {
    listing += name + " " + sha256_file_hex((fs::path(dir) / name).string()) + "\n";
  }
  return sha256_hex(listing);
}

std::shared_ptr<ServedModel> load_served_model(const std::string& dir,
                                               int max_length,
                                               model::Quantize quantize) {
  const auto start = std::chrono::steady_clock::now();
  if (!fs::is_directory(dir)) throw UserError("--model " + dir + ": no such folder");
  auto served = std::make_shared<ServedModel>();
  served->dir = dir;
  model::LoadOptions load;
  load.quiet = true;
  load.quantize = quantize;
  served->loaded = model::load_pretrained(dir, load);
  served->config = read_json_file((fs::path(dir) / "config.json").string());
  served->fingerprint = folder_fingerprint(dir);
  served->max_length = model::effective_max_length(*served->loaded.model, max_length);
  served->keys = model::prediction_keys(served->loaded.model->config());
  try {
    served->coherence = model::coherence_labels(served->loaded.model->config());
  } catch (const UserError&) {
    served->coherence.clear();  // labels that are not coherence names: classify only
  }
  // One forward pass before the model is published, so that the first request does not pay
  // LibTorch's first-call costs (and readyz means what it says).
  model::PredictOptions options;
  options.batch_size = 1;
  options.max_length = served->max_length;
  model::predict(*served->loaded.model, *served->loaded.tokenizer,
                 {{"the robot picked up the cup", "the cup is in the hand"}}, options);
  served->load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  served->loaded_at = std::chrono::system_clock::now();
  return served;
}

std::shared_ptr<ServedModel> ModelSlot::current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_;
}

void ModelSlot::publish(std::shared_ptr<ServedModel> model) {
  std::shared_ptr<ServedModel> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    old = std::move(model_);
    model_ = std::move(model);
  }
  // `old` is freed here, outside the lock, unless a request still holds it.
}

}  // namespace cohex::serve
