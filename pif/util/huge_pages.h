#pragma once
// Transparent huge pages for large buffers. On a virtual machine a 4 KB page fault costs ~10 µs, so
// the first touch of a fresh 80 MB image (20,000 faults) can cost more than the work done on it;
// with 2 MB pages it is 40 faults. Linux's default THP mode ("madvise") grants them only to
// ranges that ask.
#include <cstddef>

namespace pif {

// Asks the kernel for huge pages on the whole 2 MB pages inside [data, data + bytes) when the range
// is at least kHugePageAdviceBytes; does nothing elsewhere, on other systems, or if refused. Call
// it on memory not yet touched (after reserve, before the first write).
void AdviseHugePages(void* data, size_t bytes);

// Buffers below this size are left to ordinary pages (at most a few hundred faults).
constexpr size_t kHugePageAdviceBytes = size_t{4} << 20;

}  // namespace pif
