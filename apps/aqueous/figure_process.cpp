// The figures process of a command (figure_process.hpp).
#include "figure_process.hpp"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char** environ;

namespace aqueous::app {
namespace {

/// The figures script: the installed copy next to the executable's prefix, else the source tree's.
std::filesystem::path figures_script() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path script = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "share" / "aqueous" / "scripts" / "figures.py";
  if (ec || !fs::exists(script, ec)) script = fs::path(AQUEOUS_SOURCE_DIR) / "scripts" / "figures.py";
  return script;
}

constexpr const char* kPython = "/usr/bin/python3";

}  // namespace

void draw_figures(const std::string& out_dir, const std::string& command) {
  FigureProcess figures(out_dir, command);
  figures.draw();
}

FigureProcess::FigureProcess(std::string out_dir, std::string command)
    : out_dir_(std::move(out_dir)), command_(std::move(command)) {
  // no shell between: the folder name reaches Python as it is, whatever characters it holds
  const std::string script = figures_script().string();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);  // dup2 clears close-on-exec
#if defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 34)
  posix_spawn_file_actions_addclosefrom_np(&actions, 3);  // nothing else of ours (HDF5 files, locks)
#endif
  std::vector<std::string> args = {kPython, script, "--wait", out_dir_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);  // the child shares stdout and stderr
  const int failed = ::posix_spawn(&child_, kPython, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (failed != 0) {
    ::close(fds[1]);
    child_ = -1;
    return;
  }
  to_child_ = fds[1];
}

FigureProcess::~FigureProcess() { finish(false); }

bool FigureProcess::finish(bool draw) {
  if (child_ < 0) return false;
  bool sent = false;
  if (draw) {
    std::fflush(nullptr);  // our lines before the script's
    // a script that died early closed the pipe: the write fails with EPIPE instead of a SIGPIPE
    // that would end this process (blocked in this thread, a pending one is taken back)
    sigset_t pipe_signal, old;
    sigemptyset(&pipe_signal);
    sigaddset(&pipe_signal, SIGPIPE);
    ::pthread_sigmask(SIG_BLOCK, &pipe_signal, &old);
    sent = ::write(to_child_, "draw\n", 5) == 5;
    if (!sent) {
      const timespec no_wait{};
      ::sigtimedwait(&pipe_signal, nullptr, &no_wait);
    }
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  } else {
    ::kill(child_, SIGTERM);  // no figures wanted: do not wait for matplotlib to load
  }
  ::close(to_child_);
  int status = 0;
  pid_t waited;
  while ((waited = ::waitpid(child_, &status, 0)) < 0 && errno == EINTR) {
  }
  child_ = -1;
  return sent && waited > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void FigureProcess::draw() {
  if (!finish(true))
    std::fprintf(stderr, "aqueous %s: figures skipped (%s %s --wait %s failed)\n", command_.c_str(), kPython,
                 figures_script().c_str(), out_dir_.c_str());
}

}  // namespace aqueous::app
