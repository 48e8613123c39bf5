// The study's steps (reproduce/study.hpp): a step that fails is recorded with its message,
// the other steps still run and keep their outputs, the report names the failure, and a
// rerun redoes the failed step only.
#include "aqueous/common/error.hpp"
#include "aqueous/reproduce/report.hpp"
#include "aqueous/reproduce/study.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace aqueous {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ReproduceSteps, AFailedStepIsRecordedAndTheOthersKeepTheirOutputs) {
  const fs::path out = fs::path(AQUEOUS_TEST_OUTPUT_DIR) / "failed-step";
  fs::remove_all(out);
  reproduce::ReproduceOptions o;
  o.preset = "tiny";
  o.out_dir = out.string();
  o.skip = {"routes", "saccade", "particles", "rom"};
  o.cache_root = out / "cache";
  int calls = 0;
  o.mesh_study_runner = [&calls](const std::string& preset, const std::string&) -> eye::MeshStudyCase {
    ++calls;
    throw SolverError("mesh study on '" + preset + "': no space left on device");
  };
  reproduce::check_options(o);
  const Log quiet = [](const std::string&) {};
  const nlohmann::json j = reproduce::run_reproduce(o, quiet);
  EXPECT_EQ(calls, 1);
  ASSERT_EQ(j["steps"]["mesh-study"]["status"], "failed");
  EXPECT_NE(j["steps"]["mesh-study"]["error"].get<std::string>().find("no space left on device"), std::string::npos);
  ASSERT_EQ(j["steps"]["flow"]["status"], "done");
  EXPECT_EQ(j["steps"]["routes"]["status"], "skipped");
  EXPECT_TRUE(fs::exists(out / "flow" / "step.json"));
  EXPECT_TRUE(fs::exists(out / "flow" / "upright" / "flow.h5"));
  EXPECT_FALSE(fs::exists(out / "mesh-study" / "step.json") &&
               read_text(out / "mesh-study" / "step.json").find("\"done\"") != std::string::npos);

  // The report lists the failed step with its message; Table 2 says why it has no figure.
  reproduce::write_report(out);
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("| mesh-study | failed |"), std::string::npos) << md.substr(0, 2000);
  EXPECT_NE(md.find("no space left on device"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "report.html"));

  // A rerun reuses the finished flow step and tries the failed one again.
  const auto flow_written = fs::last_write_time(out / "flow" / "step.json");
  const nlohmann::json again = reproduce::run_reproduce(o, quiet);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(again["steps"]["mesh-study"]["status"], "failed");
  EXPECT_EQ(again["steps"]["flow"]["status"], "done");
  EXPECT_EQ(fs::last_write_time(out / "flow" / "step.json"), flow_written);
}

}  // namespace
}  // namespace aqueous
