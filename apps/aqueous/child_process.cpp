#include "child_process.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/common/progress.hpp"

#include <fstream>

#include "common_options.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <string>
#include <sstream>
#include <stdexcept>

namespace aqueous::app {

ChildResult run_self_silenced(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Stopwatch clock;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDOUT_FILENO);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  // Peak memory: the child's own high-water mark (VmHWM), polled while it runs and read only
  // once it runs the new program (its cmdline is args). wait4's ru_maxrss would also count this
  // process's resident size at the fork, which is large after a flow build.
  std::string expected;
  for (const auto& a : args) expected += a + '\0';
  const std::string cmdline_path = "/proc/" + std::to_string(pid) + "/cmdline";
  double polled_peak_mb = 0.0;
  int status = 0;
  rusage ru{};
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &ru);
    if (done == pid || done < 0) break;
    std::ifstream cmd(cmdline_path, std::ios::binary);
    const std::string now((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    if (now == expected) polled_peak_mb = std::max(polled_peak_mb, process_peak_rss_mb(pid));
    usleep(20000);
  }
  ChildResult r;
  r.wall_s = clock.seconds();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // A child too short to be polled keeps the rusage value (an upper bound).
  r.peak_rss_mb = polled_peak_mb > 0.0 ? polled_peak_mb : static_cast<double>(ru.ru_maxrss) / 1024.0;
  return r;
}

std::vector<std::string> split_comma_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

eye::MeshStudyRunner child_mesh_study_runner(const std::string& config, const std::vector<std::string>& overrides,
                                             bool quiet) {
  return [config, overrides, quiet](const std::string& preset, const std::string& dir) {
    std::vector<std::string> args = {"aqueous", "flow", "--config", config, "--preset", preset, "--out", dir};
    if (quiet) args.push_back("--quiet");  // else the child's progress goes to our stderr
    for (const auto& o : overrides) args.insert(args.end(), {"--set", o});
    const ChildResult c = run_self_silenced(args);
    if (c.exit_code != 0)
      throw SolverError("mesh study: 'aqueous flow --preset " + preset + "' failed with exit code " +
                        std::to_string(c.exit_code) + " (its message is above)");
    std::ifstream in(dir + "/flow_summary.json");
    return eye::MeshStudyCase{nlohmann::json::parse(in), c.wall_s, c.peak_rss_mb};
  };
}

}  // namespace aqueous::app
