#include "semslam/core/memory.h"

#ifdef __linux__
#include <malloc.h>
#endif

namespace semslam {

void RetainFreedHeapMemory() {
#ifdef __linux__
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

}  // namespace semslam
