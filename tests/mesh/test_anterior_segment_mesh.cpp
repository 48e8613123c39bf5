// Gmsh mesh of the anterior segment: volumes and areas against the exact values,
// boundary tagging, quality, MSH round trip, implant placement.
#include "aqueous/mesh/anterior_segment.hpp"
#include "aqueous/mesh/boundary_tags.hpp"
#include "aqueous/mesh/mesh_summary.hpp"
#include "aqueous/mesh/quality.hpp"

#include "aqueous/common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <unistd.h>

namespace aqueous::mesh {
namespace {

std::string output_path(const std::string& name) {
  std::filesystem::create_directories(AQUEOUS_TEST_OUTPUT_DIR);
  return std::string(AQUEOUS_TEST_OUTPUT_DIR) + "/" + name;
}

/// Built once per test program: the tiny mesh, and the tiny mesh with the implant.
struct Built {
  AnteriorSegmentGeometry geometry;
  Mesh mesh;
};
const Built& tiny() {
  static const Built b{derive_geometry({}), build_anterior_segment({}, mesh_preset("tiny"))};
  return b;
}
AnteriorSegmentParams implant_params() {
  AnteriorSegmentParams p;
  p.with_implant = true;
  p.implant_angle_deg = 30.0;
  return p;
}
const Built& tiny_implant() {
  static const Built b{derive_geometry(implant_params()), build_anterior_segment(implant_params(), mesh_preset("tiny"))};
  return b;
}

double volume(const Mesh& m, std::string_view g) { return region_volume(m, m.region_tag(g)); }
double area(const Mesh& m, std::string_view g) { return boundary_area(m, m.boundary_tag(g)); }

TEST(AnteriorSegmentMesh, TinyIsSmallAndHasAllGroups) {
  const Mesh& m = tiny().mesh;
  EXPECT_GT(m.n_cells(), 1000);
  EXPECT_LT(m.n_cells(), 10000);
  for (auto g : {groups::anterior_chamber, groups::posterior_chamber, groups::trabecular_meshwork})
    EXPECT_TRUE(m.has_region(g)) << g;
  EXPECT_FALSE(m.has_region(groups::implant));
  for (auto g : {groups::cornea, groups::iris, groups::lens, groups::ciliary_inlet, groups::tm_outlet,
                 groups::pupil_interface, groups::tm_interface})
    EXPECT_TRUE(m.has_boundary(g)) << g;
  EXPECT_FALSE(m.has_boundary(groups::implant_surface));
  EXPECT_EQ(m.cell_region.size(), m.cells.size());
  EXPECT_EQ(m.face_tag.size(), m.faces.size());
}

TEST(AnteriorSegmentMesh, TinyVolumesWithinFivePercent) {
  const auto& [g, m] = tiny();
  EXPECT_NEAR(volume(m, groups::anterior_chamber) / g.volume_ac_m3, 1.0, 0.05);
  EXPECT_NEAR(volume(m, groups::posterior_chamber) / g.volume_pc_m3, 1.0, 0.05);
  EXPECT_NEAR(volume(m, groups::trabecular_meshwork) / g.volume_tm_m3, 1.0, 0.05);
}

TEST(AnteriorSegmentMesh, TinyAreasWithinFivePercent) {
  const auto& [g, m] = tiny();
  EXPECT_NEAR(area(m, groups::ciliary_inlet) / g.area_ciliary_inlet_m2, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::tm_outlet) / g.area_tm_outlet_m2, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::cornea) / g.area_cornea_m2, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::lens) / g.area_lens_m2, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::iris) / g.area_iris_m2, 1.0, 0.05);
}

TEST(AnteriorSegmentMesh, InternalInterfacesHaveTheirAreas) {
  const auto& [g, m] = tiny();
  EXPECT_NEAR(area(m, groups::pupil_interface) / g.area_pupil_interface_m2, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::tm_interface) / g.area_tm_interface_m2, 1.0, 0.05);
  // Interface triangles are interior: none of them is on the outer boundary.
  const std::array<std::string_view, 2> interfaces = {groups::pupil_interface, groups::tm_interface};
  EXPECT_EQ(check_boundary_tags(m, interfaces).n_tagged_interior,
            [&] {
              int n = 0;
              for (int t : m.face_tag) n += t == m.boundary_tag(groups::pupil_interface) ||
                                            t == m.boundary_tag(groups::tm_interface);
              return n;
            }());
}

TEST(AnteriorSegmentMesh, EveryOuterFaceHasExactlyOneWallGroup) {
  const Mesh& m = tiny().mesh;
  const auto r = check_boundary_tags(m, groups::walls);
  EXPECT_GT(r.n_boundary_faces, 500);
  EXPECT_EQ(r.n_untagged, 0);
  EXPECT_EQ(r.n_multiply_tagged, 0);
  EXPECT_EQ(r.n_tagged_interior, 0);
}

TEST(AnteriorSegmentMesh, QualityHasNoInvertedCells) {
  const Mesh& m = tiny().mesh;
  const QualityReport q = check_quality(m);  // throws on inverted / degenerate cells
  EXPECT_EQ(q.n_inverted, 0);
  EXPECT_EQ(q.n_degenerate, 0);
  EXPECT_GT(q.min_dihedral_deg, 0.0);
  EXPECT_GT(q.mean_min_dihedral_deg, 30.0);
  EXPECT_GT(q.min_radius_ratio, 0.0);
  for (int c = 0; c < m.n_cells(); ++c) ASSERT_GT(m.cell_volume(c), 0.0) << "cell " << c;
}

TEST(AnteriorSegmentMesh, VerticesAreCompactAndInMetres) {
  const Mesh& m = tiny().mesh;
  std::vector<int> used(m.n_vertices(), 0);
  for (const auto& t : m.cells)
    for (int v : t) {
      ASSERT_GE(v, 0);
      ASSERT_LT(v, m.n_vertices());
      used[v] = 1;
    }
  EXPECT_EQ(std::count(used.begin(), used.end(), 1), m.n_vertices());
  double zmax = -1, rmax = 0;
  for (const auto& x : m.vertices) {
    zmax = std::max(zmax, x.z());
    rmax = std::max(rmax, std::hypot(x.x(), x.y()));
  }
  EXPECT_NEAR(zmax, 2.63e-3, 1e-9);               // corneal apex
  EXPECT_NEAR(rmax, tiny().geometry.iris_root_radius_m, 1e-9);
}

TEST(AnteriorSegmentMesh, MshRoundTrip) {
  // A file name of this process only: ctest may run the tests of this program in parallel.
  const std::string path = output_path("anterior_segment_tiny_" + std::to_string(::getpid()) + ".msh");
  const Mesh m = build_anterior_segment({}, mesh_preset("tiny"), path);
  EXPECT_EQ(m.n_cells(), tiny().mesh.n_cells());  // the Delaunay mesher is deterministic
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp.msh"));
  std::ifstream f(path);
  std::string line1, line2;
  std::getline(f, line1);
  std::getline(f, line2);
  EXPECT_EQ(line1, "$MeshFormat");
  EXPECT_EQ(line2.substr(0, 4), "4.1 ");
  const Mesh r = read_msh(path);
  EXPECT_EQ(r.n_cells(), m.n_cells());
  EXPECT_EQ(r.n_vertices(), m.n_vertices());
  EXPECT_EQ(r.n_faces(), m.n_faces());
  for (auto name : {groups::anterior_chamber, groups::posterior_chamber, groups::trabecular_meshwork})
    EXPECT_NEAR(volume(r, name) / volume(m, name), 1.0, 1e-9) << name;
  for (auto name : groups::walls) EXPECT_NEAR(area(r, name) / area(m, name), 1.0, 1e-9) << name;
  EXPECT_EQ(r.region_tag(groups::posterior_chamber), m.region_tag(groups::posterior_chamber));
  EXPECT_EQ(r.boundary_tag(groups::ciliary_inlet), m.boundary_tag(groups::ciliary_inlet));
  std::filesystem::remove(path);
}

TEST(AnteriorSegmentMesh, ReadMshErrorsNameThePath) {
  const std::string missing = output_path("does_not_exist.msh");
  try {
    read_msh(missing);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = output_path("not_a_mesh_" + std::to_string(::getpid()) + ".msh");
  std::ofstream(bad) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n";
  try {
    read_msh(bad);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::filesystem::remove(bad);
}

TEST(AnteriorSegmentMesh, UnwritablePathThrowsAndLeavesNoFile) {
  const std::string dir = output_path("no_such_dir_" + std::to_string(::getpid()));
  EXPECT_THROW(build_anterior_segment({}, mesh_preset("tiny"), dir + "/mesh.msh"), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/mesh.msh"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/mesh.msh.tmp.msh"));
}

TEST(AnteriorSegmentMesh, LogCallbackReceivesProgress) {
  std::vector<std::string> lines;
  build_anterior_segment({}, mesh_preset("tiny"), "", [&](const std::string& l) { lines.push_back(l); });
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().find("tetrahedra"), std::string::npos) << lines.back();
}

TEST(AnteriorSegmentMesh, SummaryJsonHasTheKeys) {
  const auto& [g, m] = tiny();
  const auto j = summary_json(summarize_mesh(m, "tiny"), g);
  for (const char* key : {"elements", "nodes", "volume_ac_m3", "volume_pc_m3", "area_inlet_m2", "area_outlet_m2",
                          "area_cornea_m2", "volume_ac_m3_exact", "volume_ac_m3_rel_diff", "volume_tm_m3",
                          "volume_implant_m3", "quality", "boundary"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["elements"].get<int>(), m.n_cells());
  EXPECT_NEAR(j["volume_pc_m3_rel_diff"].get<double>(), 0.0, 0.05);
  EXPECT_EQ(j["boundary"]["n_untagged"].get<int>(), 0);
  EXPECT_EQ(j["quality"]["n_inverted"].get<int>(), 0);
}

TEST(AnteriorSegmentMesh, CoarseVolumesWithinOnePercent) {
  const auto g = derive_geometry({});
  const Mesh m = build_anterior_segment({}, mesh_preset("coarse"));
  EXPECT_NEAR(volume(m, groups::anterior_chamber) / g.volume_ac_m3, 1.0, 0.01);
  EXPECT_NEAR(volume(m, groups::posterior_chamber) / g.volume_pc_m3, 1.0, 0.01);
  EXPECT_NEAR(volume(m, groups::trabecular_meshwork) / g.volume_tm_m3, 1.0, 0.01);
  EXPECT_NEAR(area(m, groups::ciliary_inlet) / g.area_ciliary_inlet_m2, 1.0, 0.01);
  EXPECT_TRUE(check_boundary_tags(m, groups::walls).ok());
}

TEST(AnteriorSegmentMeshImplant, VolumeAndSurfaceWithinFivePercent) {
  const auto& [g, m] = tiny_implant();
  ASSERT_TRUE(m.has_region(groups::implant));
  ASSERT_TRUE(m.has_boundary(groups::implant_surface));
  EXPECT_NEAR(volume(m, groups::implant) / g.volume_implant_m3, 1.0, 0.05);
  EXPECT_NEAR(area(m, groups::implant_surface) / g.area_implant_surface_m2, 1.0, 0.05);
  EXPECT_NEAR(volume(m, groups::anterior_chamber) / g.volume_ac_m3, 1.0, 0.05);
  EXPECT_TRUE(check_boundary_tags(m, groups::walls).ok());
  EXPECT_EQ(check_quality(m).n_inverted, 0);
}

TEST(AnteriorSegmentMeshImplant, CentreAtRequestedAngle) {
  const auto& [g, m] = tiny_implant();
  const int tag = m.region_tag(groups::implant);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double v = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    if (m.cell_region[c] != tag) continue;
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int k : m.cells[c]) mid += m.vertices[k] / 4;
    centroid += m.cell_volume(c) * mid;
    v += m.cell_volume(c);
  }
  centroid /= v;
  // Direction (-cos phi, sin phi) for phi = 30 deg.
  const double phi_deg = std::atan2(centroid.y(), -centroid.x()) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(phi_deg, 30.0, 0.5);
  EXPECT_NEAR((centroid - g.implant_centre_m).norm(), 0.0, 5e-6);
  EXPECT_NEAR(centroid.z(), implant_params().implant_clearance_m + implant_params().implant_diameter_m / 2, 5e-6);
}

}  // namespace
}  // namespace aqueous::mesh
