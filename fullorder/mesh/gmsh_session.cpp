// Scoped Gmsh session and Gmsh model -> Mesh conversion (internal).
#include "aqueous/mesh/gmsh_session.hpp"

#include "aqueous/common/error.hpp"

#include <gmsh.h>

#include <algorithm>
#include <map>

namespace aqueous::mesh::detail {
namespace {
std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}
constexpr int gmsh_tet4 = 4;  // Gmsh element type: 4-node tetrahedron
constexpr int gmsh_tri3 = 2;  // Gmsh element type: 3-node triangle
}  // namespace

GmshSession::GmshSession(LogFn log) : lock_(gmsh_mutex()), log_(std::move(log)) {
  gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::logger::start();
}

GmshSession::~GmshSession() {
  try {
    flush_log();
    gmsh::logger::stop();
  } catch (...) {
  }
  try {
    gmsh::finalize();
  } catch (...) {
  }
}

void GmshSession::flush_log() {
  std::vector<std::string> lines;
  gmsh::logger::get(lines);
  // Forward only what a user reads: stage summaries, warnings and errors (the
  // per-curve/per-surface lines and progress ticks would be hundreds of lines).
  auto worth_showing = [](const std::string& l) {
    return l.rfind("Warning", 0) == 0 || l.rfind("Error", 0) == 0 || l.find("Done meshing") != std::string::npos ||
           l.find("Final tet. mesh contains") != std::string::npos;
  };
  if (log_)
    for (std::size_t i = n_forwarded_; i < lines.size(); ++i)
      if (worth_showing(lines[i])) log_("gmsh: " + lines[i]);
  n_forwarded_ = lines.size();
}

std::string GmshSession::first_error() const {
  std::vector<std::string> lines;
  gmsh::logger::get(lines);
  for (const auto& l : lines)
    if (l.rfind("Error", 0) == 0) return l;
  return {};
}

std::string GmshSession::last_error() {
  std::string e;
  try {
    gmsh::logger::getLastError(e);
  } catch (...) {
  }
  return e;
}

Mesh mesh_from_current_model(double scale_to_m, const std::string& source) {
  Mesh mesh;
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);

  std::vector<std::size_t> node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(node_tags, coords, parametric);
  const std::size_t max_tag = node_tags.empty() ? 0 : *std::max_element(node_tags.begin(), node_tags.end());
  std::vector<int> slot(max_tag + 1, -1);  // gmsh node tag -> position in node_tags
  for (std::size_t i = 0; i < node_tags.size(); ++i) slot[node_tags[i]] = static_cast<int>(i);
  auto node_slot = [&](std::size_t tag) {
    if (tag > max_tag || slot[tag] < 0) throw InputError(source + ": element uses an unknown node " + std::to_string(tag));
    return slot[tag];
  };

  // Volume groups -> tetrahedra (in Gmsh node slots for now).
  std::map<int, std::string> region_of_entity;  // volume entity -> group name, to detect overlaps
  std::vector<std::array<int, 4>> tets;
  for (const auto& [dim, tag] : groups) {
    if (dim != 3) continue;
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name.empty()) name = "volume_" + std::to_string(tag);
    mesh.regions.push_back({name, tag});
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    for (int e : entities) {
      if (auto [it, fresh] = region_of_entity.emplace(e, name); !fresh)
        throw InputError(source + ": volume " + std::to_string(e) + " belongs to two volume groups ('" + it->second +
                         "' and '" + name + "')");
      std::vector<std::size_t> elem_tags, elem_nodes;
      gmsh::model::mesh::getElementsByType(gmsh_tet4, elem_tags, elem_nodes, e);
      for (std::size_t k = 0; k + 3 < elem_nodes.size(); k += 4) {
        tets.push_back({node_slot(elem_nodes[k]), node_slot(elem_nodes[k + 1]), node_slot(elem_nodes[k + 2]),
                        node_slot(elem_nodes[k + 3])});
        mesh.cell_region.push_back(tag);
      }
    }
  }
  if (tets.empty())
    throw InputError(source + ": no linear tetrahedra in any volume physical group (expected a 3-D tet mesh)");

  // Compact numbering of the nodes used by tetrahedra, in Gmsh node order.
  std::vector<int> used(node_tags.size(), -1);
  for (const auto& t : tets)
    for (int s : t) used[s] = 0;
  for (std::size_t i = 0; i < node_tags.size(); ++i) {
    if (used[i] < 0) continue;
    used[i] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(scale_to_m * coords[3 * i], scale_to_m * coords[3 * i + 1],
                               scale_to_m * coords[3 * i + 2]);
  }
  mesh.cells.reserve(tets.size());
  for (const auto& t : tets) mesh.cells.push_back({used[t[0]], used[t[1]], used[t[2]], used[t[3]]});
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (mesh.cell_volume(c) < 0.0) std::swap(mesh.cells[c][2], mesh.cells[c][3]);

  // Surface groups -> triangles.
  for (const auto& [dim, tag] : groups) {
    if (dim != 2) continue;
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name.empty()) name = "surface_" + std::to_string(tag);
    mesh.boundaries.push_back({name, tag});
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    for (int e : entities) {
      std::vector<std::size_t> elem_tags, elem_nodes;
      gmsh::model::mesh::getElementsByType(gmsh_tri3, elem_tags, elem_nodes, e);
      for (std::size_t k = 0; k + 2 < elem_nodes.size(); k += 3) {
        std::array<int, 3> f{};
        for (int j = 0; j < 3; ++j) {
          f[j] = used[node_slot(elem_nodes[k + j])];
          if (f[j] < 0)
            throw InputError(source + ": a triangle of surface group '" + name +
                             "' uses a node that belongs to no tetrahedron (non-conforming mesh)");
        }
        mesh.faces.push_back(f);
        mesh.face_tag.push_back(tag);
      }
    }
  }
  return mesh;
}

}  // namespace aqueous::mesh::detail
