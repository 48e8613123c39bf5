// Timing run of the mesh presets (not a test): builds each named preset and
// prints counts, meshing time, quality, and volumes/areas against the exact values.
//   build-mesh/tests/mesh/mesh_timing [tiny coarse normal fine finer] [--implant] [--hxt] [--threads N]
//                                     [--json] [--verbose]
#include "aqueous/mesh/anterior_segment.hpp"
#include "aqueous/mesh/mesh_summary.hpp"

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace aqueous::mesh;
  std::vector<std::string> names;
  AnteriorSegmentParams params;
  bool verbose = false, hxt = false, json = false;
  int n_threads = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--implant") params.with_implant = true;
    else if (a == "--threads" && i + 1 < argc) n_threads = std::stoi(argv[++i]);
    else if (a == "--hxt") hxt = true;
    else if (a == "--json") json = true;
    else if (a == "--verbose") verbose = true;
    else names.push_back(a);
  }
  if (names.empty()) names = mesh_preset_names();
  const auto g = derive_geometry(params);
  std::printf("%-7s %8s %8s %8s %8s %7s %7s %9s %9s %9s %9s %9s %9s %9s %8s %8s\n", "preset", "tets", "AC", "PC", "TM",
              "nodes", "time_s", "dV_AC", "dV_PC", "dV_TM", "dV_imp", "dA_in", "dA_out", "dA_corn", "min_dih", "mean_dih");
  for (const auto& n : names) {
    MeshSizing sizing = mesh_preset(n);
    sizing.n_threads = n_threads;
    if (hxt) sizing.mesher = Mesher3D::hxt;
    LogFn log;
    if (verbose) log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
    const auto t0 = std::chrono::steady_clock::now();
    const Mesh m = build_anterior_segment(params, sizing, "", log);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto count = [&](std::string_view region) {
      const int tag = m.region_tag(region);
      int k = 0;
      for (int r : m.cell_region) k += r == tag;
      return k;
    };
    const auto sum = summarize_mesh(m, n);
    const auto j = summary_json(sum, g);
    if (json) std::printf("%s\n", j.dump().c_str());
    std::printf("%-7s %8d %8d %8d %8d %7d %7.2f %+9.2e %+9.2e %+9.2e %+9.2e %+9.2e %+9.2e %+9.2e %8.2f %8.2f\n",
                n.c_str(), m.n_cells(), count(groups::anterior_chamber), count(groups::posterior_chamber),
                count(groups::trabecular_meshwork), m.n_vertices(), s, j["volume_ac_m3_rel_diff"].get<double>(),
                j["volume_pc_m3_rel_diff"].get<double>(), j["volume_tm_m3_rel_diff"].get<double>(),
                j["volume_implant_m3_rel_diff"].get<double>(), j["area_inlet_m2_rel_diff"].get<double>(),
                j["area_outlet_m2_rel_diff"].get<double>(), j["area_cornea_m2_rel_diff"].get<double>(),
                sum.quality.min_dihedral_deg, sum.quality.mean_min_dihedral_deg);
    std::fflush(stdout);
  }
}
