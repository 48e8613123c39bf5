// Gmsh/OpenCASCADE model and mesh of the anterior segment (see anterior_segment.hpp).
//
// The CAD model is built in millimetres (OpenCASCADE tolerances are absolute and
// suit mm-sized parts); the Mesh and the MSH file are in metres
// (Mesh.ScalingFactor = 1e-3 on output).
#include "aqueous/mesh/anterior_segment.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/mesh/boundary_tags.hpp"
#include "aqueous/mesh/gmsh_session.hpp"

#include <gmsh.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

namespace aqueous::mesh {
namespace {

namespace occ = gmsh::model::occ;
constexpr double mm_per_m = 1e3;
constexpr double pi = std::numbers::pi;

// Physical group tags: volumes 1.., surfaces 11.. (distinct, to avoid mix-ups).
enum VolumeTag : int { tag_ac = 1, tag_pc = 2, tag_tm = 3, tag_implant = 4 };
enum SurfaceTag : int {
  tag_cornea = 11,
  tag_iris = 12,
  tag_lens = 13,
  tag_inlet = 14,
  tag_outlet = 15,
  tag_implant_surface = 16,
  tag_pupil_interface = 17,
  tag_tm_interface = 18,
};

/// Revolved fluid volumes (and the implant), Gmsh volume tags after fragment.
struct Volumes {
  std::vector<int> ac, pc, tm, implant;
};

/// Meridional profile in the x-z half-plane (x = r >= 0), in mm, revolved 2 pi
/// about z. Returns the three revolved volumes (AC, PC, TM).
std::array<int, 3> revolve_profile(const AnteriorSegmentGeometry& g) {
  const auto& p = g.params;
  const double s = mm_per_m;
  const double H = p.chamber_height_m * s, t = p.iris_thickness_m * s, rp = p.pupil_radius_m * s;
  const double r0 = g.iris_root_radius_m * s, a = g.tm_inner_radius_m * s, Rcb = g.ciliary_radius_m * s;
  const double z_apex = g.lens_apex_z_m * s, z_lens_p = g.lens_z(p.pupil_radius_m) * s;
  const double z_lens_cb = g.lens_z(g.ciliary_radius_m) * s, z_cor_a = g.cornea_z(g.tm_inner_radius_m) * s;

  auto pt = [](double r, double z) { return occ::addPoint(r, 0.0, z); };
  const int c_cornea = pt(0.0, g.cornea_centre_z_m * s), c_lens = pt(0.0, g.lens_centre_z_m * s);
  const int axis_lens = pt(0.0, z_apex), axis_cornea = pt(0.0, H);
  const int lens_p = pt(rp, z_lens_p), back_p = pt(rp, -t), front_p = pt(rp, 0.0);
  const int tm_bottom = pt(a, 0.0), tm_top = pt(a, z_cor_a), root = pt(r0, 0.0);
  const int cb_lens = pt(Rcb, z_lens_cb), cb_iris = pt(Rcb, -t);

  const int lens_ac = occ::addCircleArc(axis_lens, c_lens, lens_p);
  const int pupil_if = occ::addLine(lens_p, back_p);
  const int margin = occ::addLine(back_p, front_p);
  const int iris_front = occ::addLine(front_p, tm_bottom);
  const int tm_if = occ::addLine(tm_bottom, tm_top);
  const int cornea = occ::addCircleArc(tm_top, c_cornea, axis_cornea);
  const int axis = occ::addLine(axis_cornea, axis_lens);
  const int lens_pc = occ::addCircleArc(lens_p, c_lens, cb_lens);
  const int inlet = occ::addLine(cb_lens, cb_iris);
  const int iris_back = occ::addLine(cb_iris, back_p);
  const int tm_floor = occ::addLine(tm_bottom, root);
  const int outlet = occ::addCircleArc(root, c_cornea, tm_top);

  const int ac = occ::addPlaneSurface({occ::addCurveLoop({lens_ac, pupil_if, margin, iris_front, tm_if, cornea, axis})});
  const int pc = occ::addPlaneSurface({occ::addCurveLoop({lens_pc, inlet, iris_back, pupil_if})});
  const int tm = occ::addPlaneSurface({occ::addCurveLoop({tm_floor, outlet, tm_if})});

  std::array<int, 3> volumes{};
  const std::array<int, 3> faces{ac, pc, tm};
  for (int i = 0; i < 3; ++i) {
    gmsh::vectorpair out;
    occ::revolve({{2, faces[i]}}, 0, 0, 0, 0, 0, 1, 2 * pi, out);
    for (const auto& [dim, tag] : out)
      if (dim == 3) volumes[i] = tag;
  }
  occ::remove({{2, ac}, {2, pc}, {2, tm}}, /*recursive=*/true);
  occ::remove({{0, c_cornea}, {0, c_lens}});
  return volumes;
}

/// Straight implant rod in mm (centre, axis, length and radius from the geometry).
int add_implant(const AnteriorSegmentGeometry& g) {
  const auto& p = g.params;
  const Eigen::Vector3d e = g.implant_axis * p.implant_length_m * mm_per_m;
  const Eigen::Vector3d base = g.implant_centre_m * mm_per_m - 0.5 * e;
  return occ::addCylinder(base.x(), base.y(), base.z(), e.x(), e.y(), e.z(), p.implant_diameter_m / 2 * mm_per_m);
}

/// Fragments all volumes into a conforming set and maps each input to its pieces.
Volumes fragment_volumes(const std::array<int, 3>& fluid, int implant) {
  gmsh::vectorpair objects{{3, fluid[0]}, {3, fluid[1]}, {3, fluid[2]}}, tools, out;
  if (implant > 0) tools.push_back({3, implant});
  std::vector<gmsh::vectorpair> map;
  occ::fragment(objects, tools, out, map);
  occ::synchronize();
  auto tags = [&](std::size_t i) {
    std::vector<int> v;
    for (const auto& [dim, tag] : map.at(i))
      if (dim == 3) v.push_back(tag);
    return v;
  };
  Volumes vol;
  vol.tm = tags(2);
  vol.pc = tags(1);
  if (implant > 0) vol.implant = tags(3);
  for (int v : tags(0))
    if (std::find(vol.implant.begin(), vol.implant.end(), v) == vol.implant.end()) vol.ac.push_back(v);
  return vol;
}

/// Points on a surface at a few parameter values (inside the face for revolved
/// faces, on the supporting plane for planar ones).
std::vector<Eigen::Vector3d> sample_points(int surface) {
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(2, surface, lo, hi);
  std::vector<double> uv;
  for (double fu : {0.3, 0.5, 0.7})
    for (double fv : {0.35, 0.5, 0.65}) {
      uv.push_back(lo[0] + fu * (hi[0] - lo[0]));
      uv.push_back(lo[1] + fv * (hi[1] - lo[1]));
    }
  std::vector<double> xyz;
  gmsh::model::getValue(2, surface, uv, xyz);
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) pts.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  return pts;
}

/// Classifies every surface of the fragmented model into the surface groups.
std::map<int, std::vector<int>> classify_surfaces(const AnteriorSegmentGeometry& g, const Volumes& vol) {
  std::map<int, std::set<int>> owners;  // surface -> volume-group tags it bounds
  auto collect = [&](const std::vector<int>& volumes, int group) {
    for (int v : volumes) {
      gmsh::vectorpair bnd;
      gmsh::model::getBoundary({{3, v}}, bnd, /*combined=*/false, /*oriented=*/false);
      for (const auto& [dim, s] : bnd)
        if (dim == 2) owners[s].insert(group);
    }
  };
  collect(vol.ac, tag_ac);
  collect(vol.pc, tag_pc);
  collect(vol.tm, tag_tm);
  collect(vol.implant, tag_implant);

  const auto& p = g.params;
  const double s = mm_per_m, tol = 1e-6;  // mm
  auto on_all = [](const std::vector<Eigen::Vector3d>& pts, auto&& pred) {
    return std::all_of(pts.begin(), pts.end(), pred);
  };
  auto r_of = [](const Eigen::Vector3d& x) { return std::hypot(x.x(), x.y()); };
  auto on_sphere = [&](double centre_z, double R) {
    return [=](const Eigen::Vector3d& x) { return std::abs(std::hypot(r_of(x), x.z() - centre_z) - R) < tol; };
  };
  auto on_plane = [&](double z0) { return [=](const Eigen::Vector3d& x) { return std::abs(x.z() - z0) < tol; }; };
  auto on_cylinder = [&](double R) { return [=](const Eigen::Vector3d& x) { return std::abs(r_of(x) - R) < tol; }; };

  std::map<int, std::vector<int>> group_surfaces;
  for (const auto& [surface, who] : owners) {
    int tag = 0;
    const std::set<int> ac_pc{tag_ac, tag_pc}, ac_tm{tag_ac, tag_tm}, ac_imp{tag_ac, tag_implant};
    if (who == ac_pc) {
      tag = tag_pupil_interface;
    } else if (who == ac_tm) {
      tag = tag_tm_interface;
    } else if (who == ac_imp || who == std::set<int>{tag_implant}) {
      tag = tag_implant_surface;
    } else if (who.size() == 1) {
      const int owner = *who.begin();
      const auto pts = sample_points(surface);
      if (on_all(pts, on_sphere(g.cornea_centre_z_m * s, p.cornea_radius_m * s)))
        tag = owner == tag_tm ? tag_outlet : tag_cornea;
      else if (on_all(pts, on_sphere(g.lens_centre_z_m * s, p.lens_radius_m * s)))
        tag = tag_lens;
      else if (on_all(pts, on_plane(0.0)) || on_all(pts, on_plane(-p.iris_thickness_m * s)) ||
               on_all(pts, on_cylinder(p.pupil_radius_m * s)))
        tag = tag_iris;
      else if (on_all(pts, on_cylinder(g.ciliary_radius_m * s)))
        tag = tag_inlet;
    }
    if (tag == 0) {
      std::ostringstream msg;
      msg << "anterior-segment model: surface " << surface << " (bounding";
      for (int o : who) msg << ' ' << o;
      msg << ") matches no surface group";
      throw SolverError(msg.str());
    }
    group_surfaces[tag].push_back(surface);
  }
  return group_surfaces;
}

void add_physical_groups(const Volumes& vol, const std::map<int, std::vector<int>>& surfaces) {
  auto add = [](int dim, const std::vector<int>& tags, int tag, std::string_view name) {
    if (tags.empty()) return;
    gmsh::model::addPhysicalGroup(dim, tags, tag);
    gmsh::model::setPhysicalName(dim, tag, std::string(name));
  };
  add(3, vol.ac, tag_ac, groups::anterior_chamber);
  add(3, vol.pc, tag_pc, groups::posterior_chamber);
  add(3, vol.tm, tag_tm, groups::trabecular_meshwork);
  add(3, vol.implant, tag_implant, groups::implant);
  const std::map<int, std::string_view> names{
      {tag_cornea, groups::cornea},
      {tag_iris, groups::iris},
      {tag_lens, groups::lens},
      {tag_inlet, groups::ciliary_inlet},
      {tag_outlet, groups::tm_outlet},
      {tag_implant_surface, groups::implant_surface},
      {tag_pupil_interface, groups::pupil_interface},
      {tag_tm_interface, groups::tm_interface},
  };
  for (const auto& [tag, name] : names)
    if (auto it = surfaces.find(tag); it != surfaces.end()) add(2, it->second, tag, name);
}

void set_mesh_options(const MeshSizing& sizing) {
  namespace opt = gmsh::option;
  opt::setNumber("Mesh.MeshSizeFromPoints", 0);
  opt::setNumber("Mesh.MeshSizeFromCurvature", 0);
  opt::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  opt::setNumber("Mesh.MeshSizeMax", sizing.h_bulk_m * mm_per_m);
  opt::setNumber("Mesh.MeshSizeMin", 0.25 * std::min({sizing.h_min_m, sizing.h_pupil_m, sizing.h_implant_m}) * mm_per_m);
  opt::setNumber("Mesh.Algorithm", 6);     // Frontal-Delaunay surfaces
  // Gmsh 3-D algorithms: 1 = Delaunay (deterministic), 10 = HXT (faster, but its
  // refinement is not reproducible run to run, and with several threads Gmsh
  // 4.8.4 occasionally inserts a point twice, which the boundary check reports).
  opt::setNumber("Mesh.Algorithm3D", sizing.mesher == Mesher3D::hxt ? 10 : 1);
  opt::setNumber("Mesh.Optimize", sizing.optimize ? 1 : 0);
  opt::setNumber("Mesh.ElementOrder", 1);
  opt::setNumber("Mesh.LcIntegrationPrecision", 1e-4);
  opt::setNumber("General.NumThreads", std::max(1, sizing.n_threads));
}

void write_msh(const std::string& path) {
  // Gmsh picks the format from the extension, hence ".tmp.msh" rather than ".tmp".
  const std::string tmp = path + ".tmp.msh";
  try {
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::option::setNumber("Mesh.SaveAll", 0);
    gmsh::option::setNumber("Mesh.ScalingFactor", 1.0 / mm_per_m);  // file in metres
    detail::gmsh_call<std::runtime_error>("cannot write mesh file '" + tmp + "'", [&] { gmsh::write(tmp); });
    if (!std::filesystem::is_regular_file(tmp)) throw std::runtime_error("cannot write mesh file '" + tmp + "'");
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace

Mesh build_anterior_segment(const AnteriorSegmentParams& params, const MeshSizing& sizing,
                            const std::string& msh_path, const LogFn& log) {
  const AnteriorSegmentGeometry g = derive_geometry(params);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto say = [&](const std::string& m) {
    if (!log) return;
    std::ostringstream s;
    s.precision(3);
    s << "anterior segment: " << m << " (" << std::chrono::duration<double>(clock::now() - t0).count() << " s)";
    log(s.str());
  };

  detail::GmshSession session(log);
  detail::gmsh_call<SolverError>("building the anterior-segment CAD model failed", [&] {
    gmsh::model::add("anterior_segment");
    const auto fluid = revolve_profile(g);
    int implant = -1;
    if (params.with_implant) {
      // Turn the revolution seam (at +x) to the side opposite the rod, whose
      // centre lies at azimuth pi - phi.
      const double phi = params.implant_angle_deg * pi / 180.0;
      occ::rotate({{3, fluid[0]}, {3, fluid[1]}, {3, fluid[2]}}, 0, 0, 0, 0, 0, 1, -phi);
      implant = add_implant(g);
    }
    const Volumes vol = fragment_volumes(fluid, implant);
    if (vol.ac.empty() || vol.pc.size() != 1 || vol.tm.size() != 1 ||
        (params.with_implant && vol.implant.size() != 1))
      throw SolverError("anterior-segment model: fragmenting gave an unexpected set of volumes");
    add_physical_groups(vol, classify_surfaces(g, vol));
  });
  session.flush_log();
  say("CAD model built, meshing with preset '" + sizing.name + "'");

  Mesh mesh;
  detail::gmsh_call<SolverError>("meshing the anterior segment failed", [&] {
    set_mesh_options(sizing);
    // Only reads g and sizing, so it is safe if the 3-D mesher runs threads.
    gmsh::model::mesh::setSizeCallback([&g, &sizing](int, int, double x, double y, double z) {
      return mesh_size_m(g, sizing, Eigen::Vector3d(x, y, z) / mm_per_m) * mm_per_m;
    });
    gmsh::model::mesh::generate(3);
    gmsh::model::mesh::removeSizeCallback();
    mesh = detail::mesh_from_current_model(1.0 / mm_per_m, "anterior-segment mesh");
  });
  session.flush_log();

  const BoundaryTagReport report = check_boundary_tags(mesh, groups::walls);
  if (!report.ok()) {
    std::ostringstream where;
    if (report.n_untagged > 0) {
      const auto& f = report.first_untagged;
      const Eigen::Vector3d c = (mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3 * mm_per_m;
      where << "; e.g. at r = " << std::hypot(c.x(), c.y()) << " mm, z = " << c.z() << " mm";
    }
    throw SolverError("anterior-segment mesh: outer boundary not covered exactly once by the wall groups (" +
                      std::to_string(report.n_untagged) + " untagged, " + std::to_string(report.n_multiply_tagged) +
                      " multiply tagged, " + std::to_string(report.n_tagged_interior) + " interior wall triangles" +
                      where.str() + ")");
  }
  say(std::to_string(mesh.n_cells()) + " tetrahedra, " + std::to_string(mesh.n_vertices()) + " vertices");

  if (!msh_path.empty()) {
    write_msh(msh_path);
    session.flush_log();
    say("wrote " + msh_path);
  }
  return mesh;
}

}  // namespace aqueous::mesh
