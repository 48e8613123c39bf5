// Outer boundary extraction and tag coverage check (see boundary_tags.hpp).
#include "aqueous/mesh/boundary_tags.hpp"

#include <algorithm>
#include <map>

namespace aqueous::mesh {
namespace {
using Key = std::array<int, 3>;
Key sorted(std::array<int, 3> f) {
  std::sort(f.begin(), f.end());
  return f;
}
// Faces of a positively oriented tet (a,b,c,d), opposite each vertex, outward.
constexpr int local_faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
}  // namespace

std::vector<std::array<int, 3>> outer_boundary_faces(const Mesh& mesh) {
  std::vector<std::pair<Key, std::array<int, 3>>> all;
  all.reserve(4 * mesh.cells.size());
  for (const auto& t : mesh.cells)
    for (const auto& lf : local_faces) {
      const std::array<int, 3> f{t[lf[0]], t[lf[1]], t[lf[2]]};
      all.emplace_back(sorted(f), f);
    }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::array<int, 3>> boundary;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j].first == all[i].first) ++j;
    if (j - i == 1) boundary.push_back(all[i].second);
    i = j;
  }
  return boundary;
}

BoundaryTagReport check_boundary_tags(const Mesh& mesh, std::span<const std::string_view> groups) {
  std::vector<int> tags;
  for (auto g : groups) tags.push_back(mesh.boundary_tag(g));
  std::map<Key, int> count;  // boundary face -> number of group triangles on it
  BoundaryTagReport report;
  for (const auto& f : outer_boundary_faces(mesh)) count.emplace(sorted(f), 0);
  report.n_boundary_faces = static_cast<int>(count.size());
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (std::find(tags.begin(), tags.end(), mesh.face_tag[f]) == tags.end()) continue;
    const auto it = count.find(sorted(mesh.faces[f]));
    if (it == count.end())
      ++report.n_tagged_interior;
    else
      ++it->second;
  }
  for (const auto& [key, n] : count) {
    if (n == 0 && report.n_untagged++ == 0) report.first_untagged = key;
    if (n > 1) ++report.n_multiply_tagged;
  }
  return report;
}

}  // namespace aqueous::mesh
