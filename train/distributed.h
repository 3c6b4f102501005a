#pragma once
// Data-parallel training on torch.distributed's engine: a c10d TCPStore rendezvous
// and a Gloo process group, set up from torchrun's environment variables, so that torchrun,
// Slurm (srun with the variables set), mpirun wrappers, a shell loop or `cohex launch` can start
// the ranks. The training loop (train/loop.h) uses it for PyTorch DDP's semantics: weights
// broadcast from rank 0, each rank a DistributedSampler shard of every epoch, gradients averaged
// over ranks before clipping, rank 0 the only writer.
//
// c10d's headers stay in distributed.cpp: this header names only what the loop calls.

#include <torch/types.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cohex::train {

/// torchrun's variables: RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR,
/// MASTER_PORT.
struct DistEnv {
  int rank = 0;              // this process, 0 … world_size − 1
  int world_size = 1;        // processes in the job
  int local_rank = 0;        // this process on its host
  int local_world_size = 1;  // processes on this host
  std::string master_addr;   // the host of rank 0's TCPStore
  int master_port = 0;       // its port
};

/// The job's variables, or nullopt when WORLD_SIZE is unset (one process). UserError naming the
/// variable when one is missing, not a number, or inconsistent (RANK ≥ WORLD_SIZE, ...).
std::optional<DistEnv> dist_env_from_environment();

/// A Gloo process group over a TCPStore rendezvous at MASTER_ADDR:MASTER_PORT (rank 0 serves
/// it). Collectives throw (a UserError naming the rank that was lost when the peer closed its
/// connection) instead of hanging past `timeout_s`.
class ProcessGroup {
 public:
  ProcessGroup(const DistEnv& env, double timeout_s);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return env_.rank; }
  int world_size() const { return env_.world_size; }

  /// Copies rank 0's values of `tensors` into every rank's, in place.
  void broadcast(std::vector<torch::Tensor> tensors);

  /// The sum over ranks of `value`.
  double sum(double value);

  /// Replaces `t` (a contiguous float64 or int64 tensor) by its element-wise sum over ranks.
  void sum_in_place(torch::Tensor t);

  /// Starts replacing `t` by its element-wise sum over ranks and returns at once; the returned
  /// function waits for it to finish (a lost peer: the UserError of the other collectives). For
  /// all-reduces that overlap with backward (train/grad_reducer.h).
  std::function<void()> sum_in_place_async(torch::Tensor t);

  /// Rank 0's `text` on every rank (through the store, any length).
  std::string from_rank0(const std::string& key, const std::string& text);

  /// Every rank's `text`, in rank order (through the store).
  std::vector<std::string> gather(const std::string& key, const std::string& text);

  /// Waits until every rank has arrived.
  void barrier();

 private:
  struct Impl;
  DistEnv env_;
  std::unique_ptr<Impl> impl_;
  int64_t round_ = 0;  // distinguishes store keys of successive exchanges
};

/// A process group when the environment names a job of more than one process; nullptr
/// otherwise.
std::shared_ptr<ProcessGroup> process_group_from_environment(double timeout_s);

/// DistributedSampler's shard of `order` for `rank` of `world_size`: with drop_last false the
/// order is padded to a multiple of world_size by repeating it from its start, then rank r takes
/// positions r, r + world, r + 2·world, ...; with drop_last true the tail is cut instead. Every
/// rank's shard has the same length.
std::vector<int64_t> shard_order(const std::vector<int64_t>& order,
                                 int rank,
                                 int world_size,
                                 bool drop_last = false);

}  // namespace cohex::train
