#pragma once
// Element quality of a linear tetrahedral mesh (no Gmsh).
//
// Per cell: the minimum of its six dihedral angles (70.53 deg for a regular
// tetrahedron) and the radius ratio 3 r_in / r_circ (1 for a regular one, 0 for
// a flat one). A cell is degenerate if |V| <= 1e-12 l^3 (l = its longest edge)
// and inverted if V < 0 otherwise.
#include "aqueous/mesh/mesh.hpp"

namespace aqueous::mesh {

struct QualityReport {
  int n_cells = 0;
  double min_dihedral_deg = 0;       ///< smallest dihedral angle over all cells
  double mean_min_dihedral_deg = 0;  ///< mean over cells of each cell's smallest dihedral angle
  double min_radius_ratio = 0;       ///< smallest 3 r_in / r_circ
  double mean_radius_ratio = 0;      ///< mean 3 r_in / r_circ
  int n_inverted = 0;                ///< cells with negative volume
  int n_degenerate = 0;              ///< cells with |V| <= 1e-12 l_max^3
};

/// Quality figures of every cell (inverted cells are measured by |V|).
QualityReport mesh_quality(const Mesh& mesh);

/// Throws InputError ("mesh has N inverted and M degenerate cells ...") if any
/// cell is inverted or degenerate; returns the report otherwise.
QualityReport check_quality(const Mesh& mesh);

}  // namespace aqueous::mesh
