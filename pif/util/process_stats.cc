#include "pif/util/process_stats.h"

#include <sys/resource.h>

#include <fstream>
#include <sstream>
#include <string>

namespace pif {

double PeakRssMb() {
  // VmHWM is this address space's own peak. getrusage's ru_maxrss is not always: after a
  // posix_spawn (vfork) and exec it starts at the parent's peak.
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream in(line.substr(6));
    double kb = 0;
    if (in >> kb) return kb / 1024.0;
  }
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return u.ru_maxrss / 1024.0;  // kilobytes on Linux
}

}  // namespace pif
