#include "model/runtime.h"

#include <malloc.h>
#include <torch/torch.h>

#include <limits>
#include <thread>

namespace cohex::model {

void set_threads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads);
}

void configure_allocator() {
  // 32 MiB is glibc's largest mmap threshold on 64-bit, and blocks above it would still be
  // mapped afresh (and faulted in page by page) on every use: a DeBERTa-v3-base training step
  // allocates its 393 MB embedding gradient each time. No mmap at all: every block comes from
  // the heap, where freed blocks are reused.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_MMAP_MAX, 0);
  // Keep up to 2 GiB of freed memory at the top of the heap instead of trimming it.
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  // Grow the heap in 64 MiB steps, so a growing batch does not fault page by page.
  mallopt(M_TOP_PAD, 64 << 20);
}

int num_threads() { return torch::get_num_threads(); }

}  // namespace cohex::model
