// Scenario loading: SI conversion of the shipped files, inheritance, overrides,
// and one clear error per kind of bad input.
#include "aqueous/common/error.hpp"
#include "aqueous/scenario/scenario.hpp"

#include "printable_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>

using aqueous::InputError;
using aqueous::scenario::load_scenario;
using aqueous::scenario::resolve_scenario_path;
using aqueous::test::printable_one_line;

namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(AQUEOUS_TEST_OUTPUT_DIR) / "scenario";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(Scenario, PaperValuesInSI) {
  const auto sc = load_scenario(resolve_scenario_path("paper"));
  EXPECT_EQ(sc.name, "paper");
  EXPECT_NEAR(sc.geometry.cornea_radius_m, 6.80e-3, 1e-15);
  EXPECT_NEAR(sc.geometry.pupil_radius_m, 1.75e-3, 1e-15);
  EXPECT_NEAR(sc.geometry.iris_lens_channel_m, 0.093e-3, 1e-15);
  EXPECT_NEAR(sc.geometry.inlet_area_m2, 20.5e-6, 1e-15);
  EXPECT_NEAR(sc.thermal.cornea_temperature_K, 310.15, 1e-12);
  EXPECT_NEAR(sc.thermal.wall_temperature_K, 307.15, 1e-12);
  // 2.5 uL/min = 2.5e-9 m^3 / 60 s; over 20.5 mm^2 that is the paper's v0 = 2.03 um/s.
  EXPECT_NEAR(sc.fluid.inflow_m3_s, 4.1666666666666667e-11, 1e-24);
  EXPECT_NEAR(sc.fluid.inflow_m3_s / sc.geometry.inlet_area_m2 * 1e6, 2.03, 0.005);
  EXPECT_NEAR(sc.fluid.iop_Pa, 27 * 133.322387415, 1e-9);
  EXPECT_NEAR(sc.fluid.gravity_direction.x(), -1.0, 0.0);
  EXPECT_NEAR(sc.drug.dose_kg, 1e-8, 1e-20);
  EXPECT_EQ(sc.mesh_preset, "fine");
}

TEST(Scenario, PhysiologicalInheritsAndFlipsTemperatures) {
  const auto paper = load_scenario(resolve_scenario_path("paper"));
  const auto phys = load_scenario(resolve_scenario_path("physiological"));
  EXPECT_EQ(phys.name, "physiological");
  EXPECT_NEAR(phys.thermal.cornea_temperature_K, paper.thermal.wall_temperature_K, 1e-12);
  EXPECT_NEAR(phys.thermal.wall_temperature_K, paper.thermal.cornea_temperature_K, 1e-12);
  EXPECT_NEAR(phys.geometry.lens_radius_m, paper.geometry.lens_radius_m, 0.0);
  ASSERT_EQ(phys.files.size(), 2u);
}

TEST(Scenario, OverridesApplyWithTypes) {
  const auto sc = load_scenario(resolve_scenario_path("paper"),
                                {"geometry.pupil_radius_mm=2.0", "fluid.posture=supine", "implant.enabled=true",
                                 "mesh.preset=\"tiny\"", "thermal.cornea_temperature_C=35"});
  EXPECT_NEAR(sc.geometry.pupil_radius_m, 2.0e-3, 1e-15);
  EXPECT_NEAR(sc.fluid.gravity_direction.z(), -1.0, 0.0);
  EXPECT_TRUE(sc.geometry.with_implant);
  EXPECT_EQ(sc.mesh_preset, "tiny");
  EXPECT_NEAR(sc.thermal.cornea_temperature_K, 308.15, 1e-12);
}

TEST(Scenario, BadInputNamesTheKey) {
  const auto paper = resolve_scenario_path("paper");
  auto m = message_of([&] { load_scenario(paper, {"geometry.pupil_radiu_mm=2"}); });
  EXPECT_NE(m.find("geometry.pupil_radiu_mm"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'geometry.pupil_radius_mm'"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"geometry.pupil_radius_mm=abc"}); });
  EXPECT_NE(m.find("geometry.pupil_radius_mm"), std::string::npos) << m;
  EXPECT_NE(m.find("a number"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"geometry.iris_thickness_mm=-0.4"}); });
  EXPECT_NE(m.find("geometry.iris_thickness_mm"), std::string::npos) << m;
  EXPECT_NE(m.find("positive"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"geometry.iris_lens_channel_mm=0"}); });
  EXPECT_NE(m.find("geometry.iris_lens_channel_mm"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"fluid.posture=sideways"}); });
  EXPECT_NE(m.find("fluid.posture"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"implant.porosity=1.5"}); });
  EXPECT_NE(m.find("implant.porosity"), std::string::npos) << m;

  m = message_of([&] { load_scenario(paper, {"no_equals_sign"}); });
  EXPECT_NE(m.find("no_equals_sign"), std::string::npos) << m;

  m = message_of([&] { load_scenario("/nonexistent/scenario.toml"); });
  EXPECT_NE(m.find("/nonexistent/scenario.toml"), std::string::npos) << m;
}

TEST(Scenario, FileErrorsNameTheFile) {
  const auto bad_syntax = write_temp("bad_syntax.toml", "name = \"x\"\n[geometry\n");
  auto m = message_of([&] { load_scenario(bad_syntax); });
  EXPECT_NE(m.find("bad_syntax.toml"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;

  const auto unknown = write_temp("unknown.toml", "extends = \"" + resolve_scenario_path("paper") +
                                                      "\"\n[geometry]\ncornea_radius = 6.8\n");
  m = message_of([&] { load_scenario(unknown); });
  EXPECT_NE(m.find("geometry.cornea_radius"), std::string::npos) << m;

  const auto missing = write_temp("missing.toml", "name = \"m\"\n");
  m = message_of([&] { load_scenario(missing); });
  EXPECT_NE(m.find("missing key"), std::string::npos) << m;
}

TEST(Scenario, PostureAsGravityVector) {
  const auto sc = load_scenario(resolve_scenario_path("paper"), {"fluid.posture=\"0,-3,-4\""});
  EXPECT_NEAR(sc.fluid.gravity_direction.x(), 0.0, 0.0);
  EXPECT_NEAR(sc.fluid.gravity_direction.y(), -0.6, 1e-15);
  EXPECT_NEAR(sc.fluid.gravity_direction.z(), -0.8, 1e-15);
  // The Boussinesq reference temperature is the outlet (wall) temperature.
  EXPECT_NEAR(sc.thermal.reference_temperature_K, sc.thermal.wall_temperature_K, 0.0);
  auto m = message_of([&] { load_scenario(resolve_scenario_path("paper"), {"fluid.posture=\"0,0,0\""}); });
  EXPECT_NE(m.find("fluid.posture"), std::string::npos) << m;
  m = message_of([&] { load_scenario(resolve_scenario_path("paper"), {"fluid.posture=\"1,2\""}); });
  EXPECT_NE(m.find("fluid.posture"), std::string::npos) << m;
}

TEST(Scenario, DeepNestingIsRefusedBeforeParsing) {
  // the TOML parser recurses per level: 10,000 nested arrays or 20,000 nested inline tables
  // overflowed the stack; 3,000 gave a message echoing the value over thousands of lines
  for (int depth : {3000, 10000}) {
    const auto path = write_temp("deep_array.toml", "name = " + std::string(depth, '[') + std::string(depth, ']') + "\n");
    const std::string m = message_of([&] { load_scenario(path); });
    EXPECT_NE(m.find("nested deeper than 32"), std::string::npos) << m.substr(0, 300);
    EXPECT_LT(m.size(), 400u);
    EXPECT_TRUE(printable_one_line(m));
  }
  std::string table = "x = ";
  for (int k = 0; k < 20000; ++k) table += "{a=";
  table += "1" + std::string(20000, '}') + "\n";
  const std::string m = message_of([&] { load_scenario(write_temp("deep_table.toml", table)); });
  EXPECT_NE(m.find("nested deeper than 32"), std::string::npos) << m.substr(0, 300);
  const std::string s = message_of([&] { load_scenario(resolve_scenario_path("paper"), {"name=" + std::string(5000, '[')}); });
  EXPECT_NE(s.find("nested deeper than 32"), std::string::npos) << s.substr(0, 300);
  // brackets inside strings and comments are text, not nesting
  const auto ok = write_temp("brackets_in_text.toml",
                             "extends = \"paper.toml\"\n# [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\nname = \"" +
                                 std::string(40, '[') + "\"\n");
  std::filesystem::copy_file(resolve_scenario_path("paper"), std::filesystem::path(ok).parent_path() / "paper.toml",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(load_scenario(ok).name, std::string(40, '['));
}

TEST(Scenario, BadBytesAreNotEchoed) {
  std::string garbage = "name = \"x\"\n\x01\x02\xff\xfe\r\n = = [\n";
  const std::string m = message_of([&] { load_scenario(write_temp("garbage.toml", garbage)); });
  EXPECT_NE(m.find("not valid TOML"), std::string::npos) << m;
  EXPECT_TRUE(printable_one_line(m)) << m;
  EXPECT_LT(m.size(), 600u);
}

TEST(Scenario, WrongTypeInAnOverrideIsRefusedEvenWhereALaterOverrideGivesTheKey) {
  // --set drug.dose_ug=abc --set drug.dose_ug=5: the first is an error, not replaced silently
  for (const std::vector<std::string>& overrides :
       {std::vector<std::string>{"drug.dose_ug=abc"}, {"drug.dose_ug=abc", "drug.dose_ug=5"},
        {"implant.enabled=3", "implant.enabled=false"}}) {
    const std::string m = message_of([&] { load_scenario(resolve_scenario_path("paper"), overrides); });
    EXPECT_NE(m.find("--set " + overrides[0]), std::string::npos) << m;
    EXPECT_NE(m.find("expected"), std::string::npos) << m;
  }
  // a text key takes the text as written (a numeric preset name is then an unknown preset)
  EXPECT_EQ(load_scenario(resolve_scenario_path("paper"), {"mesh.preset=3"}).mesh_preset, "3");
  // a key given twice: the same value is fine, two values are refused (neither wins silently)
  EXPECT_EQ(load_scenario(resolve_scenario_path("paper"), {"mesh.preset=tiny", "mesh.preset=\"tiny\""}).mesh_preset,
            "tiny");
  const std::string twice =
      message_of([&] { load_scenario(resolve_scenario_path("paper"), {"mesh.preset=coarse", "mesh.preset=\"tiny\""}); });
  EXPECT_NE(twice.find("'mesh.preset' given twice, as coarse and tiny"), std::string::npos) << twice;
}

TEST(Scenario, WrongTypeInAFileIsRefusedEvenWhereAnOverrideGivesTheKey) {
  // `mesh.preset = 3` passed when --preset (an override of mesh.preset) was given
  const auto path = write_temp("preset_number.toml", "extends = \"paper.toml\"\n[mesh]\npreset = 3\n");
  std::filesystem::copy_file(resolve_scenario_path("paper"), std::filesystem::path(path).parent_path() / "paper.toml",
                             std::filesystem::copy_options::overwrite_existing);
  for (const std::vector<std::string>& overrides : {std::vector<std::string>{}, {"mesh.preset=\"tiny\""}}) {
    const std::string m = message_of([&] { load_scenario(path, overrides); });
    EXPECT_NE(m.find("'mesh.preset' = 3"), std::string::npos) << m;
    EXPECT_NE(m.find("expected"), std::string::npos) << m;
  }
}
