// Peak memory of the process (see progress.hpp).
#include "aqueous/common/progress.hpp"

#include <sys/resource.h>

namespace aqueous {

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace aqueous
