#include "model/runtime.h"

#include <malloc.h>
#include <torch/torch.h>

#include <thread>

namespace cohex::model {

void set_threads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads);
}

void configure_allocator() {
  // 32 MiB is glibc's largest mmap threshold on 64-bit; only bigger blocks are still mapped.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  // Keep up to 1 GiB of freed memory at the top of the heap instead of trimming it.
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // Grow the heap in 64 MiB steps, so a growing batch does not fault page by page.
  mallopt(M_TOP_PAD, 64 << 20);
}

int num_threads() { return torch::get_num_threads(); }

}  // namespace cohex::model
