// Field files: mesh + fields in HDF5 with an XDMF sidecar ParaView opens.
//
// The mesh is made here (a cube cut into 6 Kuhn tetrahedra, two regions), so the
// test does not depend on the mesh layer. The XDMF is checked twice: in C++
// (every DataItem names a dataset of the stated shape) and, when /usr/bin/python3
// has h5py, by xdmf_check.py (ElementTree + h5py, independent of this code).
#include "aqueous/io/field_output.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "io_test_util.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using aqueous::InputError;
using aqueous::mesh::Mesh;
using namespace aqueous::io;
using namespace aqueous::io::test;

namespace {

constexpr double side_m = 2e-3;  // a 2 mm cube: coordinates are stored in metres

/// Cube [0, side]^3 cut into 6 positively oriented tetrahedra around the 0-7 diagonal;
/// cells 0-2 in region 1 ("anterior_chamber"), 3-5 in region 2 ("implant").
Mesh cube_mesh() {
  Mesh m;
  for (int v = 0; v < 8; ++v) m.vertices.emplace_back(side_m * (v & 1), side_m * ((v >> 1) & 1), side_m * ((v >> 2) & 1));
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    std::array<int, 4> t{0, 1 << p[0], (1 << p[0]) | (1 << p[1]), 7};
    const Eigen::Vector3d a = m.vertices[t[1]] - m.vertices[t[0]], b = m.vertices[t[2]] - m.vertices[t[0]],
                          c = m.vertices[t[3]] - m.vertices[t[0]];
    if (a.dot(b.cross(c)) < 0) std::swap(t[2], t[3]);
    m.cells.push_back(t);
    m.cell_region.push_back(m.cells.size() <= 3 ? 1 : 2);
  }
  m.faces = {{0, 1, 3}, {0, 3, 2}};  // the z = 0 side
  m.face_tag = {5, 5};
  m.regions = {{"anterior_chamber", 1}, {"implant", 2}};
  m.boundaries = {{"cornea", 5}};
  return m;
}

/// P2 nodes: the vertices, then one midpoint per edge, in VTK quadratic-tetra order.
P2Geometry p2_of(const Mesh& m) {
  P2Geometry g;
  g.nodes = m.vertices;
  std::map<std::pair<int, int>, int> midpoint;
  const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
  for (const auto& t : m.cells) {
    std::array<int, 10> c{};
    for (int i = 0; i < 4; ++i) c[i] = t[i];
    for (int e = 0; e < 6; ++e) {
      const int a = t[edges[e][0]], b = t[edges[e][1]];
      const auto key = std::minmax(a, b);
      auto [it, fresh] = midpoint.try_emplace({key.first, key.second}, static_cast<int>(g.nodes.size()));
      if (fresh) g.nodes.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
      c[4 + e] = it->second;
    }
    g.cells.push_back(c);
  }
  return g;
}

std::vector<double> scalar_of(const std::vector<Eigen::Vector3d>& pts, double a, double b) {
  std::vector<double> v;
  for (const auto& x : pts) v.push_back(a + b * x[0] / side_m);
  return v;
}

std::vector<double> vector_of(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<double> v;
  for (const auto& x : pts) v.insert(v.end(), {x[1], -x[0], 0.25 * x[2]});
  return v;
}

struct XdmfItem {
  std::vector<std::size_t> dims;
  std::string number;
  int precision;
  std::string file, dataset;
};

/// The HDF DataItems of an XDMF text (the format this library writes).
std::vector<XdmfItem> data_items(const std::string& xdmf) {
  static const std::regex re(
      R"re(<DataItem Dimensions="([0-9 ]+)" NumberType="(\w+)" Precision="(\d)" Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
  std::vector<XdmfItem> items;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), re); it != std::sregex_iterator(); ++it) {
    XdmfItem item;
    std::istringstream dims((*it)[1]);
    for (std::size_t d; dims >> d;) item.dims.push_back(d);
    item.number = (*it)[2];
    item.precision = std::stoi((*it)[3]);
    item.file = (*it)[4];
    item.dataset = (*it)[5];
    items.push_back(item);
  }
  return items;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t k = text.find(what); k != std::string::npos; k = text.find(what, k + 1)) ++n;
  return n;
}

/// Every DataItem names the .h5 beside the .xdmf and a dataset of the stated shape.
void expect_items_match_h5(const fs::path& xdmf, std::size_t expected_items) {
  const std::string text = read_text(xdmf);
  const std::vector<XdmfItem> items = data_items(text);
  EXPECT_EQ(items.size(), expected_items);
  EXPECT_EQ(items.size(), count(text, "<DataItem"));  // the regex saw them all
  Hdf5Reader h5(xdmf.parent_path() / (xdmf.stem().string() + ".h5"));
  for (const auto& it : items) {
    EXPECT_EQ(it.file, xdmf.stem().string() + ".h5");
    ASSERT_TRUE(h5.is_dataset(it.dataset)) << it.dataset;
    EXPECT_EQ(h5.shape(it.dataset), it.dims) << it.dataset;
  }
}

std::string check_with_python(const fs::path& xdmf) {
  std::string out;
  const int rc = std::system((std::string(system_python) + " '" AQUEOUS_IO_TEST_SOURCE_DIR "/xdmf_check.py' '" +
                              xdmf.string() + "' > '" + xdmf.string() + ".check' 2>&1")
                                 .c_str());
  out = read_text(xdmf.string() + ".check");
  EXPECT_EQ(rc, 0) << out;
  return out;
}

}  // namespace

TEST(FieldOutput, TimeSeriesWithP2) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  const P2Geometry p2 = p2_of(mesh);
  ASSERT_EQ(p2.nodes.size(), 8u + 19u);  // 12 cube edges + 6 face diagonals + 1 body diagonal

  FieldFile file;
  file.p2 = &p2;
  file.times_s = {0.5, 1.0, 2.5};
  file.fields.push_back({{"T", "K", FieldLocation::vertices, 1}, scalar_of(mesh.vertices, 300.0, 1.0), {}});
  file.fields.push_back({{"u", "m/s", FieldLocation::p2_nodes, 3}, vector_of(p2.nodes), {}});
  file.fields.push_back({{"indicator", "1", FieldLocation::cells, 1}, {0, 0, 0, 1, 1, 1}, {}});
  Field c{{"c", "kg/m^3", FieldLocation::vertices, 1}, {}, {}};
  Field c2{{"c_p2", "kg/m^3", FieldLocation::p2_nodes, 1}, {}, {}};
  for (int k = 0; k < 3; ++k) {
    c.steps.push_back(scalar_of(mesh.vertices, k, 1.0));
    c2.steps.push_back(scalar_of(p2.nodes, 10.0 * k, 1.0));
  }
  file.fields.push_back(c);
  file.fields.push_back(c2);
  write_field_file(dir / "series", mesh, file);

  EXPECT_EQ(listing(dir).size(), std::string("series.h5 series.xdmf ").size()) << listing(dir);
  const std::string xdmf = read_text(dir / "series.xdmf");
  EXPECT_NE(xdmf.find(R"(<Xdmf xmlns:xi="http://www.w3.org/2001/XInclude" Version="3.0">)"), std::string::npos);
  EXPECT_EQ(count(xdmf, R"(CollectionType="Temporal")"), 2u);  // P1 and P2 grids
  EXPECT_EQ(count(xdmf, "<Time Value="), 6u);
  EXPECT_EQ(count(xdmf, R"(<Time Value="2.5"/>)"), 2u);
  EXPECT_EQ(count(xdmf, R"(TopologyType="Tetrahedron_10")"), 3u);
  // per step: P1 topo, geom, region, T, indicator, c (6); P2 topo, geom, region, u, indicator, c_p2 (6)
  expect_items_match_h5(dir / "series.xdmf", 3 * 12);

  Hdf5Reader h5(dir / "series.h5");
  EXPECT_EQ(h5.attribute_string("/", "format"), "aqueous-fields");
  EXPECT_EQ(h5.read_double("/times").data, file.times_s);
  EXPECT_EQ(h5.attribute_string("/times", "unit"), "s");
  const Array<double> xyz = h5.read_double("/mesh/vertices");
  EXPECT_EQ(xyz.shape, (Shape{8, 3}));
  EXPECT_EQ(xyz(7, 2), side_m);
  EXPECT_EQ(h5.attribute_string("/mesh/vertices", "unit"), "m");
  const Array<std::int32_t> cells = h5.read_int32("/mesh/cells");
  EXPECT_EQ(cells.shape, (Shape{6, 4}));
  for (int c_id = 0; c_id < 6; ++c_id)
    for (int i = 0; i < 4; ++i) EXPECT_EQ(cells(c_id, i), mesh.cells[c_id][i]);
  EXPECT_EQ(h5.read_int32("/mesh/cell_region").data, mesh.cell_region);
  EXPECT_EQ(h5.attribute_int64("/mesh/cell_region", "implant"), 2);
  EXPECT_EQ(h5.attribute_int64("/mesh/face_tag", "cornea"), 5);
  EXPECT_EQ(h5.read_int32("/mesh/p2/cells").shape, (Shape{6, 10}));
  EXPECT_EQ(h5.read_double("/mesh/p2/nodes").shape, (Shape{27, 3}));

  EXPECT_EQ(h5.list("/fields/c"), (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(h5.attribute_int64("/fields/c", "n_steps"), 3);
  EXPECT_EQ(h5.attribute_string("/fields/c", "unit"), "kg/m^3");
  EXPECT_EQ(h5.attribute_string("/fields/c", "location"), "vertices");
  EXPECT_EQ(h5.attribute_string("/fields/u", "location"), "p2_nodes");
  EXPECT_EQ(h5.attribute_int64("/fields/u", "n_components"), 3);
  EXPECT_EQ(h5.read_double("/fields/c/2").data, c.steps[2]);
  EXPECT_EQ(h5.read_double("/fields/u").shape, (Shape{27, 3}));
  EXPECT_EQ(h5.read_double("/fields/u").data, vector_of(p2.nodes));
  EXPECT_EQ(h5.read_double("/fields/indicator").data, (std::vector<double>{0, 0, 0, 1, 1, 1}));

  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const std::string out = check_with_python(dir / "series.xdmf");
  EXPECT_NE(out.find("items=36 grids=6 temporal=[[0.5, 1.0, 2.5], [0.5, 1.0, 2.5]]"), std::string::npos) << out;

  // h5py reads the arrays back: c at step k is k + x/side; P2 node 4 of each cell is the (0,1) midpoint.
  std::string values;
  const int rc = run_python(dir, "values.py", R"(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    x = f["mesh/vertices"][...]
    for k in range(3):
        c = f["fields/c/%d" % k][...]
        assert np.array_equal(c, k + x[:, 0] / 2e-3), (k, c)
    nodes, cells = f["mesh/p2/nodes"][...], f["mesh/p2/cells"][...]
    edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
    for cell in cells:
        for e, (a, b) in enumerate(edges):
            assert np.allclose(nodes[cell[4 + e]], 0.5 * (nodes[cell[a]] + nodes[cell[b]]), rtol=0, atol=1e-15)
    assert f["fields/c"].attrs["unit"].decode() == "kg/m^3"
    assert list(f["times"][...]) == [0.5, 1.0, 2.5]
    assert f["fields/u"].shape == (27, 3)
print("values ok")
)",
                            "'" + (dir / "series.h5").string() + "'", values);
  EXPECT_EQ(rc, 0) << values;
}

TEST(FieldOutput, StaticP1File) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  FieldFile file;
  file.fields.push_back({{"T", "K", FieldLocation::vertices, 1}, scalar_of(mesh.vertices, 300.0, 2.0), {}});
  file.fields.push_back({{"grad_T", "K/m", FieldLocation::vertices, 3}, vector_of(mesh.vertices), {}});
  write_field_file(dir / "static.xdmf", mesh, file);  // extension dropped: static.h5 + static.xdmf

  const std::string xdmf = read_text(dir / "static.xdmf");
  EXPECT_EQ(count(xdmf, "Temporal"), 0u);
  EXPECT_EQ(count(xdmf, "<Time"), 0u);
  EXPECT_EQ(count(xdmf, R"(GridType="Uniform")"), 1u);
  EXPECT_NE(xdmf.find(R"(<Attribute Name="grad_T" AttributeType="Vector" Center="Node">)"), std::string::npos);
  expect_items_match_h5(dir / "static.xdmf", 5);  // topo, geom, region, T, grad_T
  Hdf5Reader h5(dir / "static.h5");
  EXPECT_FALSE(h5.exists("/times"));
  EXPECT_FALSE(h5.exists("/mesh/p2"));
  EXPECT_EQ(h5.read_double("/fields/T").data[7], 302.0);

  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const std::string out = check_with_python(dir / "static.xdmf");
  EXPECT_NE(out.find("items=5 grids=1 temporal=[]"), std::string::npos) << out;
}

TEST(FieldOutput, IncrementalWriterOverManySteps) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  const P2Geometry p2 = p2_of(mesh);
  const int n_steps = 200;
  {
    FieldWriter out(dir / "transport", mesh, &p2);
    EXPECT_EQ(out.n_points(FieldLocation::p2_nodes), 27u);
    out.add_field({"u", "m/s", FieldLocation::p2_nodes, 3}, vector_of(p2.nodes));
    out.add_series({"c", "kg/m^3", FieldLocation::p2_nodes, 1});
    for (int k = 0; k < n_steps; ++k) {
      out.append_step(0.1 * k, "c", scalar_of(p2.nodes, k, 0.5));
      if (k % 50 == 0) out.flush();
    }
    EXPECT_FALSE(fs::exists(dir / "transport.h5"));  // nothing published before commit
    EXPECT_FALSE(fs::exists(dir / "transport.xdmf"));
    out.commit();
    EXPECT_THROW(out.append_step(100.0, "c", scalar_of(p2.nodes, 0, 0)), std::logic_error);
  }
  EXPECT_EQ(listing(dir).size(), std::string("transport.h5 transport.xdmf ").size()) << listing(dir);
  const std::string xdmf = read_text(dir / "transport.xdmf");
  EXPECT_EQ(count(xdmf, "<Time Value="), 2u * n_steps);
  EXPECT_EQ(count(xdmf, R"(<Time Value="19.900000000000002"/>)"), 2u);  // 0.1 * 199, exactly
  Hdf5Reader h5(dir / "transport.h5");
  EXPECT_EQ(h5.attribute_int64("/fields/c", "n_steps"), n_steps);
  EXPECT_EQ(h5.read_double("/times").data.size(), static_cast<std::size_t>(n_steps));
  EXPECT_EQ(h5.read_double("/fields/c/199").data, scalar_of(p2.nodes, 199, 0.5));
  // P1 grid: topo, geom, region (3 per step); P2 grid: topo, geom, region, u, c (5 per step)
  expect_items_match_h5(dir / "transport.xdmf", 8u * n_steps);
}

TEST(FieldOutput, AbandonedWriterPublishesNothing) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  write_text(dir / "run.xdmf", "previous");
  {
    FieldWriter out(dir / "run", mesh);
    out.add_series({"c", "kg/m^3", FieldLocation::vertices, 1});
    out.append_step(0.0, "c", scalar_of(mesh.vertices, 0, 1));
    out.flush();
  }  // e.g. the solver threw
  EXPECT_EQ(listing(dir), "run.xdmf ");
  EXPECT_EQ(read_text(dir / "run.xdmf"), "previous");
}

TEST(FieldOutput, WriterChecksItsInputs) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  FieldWriter out(dir / "bad", mesh);
  const std::vector<double> ok = scalar_of(mesh.vertices, 0, 1);
  EXPECT_THROW(out.add_field({"T", "K", FieldLocation::vertices, 1}, std::vector<double>(7)), std::invalid_argument);
  EXPECT_THROW(out.add_field({"T", "K", FieldLocation::vertices, 3}, ok), std::invalid_argument);
  EXPECT_THROW(out.add_field({"T", "K", FieldLocation::p2_nodes, 1}, ok), std::invalid_argument);  // no P2
  EXPECT_THROW(out.add_field({"bad/name", "K", FieldLocation::vertices, 1}, ok), std::invalid_argument);
  EXPECT_THROW(out.add_field({"T", "K", FieldLocation::vertices, 2}, ok), std::invalid_argument);
  out.add_field({"T", "K", FieldLocation::vertices, 1}, ok);
  EXPECT_THROW(out.add_field({"T", "K", FieldLocation::vertices, 1}, ok), std::invalid_argument);  // duplicate
  out.add_series({"c", "1", FieldLocation::vertices, 1});
  out.add_series({"d", "1", FieldLocation::cells, 1});
  EXPECT_THROW(out.write_step("c", ok), std::logic_error);  // before begin_step
  out.begin_step(1.0);
  out.write_step("c", ok);
  EXPECT_THROW(out.write_step("c", ok), std::logic_error);  // twice
  EXPECT_THROW(out.write_step("e", ok), std::invalid_argument);
  EXPECT_THROW(out.begin_step(2.0), std::logic_error);      // "d" missing at step 0
  out.write_step("d", std::vector<double>(6, 1.0));
  EXPECT_THROW(out.begin_step(1.0), std::invalid_argument);  // not after 1.0
  EXPECT_THROW(out.begin_step(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(out.add_series({"late", "1", FieldLocation::vertices, 1}), std::logic_error);
  out.begin_step(2.0);
  out.write_step("c", ok);
  EXPECT_THROW(out.commit(), std::logic_error);  // "d" missing at step 1

  Mesh broken = cube_mesh();
  broken.cells[2][1] = 8;
  EXPECT_THROW(FieldWriter(dir / "broken", broken), std::invalid_argument);
  P2Geometry p2 = p2_of(mesh);
  p2.cells.pop_back();
  EXPECT_THROW(FieldWriter(dir / "broken_p2", mesh, &p2), std::invalid_argument);
}

TEST(FieldOutput, SeriesWithoutTimesIsRejected) {
  const fs::path dir = fresh_dir();
  const Mesh mesh = cube_mesh();
  FieldFile file;
  file.times_s = {0.0, 1.0};
  file.fields.push_back({{"c", "1", FieldLocation::vertices, 1}, {}, {scalar_of(mesh.vertices, 0, 1)}});
  EXPECT_THROW(write_field_file(dir / "x", mesh, file), std::invalid_argument);
  EXPECT_EQ(listing(dir), "");
}

TEST(FieldOutput, UnwritableFolderNamesIt) {
  const fs::path base = fresh_dir();
  write_text(base / "plain_file", "x");
  const fs::path out_dir = base / "plain_file" / "results";
  try {
    ensure_output_dir(out_dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write to output folder '" + out_dir.string() + "'"),
              std::string::npos)
        << e.what();
  }
  try {
    FieldWriter w(out_dir / "fields", cube_mesh());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(out_dir.string()), std::string::npos) << e.what();
  }
}

TEST(PlaneOutput, SamplesRoundTripWithNaN) {
  const fs::path p = fresh_dir() / "planes.h5";
  PlaneGrid grid;
  grid.name = "mid_sagittal";
  grid.origin = {-1e-3, 0.0, 2e-3};
  grid.axis_u = Eigen::Vector3d::UnitY();
  grid.axis_v = Eigen::Vector3d::UnitZ();
  grid.spacing_u_m = 1e-4;
  grid.spacing_v_m = 2e-4;
  grid.n_u = 5;
  grid.n_v = 3;
  EXPECT_NEAR((grid.point(4, 2) - Eigen::Vector3d(-1e-3, 4e-4, 2.4e-3)).norm(), 0.0, 1e-18);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> c(15), speed(15);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i) {
      c[j * 5 + i] = (i == 0 && j == 0) ? nan : 10.0 * j + i;
      speed[j * 5 + i] = 1e-6 * i;
    }
  {
    Hdf5Writer w(p);
    write_plane_field(w, grid, "c", "kg/m^3", c);
    write_plane_field(w, grid, "speed", "m/s", speed);
    EXPECT_THROW(write_plane_field(w, grid, "short", "1", std::vector<double>(14)), std::invalid_argument);
    w.commit();
  }
  Hdf5Reader r(p);
  const Array<double> a = r.read_double("/planes/mid_sagittal/c");
  EXPECT_EQ(a.shape, (Shape{3, 5}));
  EXPECT_TRUE(std::isnan(a(0, 0)));
  EXPECT_EQ(a(2, 4), 24.0);  // row j = 2, column i = 4
  EXPECT_EQ(a(1, 0), 10.0);
  EXPECT_EQ(r.attribute_string("/planes/mid_sagittal/c", "unit"), "kg/m^3");
  EXPECT_EQ(r.attribute_doubles("/planes/mid_sagittal", "origin"), (std::vector<double>{-1e-3, 0.0, 2e-3}));
  EXPECT_EQ(r.attribute_doubles("/planes/mid_sagittal", "axis_v"), (std::vector<double>{0, 0, 1}));
  EXPECT_EQ(r.attribute_doubles("/planes/mid_sagittal", "spacing"), (std::vector<double>{1e-4, 2e-4}));
  EXPECT_EQ(r.attribute_int64("/planes/mid_sagittal", "n_u"), 5);
  EXPECT_EQ(r.attribute_int64("/planes/mid_sagittal", "n_v"), 3);
  EXPECT_EQ(r.list("/planes/mid_sagittal"), (std::vector<std::string>{"c", "speed"}));

  if (!have_python_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  std::string out;
  const int rc = run_python(p.parent_path(), "plane.py", R"(
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    g = f["planes/mid_sagittal"]
    z = g["c"][...]
    assert z.shape == (g.attrs["n_v"], g.attrs["n_u"]) == (3, 5)
    assert np.isnan(z[0, 0]) and np.isnan(z).sum() == 1
    du, dv = g.attrs["spacing"]
    u = g.attrs["origin"] + np.arange(5)[None, :, None] * du * g.attrs["axis_u"]
    assert abs(u[0, 4, 1] - 4e-4) < 1e-18
    assert z[2, 4] == 24.0
print("plane ok")
)",
                            "'" + p.string() + "'", out);
  EXPECT_EQ(rc, 0) << out;
}
