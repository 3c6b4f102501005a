#include "train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <regex>

#include "core/error.h"
#include "core/file_util.h"

namespace cohex::train {
namespace fs = std::filesystem;

namespace {

constexpr const char* kStateFile = "trainer_state.json";
constexpr const char* kOptimizerFile = "optimizer.safetensors";
constexpr const char* kLogFile = "train_log.jsonl";

// Complete checkpoints by step, ascending.
std::vector<std::pair<long long, fs::path>> complete_checkpoints(const fs::path& output_dir) {
  std::vector<std::pair<long long, fs::path>> out;
  std::error_code ec;
  if (!fs::is_directory(output_dir, ec)) return out;
  static const std::regex kName("checkpoint-([0-9]{1,15})");
  for (const auto& entry : fs::directory_iterator(output_dir, ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || !std::regex_match(name, m, kName)) continue;
    if (!fs::is_regular_file(entry.path() / kStateFile)) continue;
    out.emplace_back(std::stoll(m[1].str()), entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::string checkpoint_name(long long step) { return "checkpoint-" + std::to_string(step); }

std::optional<fs::path> newest_checkpoint(const fs::path& output_dir) {
  auto all = complete_checkpoints(output_dir);
  if (all.empty()) return std::nullopt;
  return all.back().second;
}

void remove_stale_temporaries(const fs::path& output_dir) {
  std::error_code ec;
  if (!fs::is_directory(output_dir, ec)) return;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(output_dir, ec)) {
    const std::string name = entry.path().filename().string();
    // temp_sibling names: "." + name + ".tmp-" + pid + "-" + counter
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos) {
      stale.push_back(entry.path());
    }
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
}

void prune_checkpoints(const fs::path& output_dir, int keep) {
  if (keep <= 0) return;
  auto all = complete_checkpoints(output_dir);
  std::error_code ec;
  for (size_t i = 0; i + static_cast<size_t>(keep) < all.size(); ++i) {
    // Renamed to a temporary sibling first (atomic), then removed: a kill during the removal
    // leaves a hidden temporary that remove_stale_temporaries clears, never a checkpoint-N
    // that still has its state file but lacks weights.
    const fs::path doomed = temp_sibling(all[i].second);
    fs::rename(all[i].second, doomed, ec);
    fs::remove_all(ec ? all[i].second : doomed, ec);
  }
}

void write_checkpoint(const fs::path& dir,
                      const std::function<void(const fs::path&)>& save_model,
                      const CheckpointState& state) {
  write_dir_atomic(dir, [&](const fs::path& tmp) {
    save_model(tmp);
    model::write_safetensors(tmp / kOptimizerFile, state.optimizer, {{"format", "cohex-adamw-v1"}});
    write_file_atomic(tmp / kLogFile, state.log);
    // Written last: a folder holding trainer_state.json is complete even if it were copied by
    // hand, not only renamed.
    write_file_atomic(tmp / kStateFile, state.trainer_state.dump(2) + "\n");
  });
}

CheckpointState read_checkpoint(const fs::path& dir) {
  CheckpointState s;
  s.trainer_state = read_json_file((dir / kStateFile).string());
  if (!s.trainer_state.is_object()) {
    throw UserError((dir / kStateFile).string() + ": expected a JSON object");
  }
  s.optimizer = model::read_safetensors(dir / kOptimizerFile);
  s.log = read_file(dir / kLogFile);
  return s;
}

std::string cpu_rng_state() {
  auto gen = at::detail::getDefaultCPUGenerator();
  torch::Tensor state;
  {
    std::lock_guard<std::mutex> lock(gen.mutex());
    state = gen.get_state();
  }
  state = state.contiguous();
  const auto* bytes = state.data_ptr<uint8_t>();
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  hex.reserve(static_cast<size_t>(state.numel()) * 2);
  for (int64_t i = 0; i < state.numel(); ++i) {
    hex += kHex[bytes[i] >> 4];
    hex += kHex[bytes[i] & 0xf];
  }
  return hex;
}

void set_cpu_rng_state(const std::string& hex, const std::string& source) {
  auto nibble = [&](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    throw UserError(source + ": key \"rng_state\" is not a hex string");
  };
  if (hex.empty() || hex.size() % 2 != 0) {
    throw UserError(source + ": key \"rng_state\" is not a hex string");
  }
  torch::Tensor state = torch::empty({static_cast<int64_t>(hex.size() / 2)}, torch::kUInt8);
  auto* bytes = state.data_ptr<uint8_t>();
  for (size_t i = 0; i < hex.size() / 2; ++i) {
    bytes[i] = static_cast<uint8_t>(nibble(hex[2 * i]) * 16 + nibble(hex[2 * i + 1]));
  }
  auto gen = at::detail::getDefaultCPUGenerator();
  try {
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(state);
  } catch (const c10::Error&) {
    throw UserError(source + ": key \"rng_state\" is not a generator state of this LibTorch");
  }
}

}  // namespace cohex::train
