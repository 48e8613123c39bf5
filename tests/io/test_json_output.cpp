// JSON summaries and CSV tables: exact text, atomic publication.
#include "aqueous/io/json_output.hpp"

#include "aqueous/common/error.hpp"
#include "io_test_util.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>

namespace fs = std::filesystem;
using aqueous::InputError;
using namespace aqueous::io;
using namespace aqueous::io::test;

TEST(JsonOutput, PrettyPrintedAndParsesBack) {
  const fs::path p = fresh_dir() / "summary.json";
  nlohmann::json j;
  j["retention"] = 0.123456789012345678;
  j["n_steps"] = 200;
  j["route"] = "intracameral";
  j["quadrant_cv"] = {0.1, 0.2};
  j["not_a_number"] = std::numeric_limits<double>::quiet_NaN();
  write_json_atomic(p, j);
  const std::string text = read_text(p);
  EXPECT_EQ(text.substr(0, 4), "{\n  ");
  EXPECT_EQ(text.back(), '\n');
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back["retention"].get<double>(), 0.123456789012345678);  // exact round trip
  EXPECT_EQ(back["n_steps"].get<int>(), 200);
  EXPECT_EQ(back["route"], "intracameral");
  EXPECT_TRUE(back["not_a_number"].is_null());
  EXPECT_EQ(listing(p.parent_path()), "summary.json ");
}

TEST(JsonOutput, MissingFolderNamesPath) {
  const fs::path p = fresh_dir() / "missing" / "summary.json";
  try {
    write_json_atomic(p, nlohmann::json::object());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(CsvOutput, ExactText) {
  const fs::path p = fresh_dir() / "table.csv";
  CsvWriter csv(p, {"t_s", "mass_kg", "label, quoted"});
  csv.add_row({0.0, 1.0 / 3.0, 12345678901.0});  // 11 digits: rounded to 10
  csv.add_row({2e-12, -0.5, std::numeric_limits<double>::quiet_NaN()});
  csv.add_row({CsvCell{1.5}, CsvCell{std::string("say \"hi\"")}, CsvCell{std::string("a,b")}});
  EXPECT_EQ(csv.n_rows(), 3u);
  EXPECT_FALSE(fs::exists(p));
  csv.commit();
  EXPECT_EQ(read_text(p),
            "t_s,mass_kg,\"label, quoted\"\n"
            "0,0.3333333333,1.23456789e+10\n"
            "2e-12,-0.5,nan\n"
            "1.5,\"say \"\"hi\"\"\",\"a,b\"\n");
  EXPECT_EQ(listing(p.parent_path()), "table.csv ");
  EXPECT_EQ(csv.format(std::numbers::pi), "3.141592654");
}

TEST(CsvOutput, RowWidthMustMatchHeader) {
  const fs::path p = fresh_dir() / "table.csv";
  CsvWriter csv(p, {"a", "b"});
  EXPECT_THROW(csv.add_row({1.0, 2.0, 3.0}), std::invalid_argument);
  EXPECT_THROW(csv.add_row({1.0}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(p.parent_path() / "empty.csv", {}), std::invalid_argument);
}

TEST(CsvOutput, ReplacedOnlyOnCommit) {
  const fs::path dir = fresh_dir();
  const fs::path p = dir / "table.csv";
  write_text(p, "old\n");
  {
    CsvWriter csv(p, {"x"});
    csv.add_row({1.0});
  }  // not committed
  EXPECT_EQ(read_text(p), "old\n");
  EXPECT_EQ(listing(dir), "table.csv ");
  CsvWriter csv(p, {"x"});
  csv.add_row({2.0});
  EXPECT_EQ(read_text(p), "old\n");
  csv.commit();
  EXPECT_EQ(read_text(p), "x\n2\n");
  EXPECT_THROW(csv.add_row({3.0}), std::logic_error);
}

TEST(CsvOutput, MissingFolderNamesPath) {
  const fs::path p = fresh_dir() / "missing" / "table.csv";
  try {
    CsvWriter csv(p, {"x"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}
