// A seeded random-mutation loop over the shipped scenarios and the --set overrides (a
// deterministic stand-in for a coverage-guided fuzzer, run for a bounded count in ctest):
// every mutant loads or is refused with InputError carrying one printable line; nothing
// else escapes (no other exception, no crash, no hang). The corpus holds the inputs that
// once crashed or misled the loader.
#include "aqueous/common/error.hpp"
#include "aqueous/scenario/scenario.hpp"

#include "printable_check.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using aqueous::InputError;
using aqueous::scenario::load_scenario;
using aqueous::scenario::resolve_scenario_path;

namespace {

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A loader message: one printable line (printable_check.hpp), not empty, at most 1000 bytes.
bool printable_one_line(const std::string& m) {
  return aqueous::test::printable_one_line(m) && !m.empty() && m.size() <= 1000;
}

/// Pieces that reach the parser's and the loader's corners.
const std::vector<std::string>& dictionary() {
  static const std::vector<std::string> d = {
      "[", "]", "{", "}", "=", "\"", "'", "'''", "\"\"\"", ",", ".", "#", "\n", "\r\n", "\\", "\\u0000",
      "[[", "]]", "[geometry]", "[[x]]", "a.b.c", "1e308", "-1e308", "1e-320", "nan", "+inf", "-inf", "0",
      "-0.0", "9223372036854775808", "0x7fffffffffffffff", "true", "1979-05-27T07:32:00Z", "\x01", "\xff\xfe",
      "\xc3\x28", "extends = \"paper.toml\"", "extends = \"physiological.toml\"", "extends = \"/dev/zero\"",
      "preset = 3", std::string(40, '['), std::string(40, '{')};
  return d;
}

std::string mutate(std::string s, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const int n_edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < n_edits; ++e) {
    const std::size_t at = pick(s.size() + 1);
    switch (pick(6)) {
      case 0:  // flip a byte
        if (!s.empty()) s[std::min(at, s.size() - 1)] ^= static_cast<char>(1u << pick(8));
        break;
      case 1: s.insert(at, dictionary()[pick(dictionary().size())]); break;
      case 2: s.erase(at, pick(64)); break;
      case 3: s.resize(at); break;  // truncate
      case 4: {                     // repeat a stretch
        const std::size_t len = pick(200);
        s.insert(at, s.substr(at, len));
        break;
      }
      default: {  // replace a value: the text after the next '='
        const std::size_t eq = s.find('=', at);
        if (eq != std::string::npos) {
          const std::size_t end = s.find_first_of("#\n", eq + 1);
          s.replace(eq + 1, (end == std::string::npos ? s.size() : end) - eq - 1,
                    " " + dictionary()[pick(dictionary().size())] + " ");
        }
      }
    }
  }
  return s;
}

/// Loads and returns "" if accepted, the message if refused; fails the test on anything else.
std::string load_or_message(const std::string& path, const std::vector<std::string>& overrides, const std::string& what) {
  try {
    (void)load_scenario(path, overrides);
    return "";
  } catch (const InputError& e) {
    EXPECT_TRUE(printable_one_line(e.what())) << what << ": " << std::string(e.what()).substr(0, 400);
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not an InputError: " << e.what();
  }
  return "other";
}

std::filesystem::path fuzz_dir() {
  const auto dir = std::filesystem::path(AQUEOUS_TEST_OUTPUT_DIR) / "scenario_fuzz";
  std::filesystem::create_directories(dir);
  for (const char* name : {"paper", "physiological"})
    std::filesystem::copy_file(resolve_scenario_path(name), dir / (std::string(name) + ".toml"),
                               std::filesystem::copy_options::overwrite_existing);
  return dir;
}

}  // namespace

TEST(ScenarioFuzz, MutatedScenarioFilesLoadOrAreRefusedInOneLine) {
  const auto dir = fuzz_dir();
  std::mt19937_64 rng(20261218);
  int refused = 0, accepted = 0;
  for (const char* name : {"paper", "physiological"}) {
    const std::string base = read_file(dir / (std::string(name) + ".toml"));
    for (int k = 0; k < 300; ++k) {
      const std::string text = mutate(base, rng);
      const auto path = dir / "mutant.toml";
      std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
      const std::string m = load_or_message(path.string(), {}, std::string(name) + " mutant " + std::to_string(k));
      (m.empty() ? accepted : refused) += 1;
      if (::testing::Test::HasFailure()) {
        std::ofstream(dir / "failing_mutant.toml", std::ios::binary) << text;  // kept for a rerun
        FAIL() << "mutant kept as " << (dir / "failing_mutant.toml");
      }
    }
  }
  // both outcomes are reached: the loop exercises the loader, not only the parser's first error
  EXPECT_GT(refused, 50);
  EXPECT_GT(accepted, 10);
}

TEST(ScenarioFuzz, MutatedOverridesLoadOrAreRefusedInOneLine) {
  const auto dir = fuzz_dir();
  const std::string paper = (dir / "paper.toml").string();
  // keys of the shipped file, as --set takes them
  std::vector<std::string> keys;
  {
    std::istringstream in(read_file(paper));
    std::string line, section;
    while (std::getline(in, line)) {
      if (line.rfind("[", 0) == 0) section = line.substr(1, line.find(']') - 1) + ".";
      const auto eq = line.find('=');
      if (eq == std::string::npos || line[0] == '#' || line[0] == ' ') continue;
      std::string key = line.substr(0, eq);
      key.erase(key.find_last_not_of(" ") + 1);
      keys.push_back(section + key);
    }
  }
  ASSERT_GT(keys.size(), 40u);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 600; ++k) {
    const std::string key = keys[std::uniform_int_distribution<std::size_t>(0, keys.size() - 1)(rng)];
    const std::string value = mutate(dictionary()[std::uniform_int_distribution<std::size_t>(0, dictionary().size() - 1)(rng)], rng);
    (void)load_or_message(paper, {key + "=" + value}, "--set " + key + "=" + value);
    if (::testing::Test::HasFailure()) FAIL() << "at --set " << key << "=" << value;
  }
}

TEST(ScenarioFuzz, CorpusOfPastFailures) {
  const auto dir = fuzz_dir();
  const std::string paper = (dir / "paper.toml").string();
  const std::vector<std::string> corpus = {
      "name = " + std::string(10000, '[') + std::string(10000, ']'),
      "x = " + std::string(20000, '{'),
      "name = \"x\"\n\x01\x02\xff\xfe\r\n = = [\n",
      "extends = \"paper.toml\"\n[mesh]\npreset = 3\n",
      "extends = \"paper.toml\"\n[transport]\nt_star_end = 1e308\n",
      "extends = \"paper.toml\"\n[drug]\ndose_ug = 1e308\n",
      "extends = \"paper.toml\"\n[geometry]\npupil_radius_mm = [1, 2]\n",
      "extends = \"mutant.toml\"\n",  // extends itself
      "",
  };
  for (std::size_t k = 0; k < corpus.size(); ++k) {
    const auto path = dir / "mutant.toml";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << corpus[k];
    (void)load_or_message(path.string(), {}, "corpus " + std::to_string(k));
  }
  for (const std::string& set : std::vector<std::string>{"transport.t_star_end=1e308", "drug.dose_ug=nan", "mesh.preset=3",
                                 "geometry.pupil_radius_mm=[1,2]", "name=" + std::string(5000, '{')})
    (void)load_or_message(paper, {set}, "--set " + set.substr(0, 60));
}
