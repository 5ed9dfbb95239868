// How the process's allocator treats large freed blocks, set once by each entry point (the lcagent
// binary, the Python module).
#pragma once

namespace lcagent {

// glibc hands large freed blocks back to the kernel (mmap above a threshold, trimming the heap top
// above another), so every no-grad VLM forward at batch > 1 re-faulted and re-zeroed its
// activations (README, "The VLM", has `lcagent bench vlm` both ways; from Python, batch 64 ran at
// half the binary's rate). Fixing both thresholds keeps up to 256 MiB of freed memory for reuse.
// Process-wide; a no-op on other C libraries.
void KeepFreedMemoryForReuse();

}  // namespace lcagent
