// aqueous mesh-study: the mesh-independence study of paper §3.1 (Table 2).
//
// Each preset runs `aqueous flow` (mesh + heat + flow, eqs. 1-3) in a child
// process, so its wall time and peak resident memory are its own (getrusage of
// the child via wait4) and one preset's memory is returned before the next
// starts. The study reads DIR/<preset>/flow_summary.json and tabulates the
// AC mean speed, its change from the previous preset, the peak speed, the local
// mass conservation (pupil and AC/TM-interface fluxes against Q) and the cost,
// next to the paper's COMSOL numbers, with a Richardson extrapolation of the
// AC mean speed from the last three presets (fem/richardson.hpp).
//
// % difference: 100 (phi_k - phi_(k-1)) / phi_k, relative to the finer of the
// two presets, the way the paper's Table 2 is computed (36.053 vs 35.621: 1.19 %).
#include "aqueous/common/error.hpp"
#include "child_process.hpp"
#include "common_options.hpp"
#include "aqueous/fem/richardson.hpp"
#include "aqueous/io/atomic_file.hpp"
#include "aqueous/io/json_output.hpp"
#include "aqueous/mesh/mesh_sizing.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace aqueous::app {
namespace {

/// Table 2 of the paper (COMSOL): elements and AC mean velocity [um/s].
struct PaperRow {
  long elements;
  double ac_mean_um_s;
  const char* diff;  ///< as printed in the paper
};
const std::map<std::string, PaperRow>& paper_table() {
  static const std::map<std::string, PaperRow> t = {{"coarse", {92099, 35.621, "-"}},
                                                    {"normal", {243619, 36.053, "1.19"}},
                                                    {"fine", {783189, 36.373, "0.88"}},
                                                    {"finer", {1942121, 36.625, "0.68"}}};
  return t;
}


struct Row {
  std::string preset;
  long elements = 0, dofs = 0;
  double ac_mean = 0, diff_pct = NAN, max_speed = 0, pupil = 0, tm_interface = 0, axisym = NAN, wall_s = 0,
         rss_mb = 0;
};

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string thousands(long n) {
  std::string s = std::to_string(n), out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i > 0 && (s.size() - i) % 3 == 0) out += ' ';
    out += s[i];
  }
  return out;
}

std::string markdown(const std::vector<Row>& rows, const fem::RichardsonResult* rich, const std::string& rich_presets,
                     const fem::RichardsonResult& paper_rich, const scenario::Scenario& sc,
                     const std::vector<std::string>& overrides) {
  std::ostringstream md;
  md << "# Mesh independence: analogue of Table 2 of the paper\n\n"
     << "Scenario `" << sc.name << "`, posture " << sc.fluid.posture << ", numerics: grad_div_fluid = "
     << sc.numerics.grad_div_fluid << ", grad_div_pc = " << sc.numerics.grad_div_pc
     << ", grad_div_porous = " << sc.numerics.grad_div_porous;
  for (const auto& o : overrides) md << ", `--set " << o << "`";
  md << ".\nOne `aqueous flow` child process per preset (mesh + heat + flow): wall time and peak RSS are its own.\n"
     << "Diff. = 100 (u_k - u_(k-1)) / u_k, as in the paper. Fluxes are the discrete fluxes through the pupil\n"
     << "(AC/PC interface, out of the PC) and the AC/TM interface (out of the AC), relative to the inflow Q.\n\n"
     << "| Preset | Elements | Dofs | AC mean \\|u\\| (µm/s) | Diff. (%) | Max \\|u\\| (µm/s) | Pupil flux / Q "
        "| AC→TM flux / Q | Axisym. dev. | Wall (s) | Peak RSS (MB) | Paper elements | Paper AC mean (µm/s) "
        "| Paper diff. (%) |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    const auto it = paper_table().find(r.preset);
    md << "| " << r.preset << " | " << thousands(r.elements) << " | " << thousands(r.dofs) << " | "
       << fmt("%.3f", r.ac_mean) << " | " << fmt("%.2f", r.diff_pct) << " | " << fmt("%.2f", r.max_speed) << " | "
       << fmt("%.4f", r.pupil) << " | " << fmt("%.4f", r.tm_interface) << " | " << fmt("%.2e", r.axisym) << " | "
       << fmt("%.1f", r.wall_s) << " | " << fmt("%.0f", r.rss_mb) << " | "
       << (it == paper_table().end() ? std::string("-") : thousands(it->second.elements)) << " | "
       << (it == paper_table().end() ? std::string("-") : fmt("%.3f", it->second.ac_mean_um_s)) << " | "
       << (it == paper_table().end() ? std::string("-") : std::string(it->second.diff)) << " |\n";
  }
  md << "\n";
  if (rich && rich->monotone)
    md << "Richardson extrapolation of the AC mean from " << rich_presets << " (Celik et al. 2008, h ~ N^(-1/3)): "
       << fmt("%.3f", rich->extrapolated) << " µm/s, observed order p = " << fmt("%.2f", rich->observed_order)
       << ", GCI of the finest = " << fmt("%.2f", 100 * rich->gci_fine) << " %.\n";
  else if (rich)
    md << "Richardson extrapolation from " << rich_presets << ": not applicable, " << rich->note << ".\n";
  else
    md << "Richardson extrapolation: needs three presets.\n";
  md << "The paper's normal/fine/finer, treated the same way, give p = " << fmt("%.2f", paper_rich.observed_order)
     << " and " << fmt("%.2f", paper_rich.extrapolated) << " µm/s: its differences shrink too slowly for the "
     << "asymptotic range.\n";
  return md.str();
}

}  // namespace

Command add_mesh_study_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("mesh-study", "mesh-independence study (paper §3.1, Table 2): flow on each preset");
  auto opts = std::make_shared<ScenarioOptions>();
  auto presets = std::make_shared<std::string>("coarse,normal,fine,finer");
  cmd->add_option("--config", opts->config, "scenario: a shipped name (paper, physiological) or a .toml path")
      ->capture_default_str();
  cmd->add_option("--presets", *presets, "comma-separated mesh presets, coarsest first")->capture_default_str();
  cmd->add_option("--set", opts->overrides, "override a scenario key for every preset, e.g. --set fluid.posture=supine")
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_option("--out", opts->out_dir, "output folder: DIR/<preset>/ per run, DIR/mesh_study.{csv,md,json}")
      ->required();
  cmd->add_flag("--quiet,-q", opts->quiet, "no progress messages on stderr");
  cmd->footer(
      "Runs 'aqueous flow' for each preset in a child process (wall time and peak memory per preset), then\n"
      "prints and writes DIR/mesh_study.csv, .md and .json: elements, dofs, AC mean |u|, % difference to the\n"
      "previous preset, max |u|, pupil and AC/TM-interface flux / Q, axisymmetry deviation (meaningful for\n"
      "supine), wall time, peak RSS, next to the paper's Table 2, and a Richardson extrapolation from the last\n"
      "three presets. Measured: normal ~3 min / 3.2 GB, fine ~8 min / 9.6 GB; finer (2.6x fine) not run.\n"
      "Example: aqueous mesh-study --config paper --presets coarse,normal,fine --out out/mesh-study\n"
      "Supine:  aqueous mesh-study --presets tiny,coarse,normal --set fluid.posture=supine --out out/mesh-study-supine\n"
      "Smoke:   aqueous mesh-study --config paper --presets tiny --out out/mesh-study-tiny");

  return {cmd, [opts, presets]() {
            const auto list = split_comma_list(*presets);
            if (list.empty()) throw InputError("mesh-study: --presets is empty");
            for (const auto& p : list) (void)mesh::mesh_preset(p);  // unknown names fail before any run
            const scenario::Scenario sc = opts->load();            // so do bad --set values
            const auto log = opts->logger();
            io::ensure_output_dir(opts->out_dir);

            std::vector<Row> rows;
            for (const auto& p : list) {
              const std::string dir = (std::filesystem::path(opts->out_dir) / p).string();
              std::vector<std::string> args = {"aqueous", "flow", "--config", opts->config, "--preset", p,
                                               "--out", dir, "--quiet"};
              for (const auto& o : opts->overrides) args.insert(args.end(), {"--set", o});
              log("mesh-study: preset '" + p + "' (aqueous flow in " + dir + ")");
              const ChildResult c = run_self_silenced(args);
              if (c.exit_code != 0)
                throw SolverError("mesh-study: 'aqueous flow --preset " + p + "' failed with exit code " +
                                  std::to_string(c.exit_code) + " (its message is above)");
              std::ifstream in(dir + "/flow_summary.json");
              const nlohmann::json s = nlohmann::json::parse(in);
              Row r;
              r.preset = p;
              r.elements = s.at("elements").get<long>();
              r.dofs = s.at("dofs").get<long>();
              r.ac_mean = s.at("ac_mean_velocity_um_s").get<double>();
              r.max_speed = s.at("max_velocity_um_s").get<double>();
              r.pupil = s.at("pupil_flux_rel").get<double>();
              r.tm_interface = s.at("tm_interface_flux_rel").get<double>();
              if (s.contains("axisymmetry_rel_deviation") && s["axisymmetry_rel_deviation"].is_number())
                r.axisym = s["axisymmetry_rel_deviation"].get<double>();
              r.wall_s = c.wall_s;
              r.rss_mb = c.peak_rss_mb;
              if (!rows.empty()) r.diff_pct = 100.0 * (r.ac_mean - rows.back().ac_mean) / r.ac_mean;
              log("mesh-study: '" + p + "' done in " + fmt("%.1f", c.wall_s) + " s");
              rows.push_back(r);
            }

            // Richardson from the last three presets (if their counts increase).
            std::unique_ptr<fem::RichardsonResult> rich;
            std::string rich_presets;
            if (rows.size() >= 3) {
              const auto& a = rows[rows.size() - 3];
              const auto& b = rows[rows.size() - 2];
              const auto& c = rows.back();
              rich_presets = a.preset + "/" + b.preset + "/" + c.preset;
              if (a.elements < b.elements && b.elements < c.elements)
                rich = std::make_unique<fem::RichardsonResult>(fem::richardson_from_counts(
                    a.elements, a.ac_mean, b.elements, b.ac_mean, c.elements, c.ac_mean));
            }
            const auto& pt = paper_table();
            const auto paper_rich = fem::richardson_from_counts(
                pt.at("normal").elements, pt.at("normal").ac_mean_um_s, pt.at("fine").elements,
                pt.at("fine").ac_mean_um_s, pt.at("finer").elements, pt.at("finer").ac_mean_um_s);

            // Table on stdout, CSV, Markdown, JSON.
            std::printf("%-8s %9s %9s %11s %8s %10s %8s %8s %9s %8s %8s | %9s %9s\n", "preset", "elements", "dofs",
                        "AC_mean", "diff_%", "max", "pupil/Q", "TM/Q", "axisym", "wall_s", "RSS_MB", "paper_el",
                        "paper_AC");
            io::CsvWriter csv(std::filesystem::path(opts->out_dir) / "mesh_study.csv",
                              {"preset", "elements", "dofs", "ac_mean_velocity_um_s", "diff_to_previous_pct",
                               "max_velocity_um_s", "pupil_flux_rel", "tm_interface_flux_rel",
                               "axisymmetry_rel_deviation", "wall_s", "peak_rss_mb", "paper_elements",
                               "paper_ac_mean_velocity_um_s"});
            nlohmann::json jrows = nlohmann::json::array();
            for (const auto& r : rows) {
              const auto it = pt.find(r.preset);
              const double pe = it == pt.end() ? NAN : static_cast<double>(it->second.elements);
              const double pu = it == pt.end() ? NAN : it->second.ac_mean_um_s;
              std::printf("%-8s %9ld %9ld %11.3f %8s %10.2f %8.4f %8.4f %9s %8.1f %8.0f | %9s %9s\n",
                          r.preset.c_str(), r.elements, r.dofs, r.ac_mean, fmt("%.2f", r.diff_pct).c_str(),
                          r.max_speed, r.pupil, r.tm_interface, fmt("%.2e", r.axisym).c_str(), r.wall_s, r.rss_mb,
                          fmt("%.0f", pe).c_str(), fmt("%.3f", pu).c_str());
              csv.add_row({io::CsvCell(r.preset), static_cast<double>(r.elements), static_cast<double>(r.dofs),
                           r.ac_mean, r.diff_pct, r.max_speed, r.pupil, r.tm_interface, r.axisym, r.wall_s, r.rss_mb,
                           pe, pu});
              jrows.push_back({{"preset", r.preset},
                               {"elements", r.elements},
                               {"dofs", r.dofs},
                               {"ac_mean_velocity_um_s", r.ac_mean},
                               {"diff_to_previous_pct", std::isfinite(r.diff_pct) ? nlohmann::json(r.diff_pct) : nullptr},
                               {"max_velocity_um_s", r.max_speed},
                               {"pupil_flux_rel", r.pupil},
                               {"tm_interface_flux_rel", r.tm_interface},
                               {"axisymmetry_rel_deviation", std::isfinite(r.axisym) ? nlohmann::json(r.axisym) : nullptr},
                               {"wall_s", r.wall_s},
                               {"peak_rss_mb", r.rss_mb}});
            }
            nlohmann::json jrich = nullptr;
            if (rich) {
              jrich = {{"presets", rich_presets}, {"monotone", rich->monotone}, {"note", rich->note}};
              if (rich->monotone) {
                jrich["observed_order"] = rich->observed_order;
                jrich["extrapolated_ac_mean_velocity_um_s"] = rich->extrapolated;
                jrich["gci_fine"] = rich->gci_fine;
                std::printf("Richardson (%s): AC mean -> %.3f um/s, observed order %.2f, GCI %.2f %%\n",
                            rich_presets.c_str(), rich->extrapolated, rich->observed_order, 100 * rich->gci_fine);
              } else {
                std::printf("Richardson (%s): not applicable, %s\n", rich_presets.c_str(), rich->note.c_str());
              }
            }
            csv.commit();
            io::write_text_atomic(std::filesystem::path(opts->out_dir) / "mesh_study.md",
                                  markdown(rows, rich.get(), rich_presets, paper_rich, sc, opts->overrides));
            io::write_json_atomic(std::filesystem::path(opts->out_dir) / "mesh_study.json",
                                  nlohmann::json{{"scenario", sc.name},
                                                 {"posture", sc.fluid.posture},
                                                 {"overrides", opts->overrides},
                                                 {"rows", jrows},
                                                 {"richardson", jrich},
                                                 {"paper_richardson",
                                                  {{"observed_order", paper_rich.observed_order},
                                                   {"extrapolated_ac_mean_velocity_um_s", paper_rich.extrapolated}}}});
            std::printf("mesh-study: wrote %s/mesh_study.csv, .md and .json\n", opts->out_dir.c_str());
            return 0;
          }};
}

}  // namespace aqueous::app
