#pragma once
// What the running process has used, for the benches' and commands' memory figures.

namespace pif {

// The process's peak resident memory so far, MiB (/proc/self/status VmHWM, else getrusage);
// 0 where unknown.
double PeakRssMb();

}  // namespace pif
