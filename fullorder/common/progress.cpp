// Peak memory of the process (see progress.hpp).
#include "aqueous/common/progress.hpp"

#include <sys/resource.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace aqueous {

namespace {
double vm_hwm_mb(const std::string& status_path) {
  std::ifstream in(status_path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;  // kB
  return 0.0;
}
}  // namespace

double peak_rss_mb() {
  const double hwm = vm_hwm_mb("/proc/self/status");
  if (hwm > 0.0) return hwm;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double process_peak_rss_mb(int pid) { return vm_hwm_mb("/proc/" + std::to_string(pid) + "/status"); }

}  // namespace aqueous
