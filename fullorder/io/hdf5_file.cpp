// HDF5 writer and reader over the C API; see hdf5_file.hpp.
//
// Every HDF5 id lives in a Handle (RAII close). Failures are turned into
// exceptions carrying the innermost message of HDF5's error stack; automatic
// printing of that stack is disabled per thread (quiet()).
//
// Every dataset written carries the XXH64 of its values (content_hash.hpp) in the
// attribute kChecksumAttribute, every object with attributes the XXH64 of those in
// kAttributeChecksum (computed at commit), and the root carries kChecksumMarker; a
// reader checks the hashes of what it reads from a file with the marker (one without
// it, e.g. written by h5py, is read as it is). These attributes are not listed by
// attribute_names: they describe the file, not the data.
//
// Files are written with format bounds (v1.8, v1.8): readable by any HDF5 >= 1.8
// (ParaView, h5py), and attributes may exceed 64 KiB (dense storage).
#include "aqueous/io/hdf5_file.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/content_hash.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace aqueous::io {
namespace fs = std::filesystem;

std::size_t n_elements(const Shape& shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

namespace {

// ---- HDF5 plumbing ---------------------------------------------------------

/// Switches off HDF5's automatic error printing (per thread in thread-safe builds).
void quiet() {
  thread_local bool done = false;
  if (!done) {
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    done = true;
  }
}

herr_t innermost_error(unsigned n, const H5E_error2_t* err, void* client) {
  if (n == 0 && err && err->desc) *static_cast<std::string*>(client) = err->desc;
  return 0;
}

/// Most specific message of the current error stack, then clears it.
std::string hdf5_detail() {
  std::string msg;
  (void)H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &msg);
  (void)H5Eclear2(H5E_DEFAULT);
  return msg.empty() ? std::string("HDF5 error") : msg;
}

/// Owner of one HDF5 id.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() noexcept {
    if (id_ >= 0 && close_) (void)close_(id_);
    id_ = H5I_INVALID_HID;
  }
  /// Closes now and reports failure (for the file, where close writes data).
  bool close() {
    const hid_t id = std::exchange(id_, H5I_INVALID_HID);
    return id < 0 || !close_ || close_(id) >= 0;
  }

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

/// "/a/b" from "a/b", "/a/b/", "a//b"; "/" for "" or "/".
std::string normalize(std::string_view path) {
  std::string out;
  std::size_t i = 0;
  while (i < path.size()) {
    while (i < path.size() && path[i] == '/') ++i;
    const std::size_t j = std::min(path.find('/', i), path.size());
    if (j > i) {
      out += '/';
      out += path.substr(i, j - i);
    }
    i = j;
  }
  return out.empty() ? std::string("/") : out;
}

std::string parent_of(const std::string& normalized) {
  const std::size_t k = normalized.rfind('/');
  return k == 0 ? std::string("/") : normalized.substr(0, k);
}

/// True if every component of a normalized path exists and resolves to an object.
bool path_exists(hid_t file, const std::string& p) {
  quiet();
  if (p == "/") return true;
  std::size_t k = 0;
  while ((k = p.find('/', k + 1)) != std::string::npos) {
    if (H5Lexists(file, p.substr(0, k).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  if (H5Lexists(file, p.c_str(), H5P_DEFAULT) <= 0) return false;
  const htri_t ok = H5Oexists_by_name(file, p.c_str(), H5P_DEFAULT);  // false for dangling links
  (void)H5Eclear2(H5E_DEFAULT);
  return ok > 0;
}

H5I_type_t object_type(hid_t file, const std::string& p) {
  if (!path_exists(file, p)) return H5I_BADID;
  Handle obj(H5Oopen(file, p.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) {
    (void)H5Eclear2(H5E_DEFAULT);
    return H5I_BADID;
  }
  return H5Iget_type(obj.get());
}

Handle file_access_plist() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  (void)H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  (void)H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18);
#if H5_VERSION_GE(1, 10, 7)
  // Use locks where the filesystem has them; do not fail where it has none (NFS, some containers).
  (void)H5Pset_file_locking(fapl.get(), true, true);
#endif
  return fapl;
}

/// Extent of a dataspace: {} scalar, {0} null, dims otherwise.
Shape extent(hid_t space) {
  switch (H5Sget_simple_extent_type(space)) {
    case H5S_SCALAR: return {};
    case H5S_SIMPLE: {
      const int rank = H5Sget_simple_extent_ndims(space);
      std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
      if (rank > 0) (void)H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      return Shape(dims.begin(), dims.end());
    }
    default: return {0};
  }
}

std::string shape_text(const Shape& s) {
  if (s.empty()) return "scalar";
  std::string t;
  for (std::size_t d : s) t += (t.empty() ? "" : " x ") + std::to_string(d);
  return t;
}

enum class Kind { f64, i64, i32 };

hid_t file_type(Kind k) {
  switch (k) {
    case Kind::f64: return H5T_IEEE_F64LE;
    case Kind::i64: return H5T_STD_I64LE;
    case Kind::i32: return H5T_STD_I32LE;
  }
  return H5T_IEEE_F64LE;
}

hid_t memory_type(Kind k) {
  switch (k) {
    case Kind::f64: return H5T_NATIVE_DOUBLE;
    case Kind::i64: return H5T_NATIVE_INT64;
    case Kind::i32: return H5T_NATIVE_INT32;
  }
  return H5T_NATIVE_DOUBLE;
}

constexpr const char* kChecksumAttribute = "checksum_xxh64";
constexpr const char* kChecksumMarker = "content_checksums";

constexpr const char* kAttributeChecksumName = "checksum_attributes_xxh64";

bool is_bookkeeping_attribute(std::string_view name) {
  return name == kChecksumAttribute || name == kChecksumMarker || name == kAttributeChecksumName;
}

/// A fixed-length, null-terminated UTF-8 string type that holds text. Fixed-length strings live
/// in the attribute's own object-header message, which HDF5 checksums; a variable-length one
/// lives in the global heap, which has no checksum, and HDF5 copies a damaged heap object's
/// length unchecked, so one flipped byte there can crash the reader.
Handle fixed_string_type(const std::string& text) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  (void)H5Tset_size(type.get(), text.size() + 1);
  (void)H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  (void)H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

/// Writes a scalar string attribute (the object has none of that name).
void write_string_attribute(hid_t obj, const char* name, const std::string& text) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle type = fixed_string_type(text);
  Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), type.get(), text.c_str()) < 0)
    throw std::runtime_error(std::string("cannot write attribute ") + name + ": " + hdf5_detail());
}

/// The value of an open scalar string attribute of file type `type`, fixed or variable length
/// (NULLTERM / NULLPAD end at the first NUL; SPACEPAD, Fortran-style, loses its trailing blanks).
/// false if HDF5 cannot read it.
bool read_scalar_string(hid_t attr, hid_t type, std::string& out) {
  if (H5Tis_variable_str(type) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    (void)H5Tset_size(mem.get(), H5T_VARIABLE);
    (void)H5Tset_cset(mem.get(), H5Tget_cset(type));  // HDF5 converts no character set
    char* buf = nullptr;
    if (H5Aread(attr, mem.get(), &buf) < 0) return false;
    out = buf ? buf : "";
    if (buf) (void)H5free_memory(buf);
    return true;
  }
  const std::size_t size = H5Tget_size(type);
  std::string buf(size, '\0');
  if (size > 0 && H5Aread(attr, type, buf.data()) < 0) return false;
  buf.resize(std::strlen(buf.c_str()));
  if (H5Tget_strpad(type) == H5T_STR_SPACEPAD) buf.erase(buf.find_last_not_of(' ') + 1);
  out = std::move(buf);
  return true;
}

/// A scalar string attribute of an open object (fixed or variable length); ok = false if
/// absent or of another type.
std::string read_string_attribute(hid_t obj, const char* name, bool& ok) {
  ok = false;
  if (H5Aexists(obj, name) <= 0) return {};
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) return {};
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING) return {};
  std::string s;
  ok = read_scalar_string(attr.get(), type.get(), s);
  return s;
}

constexpr const char* kAttributeChecksum = kAttributeChecksumName;

herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* client) {
  static_cast<std::vector<std::string>*>(client)->emplace_back(name);
  return 0;
}

/// XXH64 over an object's attributes (bookkeeping ones excepted) in name order: each
/// name, its type class and its values in their native type (a string's text).
/// Throws std::runtime_error if HDF5 cannot read them.
std::uint64_t attributes_hash(hid_t obj) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names) < 0)
    throw std::runtime_error(hdf5_detail());
  std::vector<std::byte> buf;
  auto append = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    buf.insert(buf.end(), b, b + n);
  };
  for (const std::string& name : names) {
    if (name == kChecksumAttribute || name == kChecksumMarker || name == kAttributeChecksum) continue;
    append(name.c_str(), name.size() + 1);
    Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    Handle type(attr.valid() ? H5Aget_type(attr.get()) : H5I_INVALID_HID, H5Tclose);
    Handle space(attr.valid() ? H5Aget_space(attr.get()) : H5I_INVALID_HID, H5Sclose);
    if (!type.valid() || !space.valid()) throw std::runtime_error(hdf5_detail());
    const int cls = static_cast<int>(H5Tget_class(type.get()));
    append(&cls, sizeof cls);
    const hssize_t np = H5Sget_simple_extent_npoints(space.get());
    const std::size_t n = np > 0 ? static_cast<std::size_t>(np) : 0;
    if (cls == H5T_STRING && H5Tis_variable_str(type.get()) > 0) {
      if (n != 1) throw std::runtime_error("attribute '" + name + "' holds several strings");
      std::string text;
      if (!read_scalar_string(attr.get(), type.get(), text)) throw std::runtime_error(hdf5_detail());
      append(text.c_str(), text.size() + 1);
    } else {
      Handle native(cls == H5T_STRING ? H5Tcopy(type.get()) : H5Tget_native_type(type.get(), H5T_DIR_ASCEND),
                    H5Tclose);
      if (!native.valid()) throw std::runtime_error(hdf5_detail());
      std::vector<std::byte> values(n * H5Tget_size(native.get()));
      if (n > 0 && H5Aread(attr.get(), native.get(), values.data()) < 0) throw std::runtime_error(hdf5_detail());
      buf.insert(buf.end(), values.begin(), values.end());
    }
  }
  return xxh64(buf);
}

/// Chunk of whole rows, about 512 KiB.
std::vector<hsize_t> chunk_dims(const Shape& shape, std::size_t element_size) {
  std::vector<hsize_t> chunk(shape.begin(), shape.end());
  std::size_t row = element_size;
  for (std::size_t d = 1; d < shape.size(); ++d) row *= shape[d];
  const std::size_t target_bytes = 512 * 1024;
  chunk[0] = std::clamp<std::size_t>(target_bytes / std::max<std::size_t>(row, 1), 1, shape[0]);
  return chunk;
}

}  // namespace

// ---- Writer -------------------------------------------------------------------

struct Hdf5Writer::Impl {
  AtomicFile atomic;  // declared first: destroyed after the file is closed
  Handle file;
  std::set<std::string> with_attributes;  // objects whose attributes get a hash at commit

  explicit Impl(fs::path p) : atomic(std::move(p)) {}

  hid_t id() const {
    quiet();  // per thread: the writer may be used from another thread than its creator
    if (!file.valid())
      throw std::logic_error("Hdf5Writer: '" + atomic.path().string() + "' is already committed");
    return file.get();
  }
  std::string in_file() const { return " in '" + atomic.path().string() + "'"; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("cannot write " + what + in_file() + ": " + hdf5_detail());
  }

  void create_group(const std::string& p) {
    if (p == "/") return;
    std::size_t k = 0;
    do {
      k = p.find('/', k + 1);
      const std::string prefix = p.substr(0, k);
      const H5I_type_t type = object_type(id(), prefix);
      if (type == H5I_GROUP) continue;
      if (type != H5I_BADID)
        throw std::invalid_argument("HDF5 path '" + prefix + "'" + in_file() + " exists and is not a group");
      Handle g(H5Gcreate2(id(), prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      if (!g.valid()) fail("group '" + prefix + "'");
    } while (k != std::string::npos);
  }

  void write(std::string_view name, const void* data, std::size_t n, std::size_t element_size, Kind kind,
             const Shape& shape, const DatasetOptions& opts) {
    const std::string p = normalize(name);
    if (p == "/") throw std::invalid_argument("Hdf5Writer: a dataset needs a name");
    if (n_elements(shape) != n)
      throw std::invalid_argument("dataset '" + p + "'" + in_file() + ": shape " + shape_text(shape) + " has " +
                                  std::to_string(n_elements(shape)) + " elements but " + std::to_string(n) +
                                  " values were given");
    if (path_exists(id(), p)) throw std::invalid_argument("dataset '" + p + "'" + in_file() + " already exists");
    create_group(parent_of(p));

    const std::vector<hsize_t> dims(shape.begin(), shape.end());
    Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                               : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                 H5Sclose);
    if (!space.valid()) fail("dataset '" + p + "'");

    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    using C = DatasetOptions::Compression;
    bool compress = opts.compression == C::deflate ||
                    (opts.compression == C::automatic && n >= DatasetOptions::auto_compress_min_elements);
    if (compress && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
      if (opts.compression == C::deflate)
        throw std::runtime_error("HDF5 library has no deflate filter (dataset '" + p + "')");
      compress = false;
    }
    if (compress && !shape.empty() && n > 0) {
      const auto chunk = chunk_dims(shape, element_size);
      if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
          H5Pset_shuffle(dcpl.get()) < 0 ||
          H5Pset_deflate(dcpl.get(), static_cast<unsigned>(std::clamp(opts.deflate_level, 1, 9))) < 0)
        fail("dataset '" + p + "'");
    }
    Handle ds(H5Dcreate2(id(), p.c_str(), file_type(kind), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
              H5Dclose);
    if (!ds.valid()) fail("dataset '" + p + "'");
    if (n > 0 && H5Dwrite(ds.get(), memory_type(kind), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail("dataset '" + p + "'");
    const auto bytes = std::span(static_cast<const std::byte*>(data), n * element_size);
    try {
      write_string_attribute(ds.get(), kChecksumAttribute, hex64(xxh64(bytes)));
    } catch (const std::runtime_error&) {
      fail("the checksum of dataset '" + p + "'");
    }
  }

  /// Opens an object for attributes and removes an existing attribute of that name.
  Handle attribute_target(std::string_view object, std::string_view name) {
    const std::string p = normalize(object);
    if (!path_exists(id(), p))
      throw std::invalid_argument("cannot set attribute '" + std::string(name) + "': no object '" + p + "'" +
                                  in_file());
    Handle obj(H5Oopen(id(), p.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.valid()) fail("object '" + p + "'");
    const std::string n(name);
    if (H5Aexists(obj.get(), n.c_str()) > 0 && H5Adelete(obj.get(), n.c_str()) < 0)
      fail("attribute '" + n + "' of '" + p + "'");
    return obj;
  }

  void write_attribute(std::string_view object, std::string_view name, hid_t ftype, hid_t mtype, hid_t space,
                       const void* buf) {
    if (is_bookkeeping_attribute(name))
      throw std::invalid_argument("attribute name '" + std::string(name) + "' is reserved for the file's checksums");
    Handle obj = attribute_target(object, name);
    with_attributes.insert(normalize(object));
    const std::string n(name);
    const std::string what = "attribute '" + n + "' of '" + normalize(object) + "'";
    Handle attr(H5Acreate2(obj.get(), n.c_str(), ftype, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) fail(what);
    if (H5Awrite(attr.get(), mtype, buf) < 0) fail(what);
  }
};

Hdf5Writer::Hdf5Writer(fs::path path) : impl_(std::make_unique<Impl>(std::move(path))) {
  quiet();
  const fs::path& final_path = impl_->atomic.path();
  const fs::path folder = final_path.parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw InputError("cannot create HDF5 file '" + final_path.string() + "': folder '" + folder.string() +
                     "' does not exist");
  Handle fapl = file_access_plist();
  impl_->file = Handle(H5Fcreate(impl_->atomic.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                       H5Fclose);
  if (!impl_->file.valid())
    throw InputError("cannot create HDF5 file '" + final_path.string() + "': " + hdf5_detail());
  Handle root(H5Oopen(impl_->file.get(), "/", H5P_DEFAULT), H5Oclose);
  try {
    if (!root.valid()) throw std::runtime_error(hdf5_detail());
    write_string_attribute(root.get(), kChecksumMarker, "xxh64 of each dataset's values in its checksum_xxh64");
  } catch (const std::runtime_error& e) {
    throw InputError("cannot create HDF5 file '" + final_path.string() + "': " + e.what());
  }
}

Hdf5Writer::~Hdf5Writer() = default;
Hdf5Writer::Hdf5Writer(Hdf5Writer&&) noexcept = default;
Hdf5Writer& Hdf5Writer::operator=(Hdf5Writer&&) noexcept = default;

const fs::path& Hdf5Writer::path() const { return impl_->atomic.path(); }

void Hdf5Writer::create_group(std::string_view group) { impl_->create_group(normalize(group)); }

bool Hdf5Writer::exists(std::string_view object) const { return path_exists(impl_->id(), normalize(object)); }

void Hdf5Writer::write(std::string_view dataset, std::span<const double> data, const DatasetOptions& opts) {
  write(dataset, data, Shape{data.size()}, opts);
}
void Hdf5Writer::write(std::string_view dataset, std::span<const std::int64_t> data, const DatasetOptions& opts) {
  write(dataset, data, Shape{data.size()}, opts);
}
void Hdf5Writer::write(std::string_view dataset, std::span<const std::int32_t> data, const DatasetOptions& opts) {
  write(dataset, data, Shape{data.size()}, opts);
}
void Hdf5Writer::write(std::string_view dataset, std::span<const double> data, const Shape& shape,
                       const DatasetOptions& opts) {
  impl_->write(dataset, data.data(), data.size(), sizeof(double), Kind::f64, shape, opts);
}
void Hdf5Writer::write(std::string_view dataset, std::span<const std::int64_t> data, const Shape& shape,
                       const DatasetOptions& opts) {
  impl_->write(dataset, data.data(), data.size(), sizeof(std::int64_t), Kind::i64, shape, opts);
}
void Hdf5Writer::write(std::string_view dataset, std::span<const std::int32_t> data, const Shape& shape,
                       const DatasetOptions& opts) {
  impl_->write(dataset, data.data(), data.size(), sizeof(std::int32_t), Kind::i32, shape, opts);
}

void Hdf5Writer::set_attribute(std::string_view object, std::string_view name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  impl_->write_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void Hdf5Writer::set_int_attribute(std::string_view object, std::string_view name, std::int64_t value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  impl_->write_attribute(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), &value);
}

void Hdf5Writer::set_attribute(std::string_view object, std::string_view name, std::string_view value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const std::string text(value);
  const Handle type = fixed_string_type(text);
  impl_->write_attribute(object, name, type.get(), type.get(), space.get(), text.c_str());
}

void Hdf5Writer::set_attribute(std::string_view object, std::string_view name, std::span<const double> values) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  const double dummy = 0.0;  // HDF5 rejects a null buffer even for zero elements
  impl_->write_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(),
                         values.empty() ? &dummy : values.data());
}

void Hdf5Writer::flush() {
  if (H5Fflush(impl_->id(), H5F_SCOPE_GLOBAL) < 0) impl_->fail("(flush)");
}

void Hdf5Writer::commit() {
  (void)impl_->id();  // throws if already committed
  for (const std::string& object : impl_->with_attributes) {
    Handle obj(H5Oopen(impl_->id(), object.c_str(), H5P_DEFAULT), H5Oclose);
    try {
      if (!obj.valid()) throw std::runtime_error(hdf5_detail());
      if (H5Aexists(obj.get(), kAttributeChecksum) > 0) (void)H5Adelete(obj.get(), kAttributeChecksum);
      write_string_attribute(obj.get(), kAttributeChecksum, hex64(attributes_hash(obj.get())));
    } catch (const std::runtime_error& e) {
      throw InputError("cannot write the attribute checksum of '" + object + "'" + impl_->in_file() + ": " + e.what());
    }
  }
  if (!impl_->file.close())
    throw InputError("cannot write HDF5 file '" + path().string() + "': " + hdf5_detail());
  impl_->atomic.commit();
}

bool Hdf5Writer::committed() const { return impl_->atomic.committed(); }

// ---- Reader -------------------------------------------------------------------

struct Hdf5Reader::Impl {
  fs::path path;
  Handle file;
  bool checksummed = false;  // the root has kChecksumMarker: every dataset must carry its hash
  mutable std::set<std::string> attributes_checked;

  /// Checks the hash of an object's attributes, once per object (files with the marker).
  void verify_attributes(hid_t obj, const std::string& p) const {
    if (!checksummed || attributes_checked.count(p)) return;
    bool ok = false;
    const std::string stored = read_string_attribute(obj, kAttributeChecksum, ok);
    (void)H5Eclear2(H5E_DEFAULT);
    std::string actual;
    try {
      actual = hex64(attributes_hash(obj));
    } catch (const std::runtime_error& e) {
      throw InputError("cannot read the attributes of '" + p + "'" + in_file() + ": " + e.what());
    }
    const std::string none = hex64(xxh64({}));  // an object without attributes needs no hash
    if (!ok && actual != none)
      throw InputError("the attributes of '" + p + "'" + in_file() + " have no " + kAttributeChecksum +
                       " checksum, which this file's objects have: the file was changed outside aqueous");
    if (ok && stored != actual)
      throw InputError("the attributes of '" + p + "'" + in_file() +
                       " fail their checksum: the file is corrupted or was changed outside aqueous");
    attributes_checked.insert(p);
  }

  std::string in_file() const { return " in '" + path.string() + "'"; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("cannot read " + what + in_file() + ": " + hdf5_detail());
  }

  Handle open_object(std::string_view object, const char* kind) const {
    quiet();
    const std::string p = normalize(object);
    if (!path_exists(file.get(), p)) throw InputError(std::string(kind) + " '" + p + "' not found" + in_file());
    Handle obj(H5Oopen(file.get(), p.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.valid()) fail(std::string(kind) + " '" + p + "'");
    return obj;
  }

  Handle open_dataset(std::string_view name) const {
    Handle obj = open_object(name, "dataset");
    if (H5Iget_type(obj.get()) != H5I_DATASET)
      throw InputError("'" + normalize(name) + "'" + in_file() + " is a group, not a dataset");
    return obj;
  }

  struct Opened {
    Handle ds, type, space;
    H5T_class_t cls;
    Shape shape;
  };

  /// Opens a numeric dataset; `integers` rejects floating-point data.
  Opened open_numeric(std::string_view name, bool integers) const {
    Opened o;
    o.ds = open_dataset(name);
    o.type = Handle(H5Dget_type(o.ds.get()), H5Tclose);
    o.space = Handle(H5Dget_space(o.ds.get()), H5Sclose);
    if (!o.type.valid() || !o.space.valid()) fail("dataset '" + normalize(name) + "'");
    o.cls = H5Tget_class(o.type.get());
    const std::string what = "dataset '" + normalize(name) + "'" + in_file();
    if (o.cls != H5T_INTEGER && o.cls != H5T_FLOAT) throw InputError(what + " is not numeric");
    if (integers && o.cls == H5T_FLOAT) throw InputError(what + " holds floating-point values, expected integers");
    o.shape = extent(o.space.get());
    return o;
  }

  /// Checks the stored hash of a dataset just read into `buf` as mem_type (n values).
  /// The hash is of the values in the file's own type: read again in that type if
  /// the caller asked for a conversion (e.g. int32 data read as int64).
  void verify(const Opened& o, std::string_view name, const void* buf, hid_t mem_type, std::size_t n) const {
    bool ok = false;
    const std::string stored = read_string_attribute(o.ds.get(), kChecksumAttribute, ok);
    (void)H5Eclear2(H5E_DEFAULT);
    const std::string what = "dataset '" + normalize(name) + "'" + in_file();
    if (!ok) {
      if (checksummed)
        throw InputError(what + " has no " + kChecksumAttribute +
                         " checksum, which every dataset of this file had: the file was changed outside aqueous");
      return;
    }
    Handle native(H5Tget_native_type(o.type.get(), H5T_DIR_ASCEND), H5Tclose);
    if (!native.valid()) fail("dataset '" + normalize(name) + "'");
    std::uint64_t h = 0;
    if (H5Tequal(native.get(), mem_type) > 0) {
      h = xxh64(std::span(static_cast<const std::byte*>(buf), n * H5Tget_size(mem_type)));
    } else {
      std::vector<std::byte> raw(n * H5Tget_size(native.get()));
      if (n > 0 && H5Dread(o.ds.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
        fail("dataset '" + normalize(name) + "'");
      h = xxh64(raw);
    }
    const bool readable = stored.size() == 16 && stored.find_first_not_of("0123456789abcdef") == std::string::npos;
    if (hex64(h) != stored)
      throw InputError(what + " fails its checksum (stored xxh64 " + (readable ? stored : "unreadable") + ", content " + hex64(h) +
                       "): the file is corrupted or was changed outside aqueous");
  }

  template <class T>
  Array<T> read(std::string_view name, hid_t mem_type) const {
    Opened o = open_numeric(name, std::is_integral_v<T>);
    Array<T> a{o.shape, std::vector<T>(n_elements(o.shape))};
    if (!a.data.empty() && H5Dread(o.ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data.data()) < 0)
      fail("dataset '" + normalize(name) + "'");
    verify(o, name, a.data.data(), mem_type, a.data.size());
    return a;
  }

  struct OpenedAttribute {
    Handle attr, type, space;
    H5T_class_t cls;
    std::size_t n;
    std::string label;  // "attribute 'a' of '/x'"
    std::string what;   // label + " in '<file>'"
  };

  OpenedAttribute open_attribute(std::string_view object, std::string_view name) const {
    Handle obj = open_object(object, "object");
    verify_attributes(obj.get(), normalize(object));
    const std::string n(name);
    OpenedAttribute a;
    a.label = "attribute '" + n + "' of '" + normalize(object) + "'";
    a.what = a.label + in_file();
    if (H5Aexists(obj.get(), n.c_str()) <= 0) throw InputError(a.what + " not found");
    a.attr = Handle(H5Aopen(obj.get(), n.c_str(), H5P_DEFAULT), H5Aclose);
    if (!a.attr.valid()) fail("attribute '" + n + "'");
    a.type = Handle(H5Aget_type(a.attr.get()), H5Tclose);
    a.space = Handle(H5Aget_space(a.attr.get()), H5Sclose);
    if (!a.type.valid() || !a.space.valid()) fail("attribute '" + n + "'");
    a.cls = H5Tget_class(a.type.get());
    const hssize_t np = H5Sget_simple_extent_npoints(a.space.get());
    a.n = np > 0 ? static_cast<std::size_t>(np) : 0;
    return a;
  }
};

Hdf5Reader::Hdf5Reader(fs::path path) : impl_(std::make_unique<Impl>()) {
  quiet();
  impl_->path = std::move(path);
  const std::string p = impl_->path.string();
  const auto fail = [&](const std::string& reason) {
    throw InputError("cannot read HDF5 file '" + p + "': " + reason);
  };
  std::error_code ec;
  if (!fs::exists(impl_->path, ec)) fail("no such file");
  if (fs::is_directory(impl_->path, ec)) fail("it is a folder");
  {
    std::ifstream probe(impl_->path, std::ios::binary);
    if (!probe) fail(std::strerror(errno));
  }
  const htri_t is_hdf5 = H5Fis_hdf5(p.c_str());
  if (is_hdf5 == 0) fail("not an HDF5 file");
  if (is_hdf5 < 0) fail(hdf5_detail());
  Handle fapl = file_access_plist();
  impl_->file = Handle(H5Fopen(p.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!impl_->file.valid()) fail(hdf5_detail());
  Handle root(H5Oopen(impl_->file.get(), "/", H5P_DEFAULT), H5Oclose);
  impl_->checksummed = root.valid() && H5Aexists(root.get(), kChecksumMarker) > 0;
  (void)H5Eclear2(H5E_DEFAULT);
}

Hdf5Reader::~Hdf5Reader() = default;
Hdf5Reader::Hdf5Reader(Hdf5Reader&&) noexcept = default;
Hdf5Reader& Hdf5Reader::operator=(Hdf5Reader&&) noexcept = default;

const fs::path& Hdf5Reader::path() const { return impl_->path; }

bool Hdf5Reader::exists(std::string_view object) const { return path_exists(impl_->file.get(), normalize(object)); }
bool Hdf5Reader::is_group(std::string_view object) const {
  return object_type(impl_->file.get(), normalize(object)) == H5I_GROUP;
}
bool Hdf5Reader::is_dataset(std::string_view object) const {
  return object_type(impl_->file.get(), normalize(object)) == H5I_DATASET;
}

std::vector<std::string> Hdf5Reader::list(std::string_view group) const {
  Handle obj = impl_->open_object(group, "group");
  if (H5Iget_type(obj.get()) != H5I_GROUP)
    throw InputError("'" + normalize(group) + "'" + impl_->in_file() + " is a dataset, not a group");
  H5G_info_t info;
  if (H5Gget_info(obj.get(), &info) < 0) impl_->fail("group '" + normalize(group) + "'");
  std::vector<std::string> names;
  names.reserve(info.nlinks);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) impl_->fail("group '" + normalize(group) + "'");
    std::string name(static_cast<std::size_t>(len), '\0');
    (void)H5Lget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1,
                             H5P_DEFAULT);
    names.push_back(std::move(name));
  }
  return names;
}

Shape Hdf5Reader::shape(std::string_view dataset) const {
  Handle ds = impl_->open_dataset(dataset);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (!space.valid()) impl_->fail("dataset '" + normalize(dataset) + "'");
  return extent(space.get());
}

Array<double> Hdf5Reader::read_double(std::string_view dataset) const {
  return impl_->read<double>(dataset, H5T_NATIVE_DOUBLE);
}

Array<std::int64_t> Hdf5Reader::read_int64(std::string_view dataset) const {
  return impl_->read<std::int64_t>(dataset, H5T_NATIVE_INT64);
}

Array<std::int32_t> Hdf5Reader::read_int32(std::string_view dataset) const {
  // Read wide and check: HDF5's own conversion would clip out-of-range values silently.
  Array<std::int64_t> wide = read_int64(dataset);
  Array<std::int32_t> a{wide.shape, std::vector<std::int32_t>(wide.data.size())};
  for (std::size_t i = 0; i < wide.data.size(); ++i) {
    const std::int64_t v = wide.data[i];
    if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
      throw InputError("dataset '" + normalize(dataset) + "'" + impl_->in_file() + ": value " + std::to_string(v) +
                       " does not fit a 32-bit integer");
    a.data[i] = static_cast<std::int32_t>(v);
  }
  return a;
}

void Hdf5Reader::read_into(std::string_view dataset, std::span<double> out) const {
  Impl::Opened o = impl_->open_numeric(dataset, false);
  const std::size_t n = n_elements(o.shape);
  if (n != out.size())
    throw InputError("dataset '" + normalize(dataset) + "'" + impl_->in_file() + " has " + std::to_string(n) +
                     " values (" + shape_text(o.shape) + "), expected " + std::to_string(out.size()));
  if (n > 0 && H5Dread(o.ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    impl_->fail("dataset '" + normalize(dataset) + "'");
  impl_->verify(o, dataset, out.data(), H5T_NATIVE_DOUBLE, n);
}

bool Hdf5Reader::has_attribute(std::string_view object, std::string_view name) const {
  const std::string p = normalize(object);
  if (!path_exists(impl_->file.get(), p)) return false;
  Handle obj(H5Oopen(impl_->file.get(), p.c_str(), H5P_DEFAULT), H5Oclose);
  return obj.valid() && H5Aexists(obj.get(), std::string(name).c_str()) > 0;
}

namespace {
herr_t collect_attribute_name(hid_t, const char* name, const H5A_info_t*, void* client) {
  if (!is_bookkeeping_attribute(name)) static_cast<std::vector<std::string>*>(client)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> Hdf5Reader::attribute_names(std::string_view object) const {
  Handle obj = impl_->open_object(object, "object");
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute_name, &names) < 0)
    impl_->fail("attributes of '" + normalize(object) + "'");
  return names;
}

std::vector<double> Hdf5Reader::attribute_doubles(std::string_view object, std::string_view name) const {
  Impl::OpenedAttribute a = impl_->open_attribute(object, name);
  if (a.cls != H5T_FLOAT && a.cls != H5T_INTEGER) throw InputError(a.what + " is not numeric");
  std::vector<double> v(a.n);
  if (a.n > 0 && H5Aread(a.attr.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) impl_->fail(a.label);
  return v;
}

double Hdf5Reader::attribute_double(std::string_view object, std::string_view name) const {
  const std::vector<double> v = attribute_doubles(object, name);
  if (v.size() != 1)
    throw InputError("attribute '" + std::string(name) + "' of '" + normalize(object) + "'" + impl_->in_file() +
                     " has " + std::to_string(v.size()) + " values, expected one");
  return v[0];
}

std::int64_t Hdf5Reader::attribute_int64(std::string_view object, std::string_view name) const {
  Impl::OpenedAttribute a = impl_->open_attribute(object, name);
  if (a.cls != H5T_INTEGER) throw InputError(a.what + " is not an integer");
  if (a.n != 1) throw InputError(a.what + " has " + std::to_string(a.n) + " values, expected one");
  std::int64_t v = 0;
  if (H5Aread(a.attr.get(), H5T_NATIVE_INT64, &v) < 0) impl_->fail(a.label);
  return v;
}

std::string Hdf5Reader::attribute_string(std::string_view object, std::string_view name) const {
  Impl::OpenedAttribute a = impl_->open_attribute(object, name);
  if (a.cls != H5T_STRING) throw InputError(a.what + " is not a string");
  if (a.n != 1) throw InputError(a.what + " has " + std::to_string(a.n) + " values, expected one");
  std::string s;
  if (!read_scalar_string(a.attr.get(), a.type.get(), s)) impl_->fail(a.label);
  return s;
}

}  // namespace aqueous::io
