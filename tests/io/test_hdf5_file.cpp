// Hdf5Writer / Hdf5Reader: exact round trips, atomic publication, clear errors.
#include "aqueous/io/hdf5_file.hpp"

#include "aqueous/common/error.hpp"
#include "io_test_util.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

namespace fs = std::filesystem;
using aqueous::InputError;
using namespace aqueous::io;
using namespace aqueous::io::test;

namespace {

/// Values whose bits a lossy path would change: -0, subnormal, extremes, NaN, inf.
std::vector<double> awkward_doubles() {
  using L = std::numeric_limits<double>;
  return {0.0, -0.0, 1.0 / 3.0, std::numbers::pi, -2.5e-300, L::denorm_min(), L::min(), L::max(), L::lowest(),
          L::epsilon(), L::infinity(), -L::infinity(), L::quiet_NaN(), 6.02214076e23};
}

void expect_bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i])) << "index " << i;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return "";
}

}  // namespace

TEST(Hdf5, RoundTripIsExact) {
  const fs::path p = fresh_dir() / "round.h5";
  const std::vector<double> d = awkward_doubles();
  const std::vector<std::int64_t> i64{0, -1, 42, std::numeric_limits<std::int64_t>::min(),
                                      std::numeric_limits<std::int64_t>::max()};
  const std::vector<std::int32_t> i32{7, -7, std::numeric_limits<std::int32_t>::min(),
                                      std::numeric_limits<std::int32_t>::max()};
  std::vector<double> xyz(5 * 3);
  for (std::size_t k = 0; k < xyz.size(); ++k) xyz[k] = 0.1 * static_cast<double>(k) - 0.7;
  std::vector<std::int32_t> tets(3 * 4);
  for (std::size_t k = 0; k < tets.size(); ++k) tets[k] = static_cast<std::int32_t>(k * 7 % 5);
  {
    Hdf5Writer w(p);
    w.write("/a/doubles", d);
    w.write("a/int64", i64);  // leading '/' optional
    w.write("/b/c/int32", i32);
    w.write("/mesh/xyz", xyz, 5, 3);
    w.write("/mesh/tets", std::span<const std::int32_t>(tets), Shape{3, 4});
    w.write("/scalar", std::vector<double>{2.75}, Shape{});
    w.write("/empty", std::vector<double>{}, Shape{0, 3});
    w.commit();
  }
  Hdf5Reader r(p);
  const Array<double> ad = r.read_double("/a/doubles");
  EXPECT_EQ(ad.shape, Shape{d.size()});
  expect_bitwise_equal(ad.data, d);
  EXPECT_EQ(r.read_int64("/a/int64").data, i64);
  EXPECT_EQ(r.read_int32("/b/c/int32").data, i32);

  const Array<double> axyz = r.read_double("/mesh/xyz");
  EXPECT_EQ(axyz.shape, (Shape{5, 3}));
  EXPECT_EQ(axyz.rows(), 5u);
  EXPECT_EQ(axyz.cols(), 3u);
  expect_bitwise_equal(axyz.data, xyz);
  EXPECT_EQ(axyz(4, 2), xyz[14]);

  const Array<std::int32_t> at = r.read_int32("/mesh/tets");
  EXPECT_EQ(at.shape, (Shape{3, 4}));
  EXPECT_EQ(at.data, tets);
  // Integers read as doubles convert exactly.
  const Array<double> at_d = r.read_double("/mesh/tets");
  EXPECT_EQ(at_d.data[5], static_cast<double>(tets[5]));

  EXPECT_EQ(r.shape("/scalar"), Shape{});
  EXPECT_EQ(r.read_double("/scalar").data, std::vector<double>{2.75});
  EXPECT_EQ(r.shape("/empty"), (Shape{0, 3}));
  EXPECT_TRUE(r.read_double("/empty").data.empty());

  std::vector<double> into(d.size());
  r.read_into("/a/doubles", into);
  expect_bitwise_equal(into, d);
}

TEST(Hdf5, AttributesRoundTrip) {
  const fs::path p = fresh_dir() / "attrs.h5";
  {
    Hdf5Writer w(p);
    w.create_group("/g/h");
    w.write("/g/h/x", std::vector<double>{1, 2, 3});
    w.set_attribute("/", "title", "aqueous \xc2\xb5-test");
    w.set_attribute("/g", "count", 3);  // int -> int64
    w.set_attribute("/g", "big", std::numeric_limits<std::int64_t>::max());
    w.set_attribute("/g/h/x", "unit", std::string("m/s"));
    w.set_attribute("/g/h/x", "scale", 1.0 / 3.0);
    w.set_attribute("/g/h/x", "scale", 0.1);  // replaced
    const std::vector<double> origin{0.5, -0.25, 1e-3};
    w.set_attribute("/g/h", "origin", std::span<const double>(origin));
    w.set_attribute("/g/h", "none", std::span<const double>());
    std::vector<double> many(20000, 0.5);  // > 64 KiB: needs dense attribute storage
    w.set_attribute("/g/h", "many", std::span<const double>(many));
    w.commit();
  }
  Hdf5Reader r(p);
  EXPECT_EQ(r.attribute_string("/", "title"), "aqueous \xc2\xb5-test");
  EXPECT_EQ(r.attribute_int64("/g", "count"), 3);
  EXPECT_EQ(r.attribute_int64("/g", "big"), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(r.attribute_double("/g", "count"), 3.0);  // integer read as double
  EXPECT_EQ(r.attribute_string("/g/h/x", "unit"), "m/s");
  EXPECT_EQ(r.attribute_double("/g/h/x", "scale"), 0.1);
  EXPECT_EQ(r.attribute_doubles("/g/h", "origin"), (std::vector<double>{0.5, -0.25, 1e-3}));
  EXPECT_TRUE(r.attribute_doubles("/g/h", "none").empty());
  EXPECT_EQ(r.attribute_doubles("/g/h", "many").size(), 20000u);
  EXPECT_TRUE(r.has_attribute("/g/h/x", "unit"));
  EXPECT_FALSE(r.has_attribute("/g/h/x", "colour"));
  EXPECT_FALSE(r.has_attribute("/nowhere", "unit"));
  EXPECT_EQ(r.attribute_names("/g/h/x"), (std::vector<std::string>{"scale", "unit"}));
}

TEST(Hdf5, ListAndObjectKinds) {
  const fs::path p = fresh_dir() / "list.h5";
  {
    Hdf5Writer w(p);
    for (int k : {0, 1, 2, 10}) w.write("/fields/c/" + std::to_string(k), std::vector<double>{1.0 * k});
    w.create_group("/fields/empty");
    EXPECT_TRUE(w.exists("/fields/c/10"));
    EXPECT_FALSE(w.exists("/fields/c/3"));
    EXPECT_FALSE(w.exists("/nothing/below"));
    w.commit();
  }
  Hdf5Reader r(p);
  EXPECT_EQ(r.list("/"), std::vector<std::string>{"fields"});
  EXPECT_EQ(r.list("/fields"), (std::vector<std::string>{"c", "empty"}));
  EXPECT_EQ(r.list("/fields/c"), (std::vector<std::string>{"0", "1", "10", "2"}));
  EXPECT_TRUE(r.list("/fields/empty").empty());
  EXPECT_TRUE(r.is_group("/fields/c"));
  EXPECT_FALSE(r.is_dataset("/fields/c"));
  EXPECT_TRUE(r.is_dataset("/fields/c/2"));
  EXPECT_FALSE(r.exists("/fields/c/2/deeper"));
  EXPECT_EQ(r.read_double("/fields/c/10").data, std::vector<double>{10.0});
}

TEST(Hdf5, CompressedDatasetsRoundTripAndShrink) {
  const fs::path dir = fresh_dir();
  const std::size_t n = 200000;
  std::vector<double> smooth(n);
  for (std::size_t k = 0; k < n; ++k) smooth[k] = 1e-3 * static_cast<double>(k % 1000);
  std::vector<std::int64_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = static_cast<std::int64_t>(k / 7);
  const auto write = [&](const fs::path& p, DatasetOptions::Compression c) {
    Hdf5Writer w(p);
    DatasetOptions opts;
    opts.compression = c;
    w.write("/x", smooth, n / 4, 4, opts);
    w.write("/ids", ids, opts);
    w.commit();
  };
  write(dir / "raw.h5", DatasetOptions::Compression::none);
  write(dir / "gz.h5", DatasetOptions::Compression::deflate);
  write(dir / "auto.h5", DatasetOptions::Compression::automatic);  // n >= threshold: compressed

  const double raw_bytes = static_cast<double>(fs::file_size(dir / "raw.h5"));
  EXPECT_GT(raw_bytes, 16.0 * n);
  EXPECT_LT(static_cast<double>(fs::file_size(dir / "gz.h5")), 0.2 * raw_bytes);
  EXPECT_LT(static_cast<double>(fs::file_size(dir / "auto.h5")), 0.2 * raw_bytes);

  Hdf5Reader r(dir / "gz.h5");
  EXPECT_EQ(r.shape("/x"), (Shape{n / 4, 4}));
  expect_bitwise_equal(r.read_double("/x").data, smooth);
  EXPECT_EQ(r.read_int64("/ids").data, ids);
}

TEST(Hdf5, WriterWithoutCommitLeavesNothing) {
  const fs::path dir = fresh_dir();
  {
    Hdf5Writer w(dir / "a.h5");
    w.write("/x", std::vector<double>{1, 2});
    w.flush();
    EXPECT_FALSE(fs::exists(dir / "a.h5"));
    EXPECT_TRUE(fs::exists(dir / ("a.h5.tmp-" + std::to_string(::getpid()))));
  }
  EXPECT_EQ(listing(dir), "");
}

TEST(Hdf5, ExistingFileReplacedOnlyOnCommit) {
  const fs::path p = fresh_dir() / "a.h5";
  {
    Hdf5Writer w(p);
    w.write("/version", std::vector<double>{1});
    w.commit();
    EXPECT_TRUE(w.committed());
    EXPECT_THROW(w.write("/late", std::vector<double>{0}), std::logic_error);
  }
  {
    Hdf5Writer w(p);
    w.write("/version", std::vector<double>{2});
    w.flush();
    EXPECT_EQ(Hdf5Reader(p).read_double("/version").data[0], 1.0);
  }  // abandoned
  EXPECT_EQ(Hdf5Reader(p).read_double("/version").data[0], 1.0);
  Hdf5Writer w(p);
  w.write("/version", std::vector<double>{3});
  EXPECT_EQ(Hdf5Reader(p).read_double("/version").data[0], 1.0);
  w.commit();
  EXPECT_EQ(Hdf5Reader(p).read_double("/version").data[0], 3.0);
}

TEST(Hdf5, WriterRejectsMisuse) {
  const fs::path p = fresh_dir() / "a.h5";
  Hdf5Writer w(p);
  EXPECT_THROW(w.write("/x", std::vector<double>{1, 2, 3}, 2, 2), std::invalid_argument);
  w.write("/x", std::vector<double>{1});
  EXPECT_THROW(w.write("/x", std::vector<double>{1}), std::invalid_argument);     // exists
  EXPECT_THROW(w.write("/x/y", std::vector<double>{1}), std::invalid_argument);   // parent is a dataset
  EXPECT_THROW(w.set_attribute("/missing", "unit", "m"), std::invalid_argument);
}

TEST(Hdf5, WriterInMissingFolderNamesPath) {
  const fs::path p = fresh_dir() / "no_such_folder" / "a.h5";
  const std::string msg = message_of([&] { Hdf5Writer w(p); });
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
}

TEST(Hdf5, MissingFileNamesPath) {
  const fs::path p = fresh_dir() / "missing.h5";
  const std::string msg = message_of([&] { Hdf5Reader r(p); });
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
}

TEST(Hdf5, TextFileIsNotHdf5AndHdf5PrintsNothing) {
  const fs::path p = fresh_dir() / "fake.h5";
  write_text(p, "this is a text file, not HDF5\n");
  ::testing::internal::CaptureStderr();
  const std::string msg = message_of([&] { Hdf5Reader r(p); });
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an HDF5 file"), std::string::npos) << msg;
  EXPECT_EQ(err, "");
}

TEST(Hdf5, FolderIsNotAFile) {
  const fs::path dir = fresh_dir();
  const std::string msg = message_of([&] { Hdf5Reader r(dir); });
  EXPECT_NE(msg.find(dir.string()), std::string::npos) << msg;
}

TEST(Hdf5, MissingDatasetOrAttributeNamesIt) {
  const fs::path p = fresh_dir() / "a.h5";
  {
    Hdf5Writer w(p);
    w.write("/group/x", std::vector<double>{1.5, 2.5});
    w.write("/group/big", std::vector<std::int64_t>{std::int64_t{1} << 40});
    w.commit();
  }
  Hdf5Reader r(p);
  ::testing::internal::CaptureStderr();
  std::string msg = message_of([&] { (void)r.read_double("/group/snapshots"); });
  EXPECT_NE(msg.find("/group/snapshots"), std::string::npos) << msg;
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;

  msg = message_of([&] { (void)r.shape("/nowhere/at/all"); });
  EXPECT_NE(msg.find("/nowhere/at/all"), std::string::npos) << msg;

  msg = message_of([&] { (void)r.read_double("/group"); });
  EXPECT_NE(msg.find("is a group"), std::string::npos) << msg;

  msg = message_of([&] { (void)r.list("/group/x"); });
  EXPECT_NE(msg.find("not a group"), std::string::npos) << msg;

  msg = message_of([&] { (void)r.read_int64("/group/x"); });
  EXPECT_NE(msg.find("floating-point"), std::string::npos) << msg;

  msg = message_of([&] { (void)r.read_int32("/group/big"); });
  EXPECT_NE(msg.find("32-bit"), std::string::npos) << msg;

  std::vector<double> wrong(3);
  msg = message_of([&] { r.read_into("/group/x", wrong); });
  EXPECT_NE(msg.find("expected 3"), std::string::npos) << msg;

  msg = message_of([&] { (void)r.attribute_string("/group/x", "unit"); });
  EXPECT_NE(msg.find("'unit'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/group/x"), std::string::npos) << msg;
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(Hdf5, ReadsFilesWrittenByH5py) {
  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path dir = fresh_dir();
  std::string out;
  const int rc = run_python(dir, "make.py", R"(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "w") as f:
    f["f32"] = np.array([0.5, 1.25], dtype=np.float32)
    f["u8"] = np.array([1, 255], dtype=np.uint8)
    f["chunked"] = np.arange(12.0).reshape(3, 4)
    f.create_dataset("gz", data=np.arange(1000.0), compression="gzip", chunks=(100,))
    f.attrs["fixed"] = np.bytes_("fixed-length")
    f.attrs["vlen"] = "variable"
    f.attrs["i16"] = np.int16(-3)
)",
                            "'" + (dir / "py.h5").string() + "'", out);
  ASSERT_EQ(rc, 0) << out;
  Hdf5Reader r(dir / "py.h5");
  EXPECT_EQ(r.read_double("/f32").data, (std::vector<double>{0.5, 1.25}));
  EXPECT_EQ(r.read_int32("/u8").data, (std::vector<std::int32_t>{1, 255}));
  EXPECT_EQ(r.read_double("/chunked").shape, (Shape{3, 4}));
  EXPECT_EQ(r.read_double("/chunked")(2, 3), 11.0);
  EXPECT_EQ(r.read_double("/gz").data[999], 999.0);
  EXPECT_EQ(r.attribute_string("/", "fixed"), "fixed-length");
  EXPECT_EQ(r.attribute_string("/", "vlen"), "variable");
  EXPECT_EQ(r.attribute_int64("/", "i16"), -3);
}

TEST(Hdf5, H5pyReadsOurFiles) {
  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path dir = fresh_dir();
  {
    Hdf5Writer w(dir / "ours.h5");
    w.write("/m/xyz", std::vector<double>{0, 1, 2, 3, 4, 5.5}, 2, 3);
    w.write("/m/ids", std::vector<std::int32_t>{-1, 7});
    w.set_attribute("/m/xyz", "unit", "m");
    w.set_attribute("/m", "origin", std::span<const double>(std::vector<double>{1, 2, 3}));
    w.set_attribute("/m", "n", 12);
    w.commit();
  }
  std::string out;
  const int rc = run_python(dir, "check.py", R"(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    x = f["m/xyz"]
    assert x.shape == (2, 3) and x.dtype == np.float64, (x.shape, x.dtype)
    assert x[1, 2] == 5.5
    assert list(f["m/ids"][...]) == [-1, 7] and f["m/ids"].dtype == np.int32
    # string attributes are fixed-length UTF-8 (in the checksummed object header, not the global heap)
    assert x.attrs["unit"] == b"m" and x.attrs["unit"].decode() == "m", repr(x.attrs["unit"])
    assert list(f["m"].attrs["origin"]) == [1.0, 2.0, 3.0]
    assert f["m"].attrs["n"] == 12
print("ok")
)",
                            "'" + (dir / "ours.h5").string() + "'", out);
  EXPECT_EQ(rc, 0) << out;
}

// ---- Checksums: every dataset carries the XXH64 of its values, checked on read ----

namespace {

/// Offset of the first occurrence of `values`' bytes in the file (the data of a contiguous dataset).
std::size_t offset_of(const fs::path& file, const std::vector<double>& values) {
  const std::string bytes = read_text(file);
  const std::string needle(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
  const std::size_t at = bytes.find(needle);
  EXPECT_NE(at, std::string::npos) << "the values are not stored as they are in " << file;
  return at;
}

void flip_byte(const fs::path& file, std::size_t offset) {
  std::string bytes = read_text(file);
  ASSERT_LT(offset, bytes.size());
  bytes[offset] = static_cast<char>(bytes[offset] ^ 0x10);
  write_text(file, bytes);
}

std::vector<double> ramp(std::size_t n, double scale) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * (static_cast<double>(i) + 0.125);
  return v;
}

}  // namespace

TEST(Hdf5Checksum, FlippedByteInAContiguousDatasetIsRefusedNamingIt) {
  const fs::path dir = fresh_dir();
  const std::vector<double> values = ramp(500, 1.0 / 7.0);
  {
    Hdf5Writer w(dir / "c.h5");
    w.write("/fields/u", values, DatasetOptions{DatasetOptions::Compression::none});
    w.write("/fields/v", ramp(10, 3.0), DatasetOptions{DatasetOptions::Compression::none});
    w.commit();
  }
  EXPECT_EQ(Hdf5Reader(dir / "c.h5").read_double("/fields/u").data, values);  // intact: reads
  flip_byte(dir / "c.h5", offset_of(dir / "c.h5", values) + 8 * 123 + 3);
  const Hdf5Reader r(dir / "c.h5");
  const std::string msg = message_of([&] { (void)r.read_double("/fields/u"); });
  EXPECT_NE(msg.find("dataset '/fields/u'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fails its checksum"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  std::vector<double> into(values.size());
  EXPECT_THROW(r.read_into("/fields/u", into), InputError);
  EXPECT_EQ(r.read_double("/fields/v").data, ramp(10, 3.0));  // the other dataset is fine
}

TEST(Hdf5Checksum, FlippedByteInACompressedDatasetIsRefused) {
  const fs::path dir = fresh_dir();
  // above auto_compress_min_elements: chunked + deflate; random, so that the chunks fill the file
  std::vector<double> values(200000);
  std::mt19937_64 rng(3);
  for (double& v : values) v = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
  {
    Hdf5Writer w(dir / "z.h5");
    w.write("/big", values);
    w.commit();
  }
  const std::size_t size = fs::file_size(dir / "z.h5");
  for (std::size_t k = 1; k <= 8; ++k) {  // bytes spread over the compressed chunks
    fs::copy_file(dir / "z.h5", dir / "flipped.h5", fs::copy_options::overwrite_existing);
    flip_byte(dir / "flipped.h5", size * k / 10);
    try {
      const Hdf5Reader r(dir / "flipped.h5");
      const auto a = r.read_double("/big");
      ADD_FAILURE() << "flip at " << size * k / 10 << " of " << size << " was read without an error";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(Hdf5Checksum, ConvertedReadsAreCheckedInTheFileType) {
  const fs::path dir = fresh_dir();
  const std::vector<std::int32_t> ids = {3, -1, 7, 1 << 20};
  {
    Hdf5Writer w(dir / "i.h5");
    w.write("/ids", ids);
    w.commit();
  }
  const Hdf5Reader r(dir / "i.h5");
  EXPECT_EQ(r.read_int32("/ids").data, ids);  // int32 read through int64: hashed as stored
  EXPECT_EQ(r.read_double("/ids").data, (std::vector<double>{3, -1, 7, 1 << 20}));
}

TEST(Hdf5Checksum, DatasetRewrittenByAnotherToolIsRefused) {
  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const fs::path dir = fresh_dir();
  {
    Hdf5Writer w(dir / "rom.h5");
    w.write("/routes/implant/source/reduced", ramp(40, 1.0));
    w.write("/routes/implant/other", ramp(5, 1.0));
    w.commit();
  }
  std::string out;
  // doubles one dataset in place (HDF5 keeps its attributes) and replaces another (attributes lost)
  const int rc = run_python(dir, "edit.py", R"(
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    d = f["routes/implant/source/reduced"]
    d[...] = 2 * d[...]
    x = f["routes/implant/other"][...]
    del f["routes/implant/other"]
    f["routes/implant/other"] = x
)",
                            "'" + (dir / "rom.h5").string() + "'", out);
  ASSERT_EQ(rc, 0) << out;
  const Hdf5Reader r(dir / "rom.h5");
  std::string msg = message_of([&] { (void)r.read_double("/routes/implant/source/reduced"); });
  EXPECT_NE(msg.find("'/routes/implant/source/reduced'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fails its checksum"), std::string::npos) << msg;
  msg = message_of([&] { (void)r.read_double("/routes/implant/other"); });
  EXPECT_NE(msg.find("has no checksum_xxh64"), std::string::npos) << msg;
}

TEST(Hdf5Checksum, ChecksumAttributesAreNotListed) {
  const fs::path dir = fresh_dir();
  {
    Hdf5Writer w(dir / "a.h5");
    w.write("/x", ramp(3, 1.0));
    w.set_attribute("/x", "unit", "m");
    w.commit();
  }
  const Hdf5Reader r(dir / "a.h5");
  EXPECT_EQ(r.attribute_names("/x"), (std::vector<std::string>{"unit"}));
  EXPECT_TRUE(r.attribute_names("/").empty());
}
