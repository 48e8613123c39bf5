#pragma once
// Helpers shared by the io tests: a fresh folder per test, file contents,
// and the system Python (with h5py) used as an independent reader.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace aqueous::io::test {

/// Empty folder <test output>/<suite>.<test>, so parallel ctest runs never collide.
inline std::filesystem::path fresh_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(AQUEOUS_TEST_OUTPUT_DIR) / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

/// Names of files in a folder (to check that no temporary is left).
inline std::string listing(const std::filesystem::path& dir) {
  std::string names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names += e.path().filename().string() + " ";
  return names;
}

/// The Debian python with h5py and numpy (plain `python3` may be another one).
inline constexpr const char* system_python = "/usr/bin/python3";

inline bool have_python_h5py() {
  static const bool ok = std::filesystem::exists(system_python) &&
                         std::system("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") == 0;
  return ok;
}

/// Runs `script` (written to dir/name) with the given arguments; returns the exit
/// code and puts stdout+stderr in `output`.
inline int run_python(const std::filesystem::path& dir, const std::string& name, const std::string& script,
                      const std::string& args, std::string& output) {
  const auto py = dir / name;
  const auto log = dir / (name + ".log");
  write_text(py, script);
  const std::string cmd = std::string(system_python) + " '" + py.string() + "' " + args + " > '" + log.string() +
                          "' 2>&1";
  const int rc = std::system(cmd.c_str());
  output = read_text(log);
  return rc;
}

}  // namespace aqueous::io::test
