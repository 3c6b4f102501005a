#pragma once
// The model card (README.md) that `cohex export` writes beside the weights, as the Hugging Face
// Hub shows it: what the model is, what it was trained from and on, with which recipe, how well
// it scored, which cohex made it, and the paper to cite.

#include <filesystem>
#include <optional>
#include <string>

#include "core/json_fields.h"

namespace cohex::train {

/// The Transformers version whose folder format cohex writes, recorded as config.json's
/// `transformers_version` (the hf-tiny golden fixtures of the test fixtures folder were saved by
/// it).
inline constexpr const char kTransformersFormatVersion[] = "4.27.1";

/// The BibTeX entry of the paper cohex reproduces (Pramanick & Rossi, IROS 2024).
extern const char kPaperBibtex[];

/// The training run a model folder belongs to: `model_dir` itself when it is a `cohex train`
/// output_dir, else its parent when that is one (`model_dir` a best/, final/ or
/// checkpoint-<step>/ of it); nullopt otherwise (e.g. a downloaded Hugging Face folder).
std::optional<std::filesystem::path> training_run_of(const std::filesystem::path& model_dir);

/// The model card of the exported folder made from `source` with config.json `config`: model
/// type and labels; when `run` (training_run_of) is known, the base model (model.init), the
/// data files, the recipe (run_info.json's config) and the best and final scores
/// (metrics.json), each part left out when its file is missing; the cohex version and commit
/// of the export and of the training; and the paper's citation. Markdown with the Hub's YAML
/// front matter.
std::string model_card(const Json& config,
                       const std::filesystem::path& source,
                       const std::optional<std::filesystem::path>& run);

}  // namespace cohex::train
