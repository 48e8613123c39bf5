#pragma once
// Mesh + fields to `<stem>.h5` with an XDMF 3 sidecar `<stem>.xdmf` that ParaView
// opens (File > Open > <stem>.xdmf, "Xdmf3 Reader"). Python reads the .h5 directly.
//
// HDF5 layout (float64 unless noted, row-major, lengths in metres):
//   /                         attrs format="aqueous-fields", format_version=1
//   /mesh/vertices            [N,3]   attr unit="m"
//   /mesh/cells               [M,4]   int32, 0-based vertex ids
//   /mesh/cell_region         [M]     int32 region tag; one int attribute per region name
//   /mesh/faces, /mesh/face_tag [F,3], [F] int32; one int attribute of face_tag per boundary name
//   /mesh/p2/nodes            [N2,3]  (only with P2 geometry)
//   /mesh/p2/cells            [M,10]  int32, Tetrahedron_10 order (see P2Geometry)
//   /fields/<name>            [n] or [n,3]     a static field
//   /fields/<name>/<k>        [n] or [n,3]     step k = 0,1,... of a time series (group)
//       attrs of /fields/<name>: unit, location ("vertices"|"p2_nodes"|"cells"),
//       n_components, and for a series n_steps
//   /times                    [K]     output times of the series, attr unit="s"
//   /planes/<plane>/<field>   [n_v,n_u] regular samples, see write_plane_field
//
// XDMF: one grid "mesh" (linear tets, vertex and cell fields) and, with P2
// geometry, one grid "mesh_p2" (Tetrahedron_10, P2-node and cell fields). For a
// time series each is a Temporal collection with one grid per time; static fields
// and the cell tags ("region") appear at every time. DataItems name the .h5 by its
// file name, so the pair can be moved together.
//
// Not yet: time series of plane samples, face (boundary) grids in the XDMF,
// reading a Mesh back from a field file.
#include "aqueous/io/hdf5_file.hpp"
#include "aqueous/mesh/mesh.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace aqueous::io {

/// Where a field's values live.
enum class FieldLocation {
  vertices,  ///< P1: one value per mesh vertex
  p2_nodes,  ///< P2: one value per P2Geometry node
  cells,     ///< one value per tetrahedron (shown on both grids)
};

/// Name used in the `location` attribute: "vertices", "p2_nodes", "cells".
std::string_view to_string(FieldLocation location);

/// Quadratic geometry, for fields on P2 nodes.
///
/// Node order within a cell is VTK's quadratic tetra (XDMF Tetrahedron_10):
/// 0..3 the vertices v0..v3, then the edge midpoints
/// 4:(v0,v1) 5:(v1,v2) 6:(v0,v2) 7:(v0,v3) 8:(v1,v3) 9:(v2,v3).
/// Cell c is the same tetrahedron as mesh cell c (cells.size() == mesh.n_cells()).
struct P2Geometry {
  std::vector<Eigen::Vector3d> nodes;      ///< coordinates of all P2 nodes [m]
  std::vector<std::array<int, 10>> cells;  ///< 0-based node ids
};

/// What a field is.
struct FieldSpec {
  std::string name;  ///< letters, digits, '_', '-', '.'; HDF5 name and ParaView array name
  std::string unit;  ///< e.g. "m/s", "K", "kg/m^3" (attribute `unit`)
  FieldLocation location = FieldLocation::vertices;
  int n_components = 1;  ///< 1 scalar, or 3 vector stored point-major (x0,y0,z0,x1,...)
};

/// A field and its values, for write_field_file().
struct Field {
  FieldSpec spec;
  std::vector<double> values;              ///< static field, n_points * n_components (if steps is empty)
  std::vector<std::vector<double>> steps;  ///< time series: steps[k] at FieldFile::times_s[k]
};

/// Everything but the mesh for write_field_file().
struct FieldFile {
  const P2Geometry* p2 = nullptr;  ///< optional quadratic geometry (not owned)
  std::vector<double> times_s;     ///< output times, strictly increasing; empty = static file
  std::vector<Field> fields;
};

/// Incremental writer: mesh at construction, fields as they come, publish at commit().
///
/// Typical time loop:
/// @code
///   FieldWriter out("results/transport", mesh, &p2);
///   out.add_field({"u", "m/s", FieldLocation::p2_nodes, 3}, u);
///   out.add_series({"c", "kg/m^3", FieldLocation::p2_nodes, 1});
///   for (...) { out.append_step(t, "c", c); if (k % 20 == 0) out.flush(); }
///   out.commit();   // <stem>.h5 then <stem>.xdmf appear
/// @endcode
/// Nothing appears at the final paths before commit(); destroying the writer
/// without commit() leaves previous outputs untouched.
class FieldWriter {
public:
  /// Writes the mesh (and P2 geometry) to a temporary `<stem>.h5`.
  /// @param[in] stem output path without extension (a trailing .h5/.xdmf is dropped);
  ///            its folder must exist (ensure_output_dir).
  /// @param[in] p2 optional quadratic geometry, copied to the file (not kept).
  /// @throws std::invalid_argument if mesh or P2 connectivity is inconsistent;
  ///         InputError if the file cannot be created.
  FieldWriter(const std::filesystem::path& stem, const mesh::Mesh& mesh, const P2Geometry* p2 = nullptr);
  ~FieldWriter();
  FieldWriter(FieldWriter&&) noexcept;
  FieldWriter& operator=(FieldWriter&&) noexcept;

  const std::filesystem::path& h5_path() const;
  const std::filesystem::path& xdmf_path() const;
  /// Number of points (or cells) a field at this location has.
  std::size_t n_points(FieldLocation location) const;

  /// Adds a time-independent field (at any time before commit()).
  /// @throws std::invalid_argument for a bad name, duplicate, P2 without P2
  ///         geometry, or values.size() != n_points(location) * n_components.
  void add_field(const FieldSpec& spec, std::span<const double> values);
  /// Declares a time-dependent field; before the first step.
  void add_series(const FieldSpec& spec);

  /// Opens output step k = n_steps() at `time_s` (strictly larger than the last).
  /// @throws std::logic_error if a series misses its value at the previous step.
  void begin_step(double time_s);
  /// Values of a declared series at the open step (once per series and step).
  void write_step(std::string_view name, std::span<const double> values);
  /// begin_step(time_s) then write_step(name, values), for one-series files.
  void append_step(double time_s, std::string_view name, std::span<const double> values);
  std::size_t n_steps() const;

  /// Flushes HDF5 buffers to the (still temporary) file.
  void flush();
  /// Writes /times, publishes `<stem>.h5` then `<stem>.xdmf`. A file with
  /// series but no step is written as a static file without them.
  /// @throws std::logic_error if the last step is incomplete; InputError on I/O failure.
  void commit();

  /// The underlying file, for extra datasets (parameters, planes, operators).
  /// Keep clear of /mesh, /fields and /times.
  Hdf5Writer& hdf5();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a whole field file in one go (static or time series); see FieldWriter.
/// @throws std::invalid_argument if a series does not have one array per time.
void write_field_file(const std::filesystem::path& stem, const mesh::Mesh& mesh, const FieldFile& file);

/// A regular grid of samples on a plane, for contour plots.
///
/// Sample (i, j), 0 <= i < n_u, 0 <= j < n_v, is at
/// origin + i * spacing_u_m * axis_u + j * spacing_v_m * axis_v.
struct PlaneGrid {
  std::string name;  ///< group /planes/<name>
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< sample (0,0) [m]
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX(); ///< unit in-plane direction of i
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY(); ///< unit in-plane direction of j
  double spacing_u_m = 0.0;
  double spacing_v_m = 0.0;
  int n_u = 0;
  int n_v = 0;

  Eigen::Vector3d point(int i, int j) const {
    return origin + (i * spacing_u_m) * axis_u + (j * spacing_v_m) * axis_v;
  }
};

/// Writes `/planes/<grid.name>/<field>`: an [n_v, n_u] float64 dataset with
/// values[j * n_u + i] at sample (i, j) (so rows are v, as matplotlib's
/// contourf(U, V, Z) expects), NaN marking samples outside the domain; attribute
/// `unit`. The group gets attributes origin, axis_u, axis_v (3 values each, m),
/// spacing ([du, dv], m), n_u, n_v, set again on every call: several fields can
/// share one plane, given the same PlaneGrid.
/// Python: `z = f["planes/mid/c"][...]; du, dv = f["planes/mid"].attrs["spacing"]`.
/// @throws std::invalid_argument for a bad name or values.size() != n_u * n_v.
void write_plane_field(Hdf5Writer& out, const PlaneGrid& grid, std::string_view field, std::string_view unit,
                       std::span<const double> values);

}  // namespace aqueous::io
