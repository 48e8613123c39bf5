#include "common_options.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/eye/eye_model.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char** environ;

namespace aqueous::app {

void add_scenario_options(CLI::App& cmd, ScenarioOptions& opts, bool out_required) {
  cmd.add_option("--config", opts.config, "scenario: a shipped name (paper, physiological) or a .toml path")
      ->capture_default_str();
  cmd.add_option("--preset", opts.preset, "mesh preset: tiny, coarse, normal, fine, finer (overrides mesh.preset)");
  cmd.add_option("--set", opts.overrides, "override a scenario key, e.g. --set geometry.pupil_radius_mm=2.0")
      ->take_all()->allow_extra_args(false);
  auto* out = cmd.add_option("--out", opts.out_dir, "output folder (created if missing)");
  if (out_required) out->required();
  cmd.add_flag("--quiet,-q", opts.quiet, "no progress messages on stderr");
}

scenario::Scenario ScenarioOptions::load() const {
  std::vector<std::string> all = overrides;
  if (!preset.empty()) all.push_back("mesh.preset=\"" + preset + "\"");
  return scenario::load_scenario(scenario::resolve_scenario_path(config), all);
}

std::function<void(const std::string&)> ScenarioOptions::logger() const {
  if (quiet)  // --quiet silences progress, not warnings (a damaged cache entry rebuilt)
    return [](const std::string& msg) {
      if (msg.rfind("warning:", 0) == 0) std::cerr << "  " << msg << std::endl;
    };
  return [](const std::string& msg) { std::cerr << "  " << msg << std::endl; };
}

void add_cache_option(CLI::App& cmd, std::string& cache) {
  cmd.add_option("--cache", cache, "cache folder of meshes and flow bases (default $AQUEOUS_CACHE or ~/.cache/aqueous)");
}

std::filesystem::path cache_root(const std::string& cache_option) {
  return cache_option.empty() ? eye::default_cache_root() : std::filesystem::path(cache_option);
}

std::shared_ptr<EnrichmentFlags> add_enrichment_options(CLI::App& cmd, const std::string& what) {
  auto f = std::make_shared<EnrichmentFlags>();
  cmd.add_flag("--enrich-field", f->enrich_field, "injection: " + what + " the field in span(basis, c0) (docs/rom.md)");
  cmd.add_option("--enrichment-vectors", f->vectors, "with --enrich-field: c0 and the next local Krylov vectors")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  return f;
}

std::array<double, 2> parse_range(const std::string& text, const std::string& key) {
  const auto colon = text.find(':');
  try {
    if (colon != std::string::npos) {
      std::size_t u1 = 0, u2 = 0;
      const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
      const double lo = std::stod(a, &u1), hi = std::stod(b, &u2);
      if (u1 == a.size() && u2 == b.size() && std::isfinite(lo) && std::isfinite(hi) && lo < hi) return {lo, hi};
    }
  } catch (const std::logic_error&) {
  }
  throw InputError(key + " '" + text + "': expected lo:hi with lo < hi");
}

namespace {
/// The figures script: the installed copy next to the executable's prefix, else the source tree's.
std::filesystem::path figures_script() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path script = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "share" / "aqueous" / "scripts" / "figures.py";
  if (ec || !fs::exists(script, ec)) script = fs::path(AQUEOUS_SOURCE_DIR) / "scripts" / "figures.py";
  return script;
}
}  // namespace

void draw_figures(const std::string& out_dir, const std::string& command) {
  FigureProcess figures(out_dir, command);
  figures.draw();
}

FigureProcess::FigureProcess(std::string out_dir, std::string command)
    : out_dir_(std::move(out_dir)), command_(std::move(command)) {
  // no shell between: the folder name reaches Python as it is, whatever characters it holds
  const std::string python = "/usr/bin/python3", script = figures_script().string();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);  // dup2 clears close-on-exec
  std::vector<std::string> args = {python, script, "--wait", out_dir_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);  // the child shares stdout and stderr
  const int failed = ::posix_spawn(&child_, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (failed != 0) {
    ::close(fds[1]);
    child_ = -1;
    return;
  }
  to_child_ = fds[1];
}

FigureProcess::~FigureProcess() {
  finish(false);  // end of input: the script exits without drawing
}

bool FigureProcess::finish(bool draw) {
  if (child_ < 0) return false;
  bool sent = false;
  if (draw) {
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
  }
  ::close(to_child_);
  int status = 0;
  while (::waitpid(child_, &status, 0) < 0 && errno == EINTR) {
  }
  child_ = -1;
  return sent && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void FigureProcess::draw() {
  if (!finish(true))
    std::fprintf(stderr, "aqueous %s: figures skipped (/usr/bin/python3 %s --wait %s failed)\n", command_.c_str(),
                 figures_script().c_str(), out_dir_.c_str());
}

}  // namespace aqueous::app
