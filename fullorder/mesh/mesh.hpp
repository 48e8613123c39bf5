#pragma once
// Unstructured linear tetrahedral mesh with named regions and tagged faces.
//
// Plain data, SI units (metres). Produced by mesh/gmsh_io (from a Gmsh MSH 4.1
// file or the in-memory Gmsh model) or by mesh/structured (unit-cube meshes for
// tests). Faces include both outer boundary faces and tagged internal interfaces
// (e.g. implant_surface, the AC/PC pupil interface).
#include <Eigen/Core>

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace aqueous::mesh {

/// A Gmsh physical group: a name and its integer tag.
struct PhysicalGroup {
  std::string name;
  int tag = 0;
};

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;   ///< coordinates [m]
  std::vector<std::array<int, 4>> cells;   ///< tetrahedra, 0-based vertex ids, positive orientation
  std::vector<int> cell_region;            ///< physical volume tag of each cell
  std::vector<std::array<int, 3>> faces;   ///< tagged triangles (boundary + internal interfaces)
  std::vector<int> face_tag;               ///< physical surface tag of each face
  std::vector<PhysicalGroup> regions;      ///< named volume groups
  std::vector<PhysicalGroup> boundaries;   ///< named surface groups

  int n_vertices() const { return static_cast<int>(vertices.size()); }
  int n_cells() const { return static_cast<int>(cells.size()); }
  int n_faces() const { return static_cast<int>(faces.size()); }

  /// Tag of a named volume group; throws InputError naming the group if absent.
  int region_tag(std::string_view name) const;
  /// Tag of a named surface group; throws InputError naming the group if absent.
  int boundary_tag(std::string_view name) const;
  bool has_region(std::string_view name) const;
  bool has_boundary(std::string_view name) const;

  /// Signed volume of cell c [m^3] (positive for a correctly oriented cell).
  double cell_volume(int c) const;
  /// Area of face f [m^2].
  double face_area(int f) const;
};

/// Sum of cell volumes over a region tag [m^3].
double region_volume(const Mesh& mesh, int region_tag);
/// Sum of face areas over a surface tag [m^2].
double boundary_area(const Mesh& mesh, int surface_tag);

}  // namespace aqueous::mesh
