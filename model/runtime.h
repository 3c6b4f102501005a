#pragma once
// Process-wide LibTorch settings.

namespace cohex::model {

/// Sets LibTorch's intra-op thread count: `threads` > 0 as given, 0 = the machine's cores
/// (Debian's LibTorch otherwise defaults to 1 thread). Inter-op threads are set to 1.
void set_threads(int threads);

/// Tunes glibc's allocator for LibTorch's pattern of many short-lived multi-megabyte tensors:
/// by default glibc serves them with mmap and returns freed memory to the kernel at once, so
/// every forward pass pays page faults for fresh zero pages (measured: 26% of a `cohex predict`
/// run in the kernel's fault handler, and 2.4x slower on the tiny DeBERTa fixture). Raising the
/// mmap and trim thresholds keeps freed blocks in the heap for reuse. Call once, early in main.
void configure_allocator();

/// The intra-op thread count in effect.
int num_threads();

}  // namespace cohex::model
