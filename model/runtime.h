#pragma once
// Process-wide LibTorch settings.

namespace cohex::model {

/// Sets LibTorch's intra-op thread count: `threads` > 0 as given, 0 = the machine's cores
/// (Debian's LibTorch otherwise defaults to 1 thread). Inter-op threads are set to 1.
void set_threads(int threads);

/// The intra-op thread count in effect.
int num_threads();

}  // namespace cohex::model
