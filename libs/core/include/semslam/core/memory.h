// Process-level memory behaviour shared by the tools and benchmarks.
#pragma once

namespace semslam {

// Keeps freed heap memory in the process instead of returning it to the kernel: glibc otherwise
// mmaps large blocks and trims the heap, so per-frame image buffers fault their pages in again on
// every frame. On the shared 2-core VM those page faults cost ~20 ms of the ~22 ms OpenCV's
// goodFeaturesToTrack spent per 640x480 frame (docs/tools/vio_run.md). Linux only; a no-op
// elsewhere. Call once at start-up, before the first large allocation.
void RetainFreedHeapMemory();

}  // namespace semslam
