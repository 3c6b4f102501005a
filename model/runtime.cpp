#include "model/runtime.h"

#include <torch/torch.h>

#include <thread>

namespace cohex::model {

void set_threads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads);
}

int num_threads() { return torch::get_num_threads(); }

}  // namespace cohex::model
