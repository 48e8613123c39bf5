// aqueous — command-line entry point. Each subcommand lives in cmd_<name>.cpp;
// this file only dispatches and turns errors into one line and an exit code:
//   0 success, 2 bad input or a solver failure the user can act on, 1 internal error,
//   128 + signal for SIGINT / SIGTERM / SIGHUP (130, 143, 129), after removing this
//   process's temporaries (io/temporaries.hpp): what Ctrl-C, `timeout` and a scheduler send.
#include "aqueous/common/error.hpp"
#include "aqueous/common/printable.hpp"
#include "aqueous/io/temporaries.hpp"
#include "common_options.hpp"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <cerrno>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

namespace {
int stop_pipe[2] = {-1, -1};

/// Async-signal-safe: hands the signal number to the stop thread.
extern "C" void on_stop_signal(int sig) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(stop_pipe[1], &byte, 1);
  errno = saved;
}

/// A handler only writes the signal to a pipe (any thread may take it, e.g. one a library
/// started before main); a waiting thread, where removing files and printing are safe, then
/// removes this process's temporaries, prints one line and exits. SIGINT and SIGHUP stay
/// ignored if they were ignored on entry (a background job, nohup).
void handle_stop_signals(const std::atomic<const char*>* command_name) {
  if (::pipe2(stop_pipe, O_CLOEXEC) != 0) return;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (sig != SIGTERM && ::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
  std::thread([command_name]() {
    unsigned char byte = 0;
    while (::read(stop_pipe[0], &byte, 1) != 1)
      if (errno != EINTR) return;
    const int sig = byte;
    const int removed = aqueous::io::remove_registered_temporaries();
    const char* abbrev = sigabbrev_np(sig);
    std::fprintf(stderr, "aqueous %s: stopped by SIG%s; %d temporary file(s) removed, no partial output left\n",
                 command_name->load(), abbrev ? abbrev : "?", removed);
    std::fflush(stderr);
    std::_Exit(128 + sig);
  }).detach();
}
}  // namespace

int main(int argc, char** argv) {
  static std::atomic<const char*> name{"aqueous"};
  handle_stop_signals(&name);
  CLI::App root{"aqueous: aqueous-humour flow and ocular drug transport in the anterior segment\n"
                "(full-order FE model after Begum et al. and the POD-Galerkin reduced models it trains)"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "aqueous 0.1.0");
  root.footer("Example: aqueous run --config paper --preset coarse --out out/paper\n"
              "Run 'aqueous <command> --help' for the options of a command.");

  std::vector<aqueous::app::Command> commands = {
      aqueous::app::add_run_command(root),
      aqueous::app::add_mesh_command(root),
      aqueous::app::add_heat_command(root),
      aqueous::app::add_flow_command(root),
      aqueous::app::add_bench_command(root),
      aqueous::app::add_mesh_study_command(root),
      aqueous::app::add_transport_command(root),
      aqueous::app::add_compare_routes_command(root),
      aqueous::app::add_train_command(root),
      aqueous::app::add_query_command(root),
      aqueous::app::add_verify_command(root),
      aqueous::app::add_explore_command(root),
      aqueous::app::add_particles_command(root),
      aqueous::app::add_saccade_command(root),
      aqueous::app::add_reproduce_command(root),
  };

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help, --version
    // one line, as for every other bad input (CLI11's own message adds a second)
    const auto parsed = root.get_subcommands();
    const std::string command = parsed.empty() ? std::string() : " " + parsed.front()->get_name();
    std::cerr << "aqueous" << command << ": error: " << aqueous::printable_line(e.what(), 600) << " (see 'aqueous"
              << command << " --help')" << std::endl;
    return 2;
  }
  try {
    for (const auto& c : commands)
      if (c.app->parsed()) {
        name = c.app->get_name().c_str();
        return c.run();
      }
  } catch (const aqueous::InputError& e) {
    std::cerr << "aqueous " << name << ": error: " << aqueous::printable_line(e.what(), 2000) << std::endl;
    return 2;
  } catch (const aqueous::SolverError& e) {
    std::cerr << "aqueous " << name << ": solver failed: " << aqueous::printable_line(e.what(), 2000) << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "aqueous " << name << ": internal error: " << aqueous::printable_line(e.what(), 2000) << std::endl;
    return 1;
  }
  return 1;
}
