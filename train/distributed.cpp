#include "train/distributed.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <vector>

#include "core/error.h"

namespace cohex::train {

namespace {

std::optional<std::string> env_value(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return std::nullopt;
  return std::string(v);
}

int env_int(const char* name, int fallback, bool required) {
  auto v = env_value(name);
  if (!v) {
    if (required) {
      throw UserError(fmt::format(
          "distributed training: {} is not set (WORLD_SIZE is: set RANK, WORLD_SIZE, MASTER_ADDR "
          "and MASTER_PORT as torchrun does, or start the ranks with `cohex launch`)",
          name));
    }
    return fallback;
  }
  try {
    size_t used = 0;
    const int n = std::stoi(*v, &used);
    if (used == v->size()) return n;
  } catch (const std::exception&) {
  }
  throw UserError(fmt::format("distributed training: {}=\"{}\" is not a whole number", name, *v));
}

// c10d's messages carry a C++ backtrace after their first line.
std::string first_line(const std::exception& e) {
  std::string message = e.what();
  const auto newline = message.find('\n');
  if (newline != std::string::npos) message.resize(newline);
  return message;
}

// How long the survivors of a failed collective wait for each other's roll call.
constexpr auto kRollCall = std::chrono::seconds(5);

// Which ranks are gone, after a collective failed: every survivor checks in under a key of the
// store and waits up to kRollCall for the others; a rank that never checks in is named (killed,
// crashed, stopped or unreachable). The store lives in rank 0's process, so when it cannot be
// reached rank 0 is the one lost. One failure ends the process, so the keys need no round.
std::string lost_ranks(const DistEnv& env, c10d::Store& store) {
  try {
    store.setTimeout(kRollCall);
    store.set(fmt::format("cohex/alive/{}", env.rank), std::vector<uint8_t>{1});
    std::vector<int> missing;
    const auto deadline = std::chrono::steady_clock::now() + kRollCall;
    for (int r = 0; r < env.world_size; ++r) {
      if (r == env.rank) continue;
      const std::string key = fmt::format("cohex/alive/{}", r);
      bool seen = store.check({key});
      while (!seen && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        seen = store.check({key});
      }
      if (!seen) missing.push_back(r);
    }
    if (missing.empty()) return "no rank is lost (every rank answered; a network fault?)";
    return fmt::format("rank{} {} {} stopped or {} unreachable (no answer within {} s)",
                       missing.size() > 1 ? "s" : "", fmt::join(missing, ", "),
                       missing.size() > 1 ? "have" : "has", missing.size() > 1 ? "are" : "is",
                       kRollCall.count());
  } catch (const std::exception&) {
    return "rank 0 has stopped or is unreachable (it holds the rendezvous store, which does "
           "not answer)";
  }
}

// A collective that failed because a peer went away: say so, which rank this is and which rank
// was lost.
[[noreturn]] void lost_peer(const DistEnv& env,
                            c10d::Store& store,
                            const std::string& what,
                            const std::exception& e) {
  const std::string message = first_line(e);
  throw UserError(fmt::format("distributed training, rank {}: {} failed: {} ({})", env.rank, what,
                              lost_ranks(env, store), message));
}

}  // namespace

std::optional<DistEnv> dist_env_from_environment() {
  if (!env_value("WORLD_SIZE")) return std::nullopt;
  DistEnv e;
  e.world_size = env_int("WORLD_SIZE", 1, true);
  if (e.world_size < 1) throw UserError("distributed training: WORLD_SIZE must be at least 1");
  e.rank = env_int("RANK", 0, true);
  if (e.rank < 0 || e.rank >= e.world_size) {
    throw UserError(fmt::format("distributed training: RANK={} is not in 0 … WORLD_SIZE−1 = {}",
                                e.rank, e.world_size - 1));
  }
  e.local_rank = env_int("LOCAL_RANK", e.rank, false);
  e.local_world_size = env_int("LOCAL_WORLD_SIZE", e.world_size, false);
  if (e.local_rank < 0 || e.local_rank >= e.local_world_size) {
    throw UserError(
        fmt::format("distributed training: LOCAL_RANK={} is not in 0 … LOCAL_WORLD_SIZE−1 = {}",
                    e.local_rank, e.local_world_size - 1));
  }
  if (e.world_size == 1) return e;
  auto addr = env_value("MASTER_ADDR");
  if (!addr) {
    throw UserError(
        "distributed training: MASTER_ADDR is not set (the host of rank 0, e.g. 127.0.0.1)");
  }
  e.master_addr = *addr;
  e.master_port = env_int("MASTER_PORT", 0, true);
  if (e.master_port < 1 || e.master_port > 65535) {
    throw UserError(fmt::format("distributed training: MASTER_PORT={} is not a port (1 … 65535)",
                                e.master_port));
  }
  return e;
}

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

ProcessGroup::ProcessGroup(const DistEnv& env, double timeout_s)
    : env_(env), impl_(std::make_unique<Impl>()) {
  const auto timeout =
      std::chrono::milliseconds(static_cast<int64_t>(std::max(1.0, timeout_s) * 1000));
  try {
    c10d::TCPStoreOptions options;
    options.port = static_cast<uint16_t>(env.master_port);
    options.isServer = env.rank == 0;
    options.numWorkers = env.world_size;
    options.waitWorkers = true;
    options.timeout = timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, options);
    auto gloo = c10d::ProcessGroupGloo::Options::create();
    gloo->timeout = timeout;
    // Loopback for a one-host job; otherwise the interface that reaches MASTER_ADDR's network
    // (Gloo's own choice from the hostname, as torch.distributed makes it).
    gloo->devices.push_back(env.master_addr == "127.0.0.1" || env.master_addr == "localhost"
                                ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                                : c10d::ProcessGroupGloo::createDefaultDevice());
    impl_->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, env.rank, env.world_size, gloo);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(fmt::format(
        "distributed training, rank {}: no rendezvous with {} ranks at {}:{} within {:.0f} s "
        "({})",
        env.rank, env.world_size, env.master_addr, env.master_port, timeout_s, first_line(e)));
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::broadcast(std::vector<torch::Tensor> tensors) {
  try {
    for (auto& t : tensors) {
      std::vector<at::Tensor> one = {t.detach()};
      impl_->group->broadcast(one)->wait();
    }
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "broadcast", e);
  }
}

double ProcessGroup::sum(double value) {
  std::vector<at::Tensor> t = {torch::tensor({value}, torch::kFloat64)};
  try {
    impl_->group->allreduce(t)->wait();
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "an all-reduce", e);
  }
  return t[0].item<double>();
}

void ProcessGroup::sum_in_place(torch::Tensor t) {
  std::vector<at::Tensor> one = {t};
  try {
    impl_->group->allreduce(one)->wait();
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "an all-reduce", e);
  }
}

std::function<void()> ProcessGroup::sum_in_place_async(torch::Tensor t) {
  std::vector<at::Tensor> one = {t};
  c10::intrusive_ptr<c10d::Work> work;
  try {
    work = impl_->group->allreduce(one);
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "the gradient all-reduce", e);
  }
  // The tensor list lives in the lambda until the wait: Gloo works on it meanwhile.
  return [this, work, one] {
    try {
      work->wait();
    } catch (const std::exception& e) {
      lost_peer(env_, *impl_->store, "the gradient all-reduce", e);
    }
  };
}

std::string ProcessGroup::from_rank0(const std::string& key, const std::string& text) {
  const std::string k = fmt::format("cohex/{}/{}", round_++, key);
  try {
    if (env_.rank == 0) {
      impl_->store->set(k, std::vector<uint8_t>(text.begin(), text.end()));
      return text;
    }
    const std::vector<uint8_t> v = impl_->store->get(k);
    return std::string(v.begin(), v.end());
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "the exchange of " + key, e);
  }
}

std::vector<std::string> ProcessGroup::gather(const std::string& key, const std::string& text) {
  const std::string base = fmt::format("cohex/{}/{}/", round_++, key);
  std::vector<std::string> out;
  try {
    impl_->store->set(base + std::to_string(env_.rank),
                      std::vector<uint8_t>(text.begin(), text.end()));
    for (int r = 0; r < env_.world_size; ++r) {
      const std::vector<uint8_t> v = impl_->store->get(base + std::to_string(r));
      out.emplace_back(v.begin(), v.end());
    }
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "the exchange of " + key, e);
  }
  return out;
}

void ProcessGroup::barrier() {
  try {
    impl_->group->barrier()->wait();
  } catch (const std::exception& e) {
    lost_peer(env_, *impl_->store, "a barrier", e);
  }
}

std::shared_ptr<ProcessGroup> process_group_from_environment(double timeout_s) {
  auto env = dist_env_from_environment();
  if (!env || env->world_size == 1) return nullptr;
  return std::make_shared<ProcessGroup>(*env, timeout_s);
}

std::vector<int64_t> shard_order(const std::vector<int64_t>& order,
                                 int rank,
                                 int world_size,
                                 bool drop_last) {
  const int64_t n = static_cast<int64_t>(order.size());
  const int64_t per_rank = drop_last ? n / world_size : (n + world_size - 1) / world_size;
  std::vector<int64_t> shard;
  shard.reserve(static_cast<size_t>(per_rank));
  for (int64_t k = 0; k < per_rank; ++k) {
    const int64_t position = rank + k * world_size;
    shard.push_back(order[static_cast<size_t>(n == 0 ? 0 : position % n)]);
  }
  return shard;
}

}  // namespace cohex::train
