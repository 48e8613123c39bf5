// FNV-1a 64 fingerprint of a mesh (see mesh_checksum.hpp).
#include "aqueous/mesh/mesh_checksum.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace aqueous::mesh {
namespace {

struct Fnv1a {
  std::uint64_t h = 14695981039346656037ull;
  template <class T>
  void add(const T& value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (unsigned char b : bytes) {
      h ^= b;
      h *= 1099511628211ull;
    }
  }
};

}  // namespace

std::string mesh_checksum(const Mesh& mesh) {
  Fnv1a f;
  f.add(static_cast<std::int64_t>(mesh.n_vertices()));
  f.add(static_cast<std::int64_t>(mesh.n_cells()));
  for (const auto& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) f.add(v(k));
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    for (int a : mesh.cells[c]) f.add(static_cast<std::int32_t>(a));
    f.add(static_cast<std::int32_t>(mesh.cell_region[c]));
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(f.h));
  return out;
}

}  // namespace aqueous::mesh
