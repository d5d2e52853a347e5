#include "phasebench/core/memory.h"

#include <malloc.h>

namespace phasebench {
void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks up to 256 MB from the heap
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // the heap keeps up to 512 MB free before shrinking
}
}  // namespace phasebench
