// AtomicFile, write_text_atomic, ensure_output_dir: outputs appear whole or not at all.
#include "aqueous/io/atomic_file.hpp"

#include "aqueous/common/error.hpp"
#include "io_test_util.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

namespace fs = std::filesystem;
using aqueous::InputError;
using namespace aqueous::io;
using namespace aqueous::io::test;

TEST(AtomicFile, TemporaryIsPathPlusPid) {
  const fs::path dir = fresh_dir();
  AtomicFile f(dir / "a.json");
  EXPECT_EQ(f.temp_path().string(), (dir / "a.json").string() + ".tmp-" + std::to_string(::getpid()));
  EXPECT_EQ(f.path(), dir / "a.json");
}

TEST(AtomicFile, DestroyedWithoutCommitLeavesNothing) {
  const fs::path dir = fresh_dir();
  fs::path temp;
  {
    AtomicFile f(dir / "a.txt");
    temp = f.temp_path();
    write_text(temp, "partial");
    ASSERT_TRUE(fs::exists(temp));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(dir / "a.txt"));
  EXPECT_EQ(listing(dir), "");
}

TEST(AtomicFile, CommitPublishesAndRemovesTemporary) {
  const fs::path dir = fresh_dir();
  AtomicFile f(dir / "a.txt");
  write_text(f.temp_path(), "whole");
  f.commit();
  EXPECT_TRUE(f.committed());
  EXPECT_EQ(read_text(dir / "a.txt"), "whole");
  EXPECT_FALSE(fs::exists(f.temp_path()));
}

TEST(AtomicFile, ExistingFileReplacedOnlyOnCommit) {
  const fs::path dir = fresh_dir();
  const fs::path p = dir / "a.txt";
  write_text(p, "old");
  {
    AtomicFile f(p);
    write_text(f.temp_path(), "abandoned");
    EXPECT_EQ(read_text(p), "old");
  }
  EXPECT_EQ(read_text(p), "old");
  AtomicFile f(p);
  write_text(f.temp_path(), "new");
  EXPECT_EQ(read_text(p), "old");
  f.commit();
  EXPECT_EQ(read_text(p), "new");
  EXPECT_EQ(listing(dir), "a.txt ");
}

TEST(AtomicFile, MovedFromObjectOwnsNothing) {
  const fs::path dir = fresh_dir();
  AtomicFile a(dir / "a.txt");
  write_text(a.temp_path(), "x");
  AtomicFile b(std::move(a));
  b.commit();
  EXPECT_EQ(read_text(dir / "a.txt"), "x");
}

TEST(AtomicFile, CommitWithoutTemporaryNamesPath) {
  const fs::path dir = fresh_dir();
  AtomicFile f(dir / "never_written.txt");
  try {
    f.commit();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "never_written.txt").string()), std::string::npos) << e.what();
  }
}

TEST(WriteTextAtomic, WritesExactBytes) {
  const fs::path dir = fresh_dir();
  const std::string text = "line 1\nline 2 \xc2\xb5m\n";
  write_text_atomic(dir / "t.csv", text);
  EXPECT_EQ(read_text(dir / "t.csv"), text);
  EXPECT_EQ(listing(dir), "t.csv ");
}

TEST(WriteTextAtomic, MissingFolderGivesInputErrorNamingPath) {
  const fs::path dir = fresh_dir();
  const fs::path p = dir / "no_such_folder" / "t.json";
  try {
    write_text_atomic(p, "{}");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(EnsureOutputDir, CreatesNestedFolders) {
  const fs::path dir = fresh_dir() / "a" / "b" / "c";
  ensure_output_dir(dir);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(listing(dir), "");  // the probe file is gone
  ensure_output_dir(dir);       // existing folder is fine
}

// Runs as root too: a folder below a regular file can never be created.
TEST(EnsureOutputDir, UnwritableFolderGivesInputErrorNamingIt) {
  const fs::path base = fresh_dir();
  write_text(base / "plain_file", "not a folder");
  const fs::path dir = base / "plain_file" / "out";
  try {
    ensure_output_dir(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cannot write to output folder '" + dir.string() + "': "), std::string::npos) << msg;
  }
}

TEST(EnsureOutputDir, RegularFileIsNotAFolder) {
  const fs::path base = fresh_dir();
  write_text(base / "plain_file", "x");
  EXPECT_THROW(ensure_output_dir(base / "plain_file"), InputError);
}
