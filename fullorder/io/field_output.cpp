// Mesh + fields to HDF5 with an XDMF 3 sidecar; see field_output.hpp for the layout.
#include "aqueous/io/field_output.hpp"

#include "aqueous/io/atomic_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace aqueous::io {
namespace fs = std::filesystem;

std::string_view to_string(FieldLocation location) {
  switch (location) {
    case FieldLocation::vertices: return "vertices";
    case FieldLocation::p2_nodes: return "p2_nodes";
    case FieldLocation::cells: return "cells";
  }
  return "?";
}

namespace {

constexpr int format_version = 1;

/// Names end up in HDF5 paths and XML: keep them plain.
void check_name(std::string_view name, const char* what) {
  const bool ok_chars = std::all_of(name.begin(), name.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
           ch == '-' || ch == '.';
  });
  if (name.empty() || !ok_chars || name == "." || name == "..")
    throw std::invalid_argument(std::string(what) + " name '" + std::string(name) +
                                "' must be non-empty and use only letters, digits, '_', '-', '.'");
}

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

/// Shortest text that reads back as the same double.
std::string exact(double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

fs::path strip_extension(const fs::path& stem) {
  const fs::path ext = stem.extension();
  if (ext == ".h5" || ext == ".xdmf") return fs::path(stem).replace_extension();
  return stem;
}

fs::path with_suffix(const fs::path& stem, const char* suffix) {
  fs::path p = stem;
  p += suffix;
  return p;
}

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> flat;
  flat.reserve(3 * points.size());
  for (const auto& x : points) flat.insert(flat.end(), {x[0], x[1], x[2]});
  return flat;
}

template <std::size_t K>
std::vector<std::int32_t> flatten(const std::vector<std::array<int, K>>& cells, std::size_t n_nodes,
                                  const char* what) {
  std::vector<std::int32_t> flat;
  flat.reserve(K * cells.size());
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int v : cells[c]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n_nodes)
        throw std::invalid_argument(std::string(what) + " " + std::to_string(c) + " refers to node " +
                                    std::to_string(v) + " of " + std::to_string(n_nodes));
      flat.push_back(v);
    }
  }
  return flat;
}

void name_tags(Hdf5Writer& h5, const char* dataset, const std::vector<mesh::PhysicalGroup>& groups) {
  for (const auto& g : groups)
    if (!g.name.empty()) h5.set_attribute(dataset, g.name, g.tag);
}

// ---- XDMF text -------------------------------------------------------------

struct XdmfItem {
  std::string dims;    // "M 4"
  const char* number;  // "Float" | "Int"
  int precision;
  std::string h5_path;
};

std::string dims_text(std::size_t rows, int cols) {
  return cols == 1 ? std::to_string(rows) : std::to_string(rows) + " " + std::to_string(cols);
}

}  // namespace

struct FieldWriter::Impl {
  struct Series {
    FieldSpec spec;
    std::size_t n_written = 0;  // steps with a value
  };

  fs::path h5_path, xdmf_path;
  Hdf5Writer h5;
  std::size_t n_vertices = 0, n_cells = 0, n_p2_nodes = 0;
  bool has_p2 = false, has_regions = false;
  std::vector<FieldSpec> statics;
  std::vector<Series> series;
  std::vector<double> times;
  bool committed = false;

  Impl(fs::path h5p, fs::path xdmfp) : h5_path(h5p), xdmf_path(std::move(xdmfp)), h5(std::move(h5p)) {}

  void check_open() const {
    if (committed) throw std::logic_error("FieldWriter: '" + h5_path.string() + "' is already committed");
  }

  std::size_t n_points(FieldLocation loc) const {
    switch (loc) {
      case FieldLocation::vertices: return n_vertices;
      case FieldLocation::p2_nodes: return n_p2_nodes;
      case FieldLocation::cells: return n_cells;
    }
    return 0;
  }

  bool has_name(std::string_view name) const {
    for (const auto& s : statics)
      if (s.name == name) return true;
    for (const auto& s : series)
      if (s.spec.name == name) return true;
    return false;
  }

  void check_spec(const FieldSpec& spec) const {
    check_name(spec.name, "field");
    if (has_name(spec.name)) throw std::invalid_argument("field '" + spec.name + "' is already in the file");
    if (spec.n_components != 1 && spec.n_components != 3)
      throw std::invalid_argument("field '" + spec.name + "': n_components must be 1 or 3, not " +
                                  std::to_string(spec.n_components));
    if (spec.location == FieldLocation::p2_nodes && !has_p2)
      throw std::invalid_argument("field '" + spec.name + "' is on P2 nodes but the writer has no P2 geometry");
  }

  void check_size(const FieldSpec& spec, std::size_t n) const {
    const std::size_t expected = n_points(spec.location) * static_cast<std::size_t>(spec.n_components);
    if (n != expected)
      throw std::invalid_argument("field '" + spec.name + "': " + std::to_string(n) + " values, expected " +
                                  std::to_string(expected) + " (" + std::to_string(n_points(spec.location)) + " " +
                                  std::string(to_string(spec.location)) + " x " +
                                  std::to_string(spec.n_components) + ")");
  }

  void write_values(const std::string& path, const FieldSpec& spec, std::span<const double> values) {
    const std::size_t n = n_points(spec.location);
    if (spec.n_components == 1)
      h5.write(path, values);
    else
      h5.write(path, values, Shape{n, static_cast<std::size_t>(spec.n_components)});
  }

  void describe(const std::string& path, const FieldSpec& spec) {
    h5.set_attribute(path, "unit", spec.unit);
    h5.set_attribute(path, "location", to_string(spec.location));
    h5.set_attribute(path, "n_components", spec.n_components);
  }

  Series& find_series(std::string_view name) {
    for (auto& s : series)
      if (s.spec.name == name) return s;
    throw std::invalid_argument("FieldWriter: no time series named '" + std::string(name) +
                                "' (declare it with add_series)");
  }

  void check_step_complete() const {
    for (const auto& s : series)
      if (s.n_written != times.size())
        throw std::logic_error("FieldWriter: series '" + s.spec.name + "' has no value at step " +
                               std::to_string(times.size() - 1) + " (t = " + exact(times.back()) + " s)");
  }

  // -- XDMF --
  std::string item(const XdmfItem& it, const std::string& indent) const {
    return indent + "<DataItem Dimensions=\"" + it.dims + "\" NumberType=\"" + it.number + "\" Precision=\"" +
           std::to_string(it.precision) + "\" Format=\"HDF\">" + xml_escape(h5_path.filename().string()) + ":" +
           it.h5_path + "</DataItem>\n";
  }

  std::string attribute(const FieldSpec& spec, const std::string& h5_dataset, const std::string& indent) const {
    const bool cell = spec.location == FieldLocation::cells;
    std::string s = indent + "<Attribute Name=\"" + xml_escape(spec.name) + "\" AttributeType=\"" +
                    (spec.n_components == 1 ? "Scalar" : "Vector") + "\" Center=\"" + (cell ? "Cell" : "Node") +
                    "\">\n";
    s += item({dims_text(n_points(spec.location), spec.n_components), "Float", 8, h5_dataset}, indent + "  ");
    return s + indent + "</Attribute>\n";
  }

  /// One uniform grid: the P1 mesh or the P2 mesh, at step k (or static if k < 0).
  std::string grid(bool p2, long k, const std::string& indent) const {
    std::string name = p2 ? "mesh_p2" : "mesh";
    if (k >= 0) {
      name += '_';
      name += std::to_string(k);
    }
    const std::string in = indent + "  ";
    std::string s = indent + "<Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
    if (k >= 0) s += in + "<Time Value=\"" + exact(times[static_cast<std::size_t>(k)]) + "\"/>\n";
    s += in + "<Topology TopologyType=\"" + (p2 ? "Tetrahedron_10" : "Tetrahedron") + "\" NumberOfElements=\"" +
         std::to_string(n_cells) + "\">\n";
    s += item({dims_text(n_cells, p2 ? 10 : 4), "Int", 4, p2 ? "/mesh/p2/cells" : "/mesh/cells"}, in + "  ");
    s += in + "</Topology>\n";
    s += in + "<Geometry GeometryType=\"XYZ\">\n";
    s += item({dims_text(p2 ? n_p2_nodes : n_vertices, 3), "Float", 8, p2 ? "/mesh/p2/nodes" : "/mesh/vertices"},
              in + "  ");
    s += in + "</Geometry>\n";
    if (has_regions) {
      s += in + "<Attribute Name=\"region\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
      s += item({dims_text(n_cells, 1), "Int", 4, "/mesh/cell_region"}, in + "  ");
      s += in + "</Attribute>\n";
    }
    const auto on_this_grid = [&](const FieldSpec& f) {
      return f.location == FieldLocation::cells || (f.location == FieldLocation::p2_nodes) == p2;
    };
    for (const auto& f : statics)
      if (on_this_grid(f)) s += attribute(f, "/fields/" + f.name, in);
    if (k >= 0)
      for (const auto& sr : series)
        if (on_this_grid(sr.spec)) s += attribute(sr.spec, "/fields/" + sr.spec.name + "/" + std::to_string(k), in);
    return s + indent + "</Grid>\n";
  }

  std::string xdmf() const {
    std::string s = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n";
    s += "<!-- written by aqueous; heavy data in " + xml_escape(h5_path.filename().string()) + " -->\n";
    s += "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n";
    s += "  <Domain>\n";
    for (bool p2 : {false, true}) {
      if (p2 && !has_p2) continue;
      if (times.empty()) {
        s += grid(p2, -1, "    ");
      } else {
        s += std::string("    <Grid Name=\"") + (p2 ? "mesh_p2" : "mesh") +
             "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for (std::size_t k = 0; k < times.size(); ++k) s += grid(p2, static_cast<long>(k), "      ");
        s += "    </Grid>\n";
      }
    }
    s += "  </Domain>\n</Xdmf>\n";
    return s;
  }
};

FieldWriter::FieldWriter(const fs::path& stem, const mesh::Mesh& mesh, const P2Geometry* p2) {
  const fs::path base = strip_extension(stem);
  impl_ = std::make_unique<Impl>(with_suffix(base, ".h5"), with_suffix(base, ".xdmf"));
  Impl& m = *impl_;
  Hdf5Writer& h5 = m.h5;

  m.n_vertices = mesh.vertices.size();
  m.n_cells = mesh.cells.size();
  if (!mesh.cell_region.empty() && mesh.cell_region.size() != m.n_cells)
    throw std::invalid_argument("mesh has " + std::to_string(m.n_cells) + " cells but " +
                                std::to_string(mesh.cell_region.size()) + " cell region tags");
  if (mesh.face_tag.size() != mesh.faces.size())
    throw std::invalid_argument("mesh has " + std::to_string(mesh.faces.size()) + " faces but " +
                                std::to_string(mesh.face_tag.size()) + " face tags");

  h5.set_attribute("/", "format", "aqueous-fields");
  h5.set_attribute("/", "format_version", format_version);

  h5.write("/mesh/vertices", std::span<const double>(flatten(mesh.vertices)), Shape{m.n_vertices, 3});
  h5.set_attribute("/mesh/vertices", "unit", "m");
  h5.write("/mesh/cells", std::span<const std::int32_t>(flatten(mesh.cells, m.n_vertices, "cell")),
           Shape{m.n_cells, 4});
  if (!mesh.cell_region.empty()) {
    h5.write("/mesh/cell_region", std::span<const std::int32_t>(mesh.cell_region));
    name_tags(h5, "/mesh/cell_region", mesh.regions);
    m.has_regions = true;
  }
  h5.write("/mesh/faces", std::span<const std::int32_t>(flatten(mesh.faces, m.n_vertices, "face")),
           Shape{mesh.faces.size(), 3});
  h5.write("/mesh/face_tag", std::span<const std::int32_t>(mesh.face_tag));
  name_tags(h5, "/mesh/face_tag", mesh.boundaries);

  if (p2) {
    if (p2->cells.size() != m.n_cells)
      throw std::invalid_argument("P2 geometry has " + std::to_string(p2->cells.size()) + " cells, mesh has " +
                                  std::to_string(m.n_cells));
    m.n_p2_nodes = p2->nodes.size();
    m.has_p2 = true;
    h5.write("/mesh/p2/nodes", std::span<const double>(flatten(p2->nodes)), Shape{m.n_p2_nodes, 3});
    h5.set_attribute("/mesh/p2/nodes", "unit", "m");
    h5.write("/mesh/p2/cells", std::span<const std::int32_t>(flatten(p2->cells, m.n_p2_nodes, "P2 cell")),
             Shape{m.n_cells, 10});
    h5.set_attribute("/mesh/p2/cells", "node_order", "VTK_QUADRATIC_TETRA: v0 v1 v2 v3 e01 e12 e02 e03 e13 e23");
  }
  h5.create_group("/fields");
}

FieldWriter::~FieldWriter() = default;
FieldWriter::FieldWriter(FieldWriter&&) noexcept = default;
FieldWriter& FieldWriter::operator=(FieldWriter&&) noexcept = default;

const fs::path& FieldWriter::h5_path() const { return impl_->h5_path; }
const fs::path& FieldWriter::xdmf_path() const { return impl_->xdmf_path; }
std::size_t FieldWriter::n_points(FieldLocation location) const { return impl_->n_points(location); }
std::size_t FieldWriter::n_steps() const { return impl_->times.size(); }
Hdf5Writer& FieldWriter::hdf5() { return impl_->h5; }

void FieldWriter::add_field(const FieldSpec& spec, std::span<const double> values) {
  Impl& m = *impl_;
  m.check_open();
  m.check_spec(spec);
  m.check_size(spec, values.size());
  const std::string path = "/fields/" + spec.name;
  m.write_values(path, spec, values);
  m.describe(path, spec);
  m.statics.push_back(spec);
}

void FieldWriter::add_series(const FieldSpec& spec) {
  Impl& m = *impl_;
  m.check_open();
  if (!m.times.empty())
    throw std::logic_error("FieldWriter: series '" + spec.name + "' declared after the first step");
  m.check_spec(spec);
  const std::string path = "/fields/" + spec.name;
  m.h5.create_group(path);
  m.describe(path, spec);
  m.series.push_back({spec, 0});
}

void FieldWriter::begin_step(double time_s) {
  Impl& m = *impl_;
  m.check_open();
  if (!m.times.empty()) m.check_step_complete();
  if (!std::isfinite(time_s) || (!m.times.empty() && !(time_s > m.times.back())))
    throw std::invalid_argument("FieldWriter: output time " + exact(time_s) +
                                " s must be finite and after the previous one" +
                                (m.times.empty() ? std::string() : " (" + exact(m.times.back()) + " s)"));
  m.times.push_back(time_s);
}

void FieldWriter::write_step(std::string_view name, std::span<const double> values) {
  Impl& m = *impl_;
  m.check_open();
  Impl::Series& s = m.find_series(name);
  if (m.times.empty()) throw std::logic_error("FieldWriter: write_step('" + s.spec.name + "') before begin_step");
  if (s.n_written == m.times.size())
    throw std::logic_error("FieldWriter: series '" + s.spec.name + "' already written at step " +
                           std::to_string(m.times.size() - 1));
  m.check_size(s.spec, values.size());
  m.write_values("/fields/" + s.spec.name + "/" + std::to_string(s.n_written), s.spec, values);
  ++s.n_written;
}

void FieldWriter::append_step(double time_s, std::string_view name, std::span<const double> values) {
  begin_step(time_s);
  write_step(name, values);
}

void FieldWriter::flush() {
  impl_->check_open();
  impl_->h5.flush();
}

void FieldWriter::commit() {
  Impl& m = *impl_;
  m.check_open();
  if (!m.times.empty()) {
    m.check_step_complete();
    m.h5.write("/times", std::span<const double>(m.times));
    m.h5.set_attribute("/times", "unit", "s");
  }
  for (const auto& s : m.series)
    m.h5.set_attribute("/fields/" + s.spec.name, "n_steps", s.n_written);
  m.h5.commit();
  write_text_atomic(m.xdmf_path, m.xdmf());
  m.committed = true;
}

void write_field_file(const fs::path& stem, const mesh::Mesh& mesh, const FieldFile& file) {
  for (const auto& f : file.fields)
    if (!f.steps.empty() && f.steps.size() != file.times_s.size())
      throw std::invalid_argument("field '" + f.spec.name + "' has " + std::to_string(f.steps.size()) +
                                  " steps but the file has " + std::to_string(file.times_s.size()) + " times");
  FieldWriter out(stem, mesh, file.p2);
  for (const auto& f : file.fields) {
    if (f.steps.empty())
      out.add_field(f.spec, f.values);
    else
      out.add_series(f.spec);
  }
  for (std::size_t k = 0; k < file.times_s.size(); ++k) {
    out.begin_step(file.times_s[k]);
    for (const auto& f : file.fields)
      if (!f.steps.empty()) out.write_step(f.spec.name, f.steps[k]);
  }
  out.commit();
}

void write_plane_field(Hdf5Writer& out, const PlaneGrid& grid, std::string_view field, std::string_view unit,
                       std::span<const double> values) {
  check_name(grid.name, "plane");
  check_name(field, "plane field");
  if (grid.n_u < 0 || grid.n_v < 0)
    throw std::invalid_argument("plane '" + grid.name + "': negative sample counts");
  const std::size_t n_u = static_cast<std::size_t>(grid.n_u), n_v = static_cast<std::size_t>(grid.n_v);
  if (values.size() != n_u * n_v)
    throw std::invalid_argument("plane '" + grid.name + "' field '" + std::string(field) + "': " +
                                std::to_string(values.size()) + " values, expected " + std::to_string(n_u) +
                                " x " + std::to_string(n_v));
  const std::string group = "/planes/" + grid.name;
  const std::string path = group + "/" + std::string(field);
  out.write(path, values, Shape{n_v, n_u});
  out.set_attribute(path, "unit", unit);
  const auto vec = [](const Eigen::Vector3d& x) { return std::vector<double>{x[0], x[1], x[2]}; };
  out.set_attribute(group, "origin", std::span<const double>(vec(grid.origin)));
  out.set_attribute(group, "axis_u", std::span<const double>(vec(grid.axis_u)));
  out.set_attribute(group, "axis_v", std::span<const double>(vec(grid.axis_v)));
  const std::vector<double> spacing{grid.spacing_u_m, grid.spacing_v_m};
  out.set_attribute(group, "spacing", std::span<const double>(spacing));
  out.set_attribute(group, "n_u", grid.n_u);
  out.set_attribute(group, "n_v", grid.n_v);
  out.set_attribute(group, "length_unit", "m");
}

}  // namespace aqueous::io
