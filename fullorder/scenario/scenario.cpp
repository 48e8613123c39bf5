// Scenario loading: TOML -> flat key map -> schema check -> SI structs.
#include "aqueous/scenario/scenario.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/common/printable.hpp"

#include <dlfcn.h>
#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace aqueous::scenario {
namespace {

namespace fs = std::filesystem;
using FlatMap = std::map<std::string, toml::value>;

enum class Kind { Real, Bool, Text };
enum class Range { Any, Positive, NonNegative, Fraction };

struct KeySpec {
  const char* key;
  Kind kind;
  Range range;
};

// The schema: every key a scenario may (and, after merging, must) contain.
constexpr KeySpec kSchema[] = {
    {"name", Kind::Text, Range::Any},
    {"geometry.cornea_radius_mm", Kind::Real, Range::Positive},
    {"geometry.chamber_height_mm", Kind::Real, Range::Positive},
    {"geometry.lens_radius_mm", Kind::Real, Range::Positive},
    {"geometry.iris_lens_channel_mm", Kind::Real, Range::Positive},
    {"geometry.iris_thickness_mm", Kind::Real, Range::Positive},
    {"geometry.pupil_radius_mm", Kind::Real, Range::Positive},
    {"geometry.inlet_area_mm2", Kind::Real, Range::Positive},
    {"geometry.tm_width_mm", Kind::Real, Range::Positive},
    {"implant.enabled", Kind::Bool, Range::Any},
    {"implant.length_mm", Kind::Real, Range::Positive},
    {"implant.diameter_mm", Kind::Real, Range::Positive},
    {"implant.angle_deg", Kind::Real, Range::Any},
    {"implant.clearance_mm", Kind::Real, Range::Positive},
    {"implant.porosity", Kind::Real, Range::Fraction},
    {"implant.permeability_m2", Kind::Real, Range::Positive},
    {"mesh.preset", Kind::Text, Range::Any},
    {"thermal.cornea_temperature_C", Kind::Real, Range::Any},
    {"thermal.wall_temperature_C", Kind::Real, Range::Any},
    {"thermal.conductivity_W_m_K", Kind::Real, Range::Positive},
    {"thermal.heat_capacity_J_kg_K", Kind::Real, Range::Positive},
    {"fluid.density_kg_m3", Kind::Real, Range::Positive},
    {"fluid.viscosity_Pa_s", Kind::Real, Range::Positive},
    {"fluid.thermal_expansion_1_K", Kind::Real, Range::NonNegative},
    {"fluid.gravity_m_s2", Kind::Real, Range::NonNegative},
    {"fluid.posture", Kind::Text, Range::Any},
    {"fluid.inflow_ul_min", Kind::Real, Range::Positive},
    {"fluid.iop_mmHg", Kind::Real, Range::NonNegative},
    {"fluid.tm_permeability_m2", Kind::Real, Range::Positive},
    {"fluid.episcleral_venous_pressure_mmHg", Kind::Real, Range::NonNegative},
    {"numerics.grad_div_fluid", Kind::Real, Range::NonNegative},
    {"numerics.grad_div_porous", Kind::Real, Range::NonNegative},
    {"numerics.grad_div_pc", Kind::Real, Range::NonNegative},
    {"numerics.flow_tolerance", Kind::Real, Range::Positive},
    {"numerics.flow_solver", Kind::Text, Range::Any},
    {"numerics.flow_petsc_options", Kind::Text, Range::Any},
    {"drug.dose_ug", Kind::Real, Range::Positive},
    {"drug.molecular_weight_g_mol", Kind::Real, Range::Positive},
    {"drug.temperature_C", Kind::Real, Range::Any},
    {"drug.viscosity_mPa_s", Kind::Real, Range::Positive},
    {"drug.partial_specific_volume_cm3_g", Kind::Real, Range::Positive},
    {"drug.diffusivity_m2_s", Kind::Real, Range::NonNegative},
    {"transport.injection_location_mm", Kind::Text, Range::Any},
    {"transport.injection_radius_mm", Kind::Real, Range::Positive},
    {"transport.implant_timescale_days", Kind::Real, Range::Positive},
    {"transport.implant_smoothing_mm", Kind::Real, Range::NonNegative},
    {"transport.lens_timescale_h", Kind::Real, Range::Positive},
    {"transport.t_star_end", Kind::Real, Range::Positive},
    {"transport.n_times", Kind::Real, Range::Positive},
    {"transport.quadrant_rotation_deg", Kind::Real, Range::Any},
    {"transport.supg", Kind::Bool, Range::Any},
    {"transport.advection_form", Kind::Text, Range::Any},
    {"transport.rtol", Kind::Real, Range::Positive},
    {"transport.atol", Kind::Real, Range::Positive},
    {"transport.bdf_max_order", Kind::Real, Range::Positive},
    {"particles.diameter_nm", Kind::Real, Range::Positive},
    {"particles.density_g_cm3", Kind::Real, Range::Positive},
    {"particles.tm_porosity", Kind::Real, Range::Fraction},
    {"particles.n_particles", Kind::Real, Range::Positive},
    {"particles.seed", Kind::Real, Range::NonNegative},
    {"particles.walls", Kind::Text, Range::Any},
    {"particles.inertia", Kind::Text, Range::Any},
    {"particles.cell_fraction", Kind::Real, Range::Positive},
    {"particles.rtol", Kind::Real, Range::Positive},
    {"particles.atol_nm", Kind::Real, Range::Positive},
    {"particles.n_batches", Kind::Real, Range::Positive},
    {"particles.n_trajectories", Kind::Real, Range::NonNegative},
    {"saccade.duration_intercept_ms", Kind::Real, Range::NonNegative},
    {"saccade.duration_slope_ms_deg", Kind::Real, Range::NonNegative},
    {"saccade.rotation_centre_mm", Kind::Real, Range::Positive},
    {"saccade.steps_per_leg", Kind::Real, Range::Positive},
    {"saccade.dt_growth", Kind::Real, Range::Positive},
    {"saccade.steps_per_level", Kind::Real, Range::Positive},
    {"saccade.dt_max_s", Kind::Real, Range::Positive},
    {"saccade.ke_fraction", Kind::Real, Range::Fraction},
    {"saccade.t_max_s", Kind::Real, Range::Positive},
};

constexpr double kZeroCelsius_K = 273.15;
constexpr double kPaPerMmHg = 133.322387415;

const KeySpec* find_spec(const std::string& key) {
  for (const auto& s : kSchema)
    if (key == s.key) return &s;
  return nullptr;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string suggestion(const std::string& key) {
  const KeySpec* best = nullptr;
  std::size_t best_d = 1000;
  for (const auto& s : kSchema) {
    const std::size_t d = edit_distance(key, s.key);
    if (d < best_d) best_d = d, best = &s;
  }
  if (best && best_d <= 4) return std::string(" (did you mean '") + best->key + "'?)";
  return " (the valid keys are those of data/scenarios/paper.toml)";
}

void flatten(const toml::value& table, const std::string& prefix, FlatMap& out) {
  for (const auto& [k, v] : table.as_table()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.is_table())
      flatten(v, key, out);
    else
      out[key] = v;
  }
}

/// Arrays and inline tables nested deeper than this are refused before parsing: the TOML
/// parser recurses per level and a deep enough value overflows the stack. No scenario value
/// nests more than two levels.
constexpr int kMaxNesting = 32;

void check_nesting(const std::string& text, const std::string& origin) {
  int depth = 0, line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '#') {  // comment to the end of the line
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {  // basic or literal string, single- or triple-quoted
      const bool triple = text.compare(i, 3, std::string(3, c)) == 0;
      i += triple ? 3 : 1;
      for (; i < text.size(); ++i) {
        if (text[i] == '\n') ++line;
        if (c == '"' && text[i] == '\\') {
          ++i;
          continue;
        }
        if (text[i] == c && (!triple || text.compare(i, 3, std::string(3, c)) == 0)) {
          if (triple) i += 2;
          break;
        }
      }
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        throw InputError(origin + ": line " + std::to_string(line) + ": arrays or tables nested deeper than " +
                         std::to_string(kMaxNesting) + " levels");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

toml::value parse_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError("scenario file '" + path.string() + "' does not exist or is not a file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (!in) throw InputError("cannot read scenario file '" + path.string() + "'");
  const std::string text = buffer.str();
  check_nesting(text, "scenario file '" + path.string() + "'");
  try {
    std::istringstream stream(text);
    return toml::parse(stream, path.string());
  } catch (const toml::syntax_error& e) {
    throw InputError("scenario file '" + path.string() + "' is not valid TOML: " + printable_line(e.what()));
  } catch (const std::exception& e) {
    throw InputError("cannot read scenario file '" + path.string() + "': " + printable_line(e.what()));
  }
}

// Reads `path` and, recursively, the file it extends; later files override.
void read_chain(const fs::path& path, FlatMap& flat, std::vector<std::string>& files, int depth) {
  if (depth > 8) throw InputError("scenario file '" + path.string() + "': 'extends' chain deeper than 8 (a cycle?)");
  const toml::value root = parse_file(path);
  FlatMap own;
  flatten(root, "", own);
  if (auto it = own.find("extends"); it != own.end()) {
    if (!it->second.is_string())
      throw InputError("scenario key 'extends' in '" + path.string() + "' must be a file name string");
    read_chain(path.parent_path() / std::string(it->second.as_string()), flat, files, depth + 1);
    own.erase(it);
  }
  files.push_back(path.string());
  for (auto& [k, v] : own) flat[k] = v;
}

toml::value parse_override_value(const std::string& text) {
  check_nesting(text, "--set value '" + printable_line(text, 60) + "'");
  try {
    std::istringstream in("v = " + text);
    const toml::value t = toml::parse(in, "--set");
    return toml::find(t, "v");
  } catch (const std::exception&) {
    return toml::value(text);  // a bare word such as supine
  }
}

std::string show(const toml::value& v) {
  std::ostringstream os;
  if (v.is_string())
    os << std::string(v.as_string());
  else
    os << v;
  return os.str();
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Real: return "a number";
    case Kind::Bool: return "true or false";
    case Kind::Text: return "a string";
  }
  return "?";
}

bool has_kind(const toml::value& v, Kind kind) {
  return (kind == Kind::Real && (v.is_floating() || v.is_integer())) || (kind == Kind::Bool && v.is_boolean()) ||
         (kind == Kind::Text && v.is_string());
}

class Reader {
public:
  explicit Reader(const FlatMap& flat) : flat_(flat) {}

  double real(const char* key) const {
    const toml::value& v = get(key, Kind::Real);
    const double x = v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
    const KeySpec* s = find_spec(key);
    auto bad = [&](const char* what) {
      return InputError("scenario key '" + std::string(key) + "' = " + printable_line(show(v), 80) + ": expected " + what);
    };
    if (!std::isfinite(x)) throw bad("a finite number");
    if (s->range == Range::Positive && !(x > 0)) throw bad("a positive number");
    if (s->range == Range::NonNegative && !(x >= 0)) throw bad("a number >= 0");
    if (s->range == Range::Fraction && !(x > 0 && x < 1)) throw bad("a fraction in (0, 1)");
    return x;
  }
  bool boolean(const char* key) const { return get(key, Kind::Bool).as_boolean(); }
  std::string text(const char* key) const { return std::string(get(key, Kind::Text).as_string()); }

private:
  const toml::value& get(const char* key, Kind kind) const {
    auto it = flat_.find(key);
    if (it == flat_.end()) throw InputError("scenario is missing key '" + std::string(key) + "' (" + kind_name(kind) + ")");
    const toml::value& v = it->second;
    if (!has_kind(v, kind))
      throw InputError("scenario key '" + std::string(key) + "' = " + printable_line(show(v), 80) + ": expected " + kind_name(kind));
    return v;
  }
  const FlatMap& flat_;
};

}  // namespace

Eigen::Vector3d posture_gravity_direction(const std::string& posture) {
  if (posture == "upright") return {-1.0, 0.0, 0.0};  // x is vertical, superior +x
  if (posture == "supine") return {0.0, 0.0, -1.0};   // lying on the back: gravity along -optical axis
  // Any direction: "gx,gy,gz" in the eye frame, normalised.
  auto bad = [&] {
    return InputError("scenario key 'fluid.posture' = " + posture +
                      ": expected 'upright', 'supine' or a gravity direction 'gx,gy,gz' of non-zero length");
  };
  Eigen::Vector3d g;
  std::stringstream ss(posture);
  std::string item;
  for (int i = 0; i < 3; ++i) {
    if (!std::getline(ss, item, ',')) throw bad();
    try {
      std::size_t used = 0;
      g[i] = std::stod(item, &used);
      if (item.find_first_not_of(" \t", used) != std::string::npos) throw bad();
    } catch (const std::logic_error&) {
      throw bad();
    }
  }
  if (std::getline(ss, item, ',') || !std::isfinite(g.norm()) || g.norm() == 0.0) throw bad();
  return g / g.norm();
}

Eigen::Vector3d parse_point_mm(const std::string& text, const std::string& key) {
  std::stringstream ss(text);
  std::string item;
  Eigen::Vector3d x;
  int k = 0;
  auto bad = [&]() {
    return InputError(key + " = '" + text + "': expected a point X,Y,Z in mm (three numbers separated by commas)");
  };
  while (std::getline(ss, item, ',')) {
    if (k == 3) throw bad();
    try {
      std::size_t used = 0;
      x(k) = std::stod(item, &used);
      if (item.find_first_not_of(" \t", used) != std::string::npos) throw bad();
    } catch (const std::logic_error&) {
      throw bad();
    }
    if (!std::isfinite(x(k))) throw bad();
    ++k;
  }
  if (k != 3) throw bad();
  return x * 1e-3;
}

std::string data_dir() {
  if (const char* d = std::getenv("AQUEOUS_DATA_DIR"); d && *d) return d;
  std::error_code ec;
  // An installed binary or module sits in <prefix>/bin or <prefix>/lib[/...]: walk up to
  // the prefix that has share/aqueous/data.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&data_dir), &info) != 0 && info.dli_fname) {
    fs::path p = fs::path(info.dli_fname).is_absolute() ? fs::path(info.dli_fname) : fs::read_symlink("/proc/self/exe", ec);
    for (int up = 0; up < 4 && !p.empty() && p.has_parent_path() && p != p.parent_path(); ++up) {
      p = p.parent_path();
      if (fs::is_directory(p / "share" / "aqueous" / "data" / "scenarios", ec)) return (p / "share" / "aqueous" / "data").string();
    }
  }
  return AQUEOUS_SOURCE_DATA_DIR;
}

std::string resolve_scenario_path(const std::string& name_or_path) {
  std::error_code ec;
  if (fs::exists(name_or_path, ec)) return name_or_path;
  const fs::path shipped = fs::path(data_dir()) / "scenarios" / (name_or_path + ".toml");
  if (name_or_path.find('/') == std::string::npos && fs::exists(shipped, ec)) return shipped.string();
  throw InputError("scenario '" + name_or_path + "' is neither a file nor a shipped scenario in " +
                   (fs::path(data_dir()) / "scenarios").string() + " (data folder: $AQUEOUS_DATA_DIR)");
}

namespace {
Scenario load_unescaped(const std::string& path, const std::vector<std::string>& overrides);
}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    return load_unescaped(path, overrides);
  } catch (const InputError& e) {  // every message echoes values: one printable line, whatever they hold
    throw InputError(printable_line(e.what(), 600));
  }
}

namespace {
Scenario load_unescaped(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario sc;
  FlatMap flat;
  read_chain(fs::path(path), flat, sc.files, 0);

  for (const auto& kv : flat) {
    const KeySpec* spec = find_spec(kv.first);
    if (!spec)
      throw InputError("unknown scenario key '" + kv.first + "' in '" + sc.files.back() + "'" + suggestion(kv.first));
    // the files' values are checked before the overrides replace them: a wrong type in a
    // file is an error even where --set or --preset gives the key
    if (!has_kind(kv.second, spec->kind))
      throw InputError("scenario key '" + kv.first + "' = " + printable_line(show(kv.second), 80) + " in '" +
                       sc.files.back() + "': expected " + kind_name(spec->kind));
  }

  std::map<std::string, std::string> given;  // key -> value of the overrides so far
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set '" + o + "': expected section.key=value");
    const std::string key = o.substr(0, eq);
    const KeySpec* spec = find_spec(key);
    if (!spec) throw InputError("--set: unknown scenario key '" + key + "'" + suggestion(key));
    toml::value value = parse_override_value(o.substr(eq + 1));
    // each override is checked as it comes, before a later one (--preset) may replace it; a
    // text key takes the text as written (--set mesh.preset=3 is the preset named "3")
    if (spec->kind == Kind::Text && !value.is_string()) value = toml::value(o.substr(eq + 1));
    if (!has_kind(value, spec->kind))
      throw InputError("--set " + key + "=" + printable_line(o.substr(eq + 1), 80) + ": expected " + kind_name(spec->kind));
    // one key given twice with different values (--set twice, or --set mesh.preset and
    // --preset) is a mistake either way: neither is taken silently
    const auto [seen, first] = given.emplace(key, show(value));
    if (!first && seen->second != show(value))
      throw InputError("scenario key '" + key + "' given twice, as " + printable_line(seen->second, 60) + " and " +
                       printable_line(show(value), 60) + " (--set, --preset): give it once");
    flat[key] = std::move(value);
  }
  for (const auto& [k, v] : flat) sc.raw[k] = show(v);

  const Reader r(flat);
  sc.name = r.text("name");

  auto& g = sc.geometry;
  g.cornea_radius_m = r.real("geometry.cornea_radius_mm") * 1e-3;
  g.chamber_height_m = r.real("geometry.chamber_height_mm") * 1e-3;
  g.lens_radius_m = r.real("geometry.lens_radius_mm") * 1e-3;
  g.iris_lens_channel_m = r.real("geometry.iris_lens_channel_mm") * 1e-3;
  g.iris_thickness_m = r.real("geometry.iris_thickness_mm") * 1e-3;
  g.pupil_radius_m = r.real("geometry.pupil_radius_mm") * 1e-3;
  g.inlet_area_m2 = r.real("geometry.inlet_area_mm2") * 1e-6;
  g.tm_width_m = r.real("geometry.tm_width_mm") * 1e-3;
  g.with_implant = r.boolean("implant.enabled");
  g.implant_length_m = r.real("implant.length_mm") * 1e-3;
  g.implant_diameter_m = r.real("implant.diameter_mm") * 1e-3;
  g.implant_angle_deg = r.real("implant.angle_deg");
  g.implant_clearance_m = r.real("implant.clearance_mm") * 1e-3;
  sc.implant_porosity = r.real("implant.porosity");
  sc.implant_permeability_m2 = r.real("implant.permeability_m2");
  sc.mesh_preset = r.text("mesh.preset");

  auto& t = sc.thermal;
  t.cornea_temperature_K = r.real("thermal.cornea_temperature_C") + kZeroCelsius_K;
  t.wall_temperature_K = r.real("thermal.wall_temperature_C") + kZeroCelsius_K;
  // T_ref = the outlet (wall) temperature: with the hydrostatic part in the
  // pressure, a constant outlet pressure is then a balanced outlet (docs/model.md A6).
  t.reference_temperature_K = t.wall_temperature_K;
  t.conductivity_W_m_K = r.real("thermal.conductivity_W_m_K");
  t.heat_capacity_J_kg_K = r.real("thermal.heat_capacity_J_kg_K");
  for (const char* key : {"thermal.cornea_temperature_C", "thermal.wall_temperature_C", "drug.temperature_C"})
    if (r.real(key) <= -kZeroCelsius_K)
      throw InputError("scenario key '" + std::string(key) + "' = " + sc.raw[key] + ": expected a temperature above absolute zero");

  auto& f = sc.fluid;
  f.density_kg_m3 = r.real("fluid.density_kg_m3");
  f.viscosity_Pa_s = r.real("fluid.viscosity_Pa_s");
  f.thermal_expansion_1_K = r.real("fluid.thermal_expansion_1_K");
  f.gravity_m_s2 = r.real("fluid.gravity_m_s2");
  f.posture = r.text("fluid.posture");
  f.gravity_direction = posture_gravity_direction(f.posture);
  f.inflow_m3_s = r.real("fluid.inflow_ul_min") * 1e-9 / 60.0;
  f.iop_Pa = r.real("fluid.iop_mmHg") * kPaPerMmHg;
  f.tm_permeability_m2 = r.real("fluid.tm_permeability_m2");
  f.episcleral_venous_pressure_Pa = r.real("fluid.episcleral_venous_pressure_mmHg") * kPaPerMmHg;

  auto& n = sc.numerics;
  n.grad_div_fluid = r.real("numerics.grad_div_fluid");
  n.grad_div_porous = r.real("numerics.grad_div_porous");
  n.grad_div_pc = r.real("numerics.grad_div_pc");
  n.flow_tolerance = r.real("numerics.flow_tolerance");
  n.flow_solver = r.text("numerics.flow_solver");
  if (n.flow_solver != "auto" && n.flow_solver != "direct" && n.flow_solver != "iterative")
    throw InputError("scenario key 'numerics.flow_solver' = \"" + n.flow_solver +
                     "\": expected \"auto\", \"direct\" or \"iterative\"");
  n.flow_petsc_options = r.text("numerics.flow_petsc_options");

  auto& d = sc.drug;
  d.dose_kg = r.real("drug.dose_ug") * 1e-9;
  d.molecular_weight_kg_mol = r.real("drug.molecular_weight_g_mol") * 1e-3;
  d.temperature_K = r.real("drug.temperature_C") + kZeroCelsius_K;
  d.viscosity_Pa_s = r.real("drug.viscosity_mPa_s") * 1e-3;
  d.partial_specific_volume_cm3_g = r.real("drug.partial_specific_volume_cm3_g");
  d.diffusivity_m2_s = r.real("drug.diffusivity_m2_s");

  auto& tr = sc.transport;
  tr.injection_location_m = parse_point_mm(r.text("transport.injection_location_mm"), "transport.injection_location_mm");
  tr.injection_radius_m = r.real("transport.injection_radius_mm") * 1e-3;
  tr.implant_timescale_s = r.real("transport.implant_timescale_days") * 86400.0;
  tr.implant_smoothing_m = r.real("transport.implant_smoothing_mm") * 1e-3;
  tr.lens_timescale_s = r.real("transport.lens_timescale_h") * 3600.0;
  tr.t_star_end = r.real("transport.t_star_end");
  const double n_times = r.real("transport.n_times");
  if (n_times < 2 || n_times > 100000 || n_times != std::floor(n_times))
    throw InputError("scenario key 'transport.n_times' = " + sc.raw["transport.n_times"] +
                     ": expected a whole number of output times in [2, 100000]");
  tr.n_times = static_cast<int>(n_times);
  tr.quadrant_rotation_deg = r.real("transport.quadrant_rotation_deg");
  tr.supg = r.boolean("transport.supg");
  tr.advection_form = r.text("transport.advection_form");
  if (tr.advection_form != "conservative" && tr.advection_form != "advective")
    throw InputError("scenario key 'transport.advection_form' = \"" + tr.advection_form +
                     "\": expected \"conservative\" or \"advective\"");
  tr.rtol = r.real("transport.rtol");
  tr.atol = r.real("transport.atol");
  const double order = r.real("transport.bdf_max_order");
  if (order != std::floor(order) || order < 1 || order > 5)
    throw InputError("scenario key 'transport.bdf_max_order' = " + sc.raw["transport.bdf_max_order"] +
                     ": expected a whole number in [1, 5]");
  tr.bdf_max_order = static_cast<int>(order);

  auto& pa = sc.particles;
  pa.diameter_m = r.real("particles.diameter_nm") * 1e-9;
  pa.density_kg_m3 = r.real("particles.density_g_cm3") * 1e3;
  pa.tm_porosity = r.real("particles.tm_porosity");
  auto whole = [&](const char* key, double lo, double hi) {
    const double x = r.real(key);
    if (x < lo || x > hi || x != std::floor(x))
      throw InputError("scenario key '" + std::string(key) + "' = " + sc.raw[key] + ": expected a whole number in [" +
                       std::to_string(static_cast<long>(lo)) + ", " + std::to_string(static_cast<long>(hi)) + "]");
    return x;
  };
  pa.n_particles = static_cast<int>(whole("particles.n_particles", 1, 1e8));
  pa.seed = static_cast<long>(whole("particles.seed", 0, 9e15));
  pa.walls = r.text("particles.walls");
  if (pa.walls != "freeze" && pa.walls != "stick" && pa.walls != "bounce" && pa.walls != "disappear")
    throw InputError("scenario key 'particles.walls' = \"" + pa.walls + "\": expected freeze, stick, bounce or disappear");
  pa.inertia = r.text("particles.inertia");
  if (pa.inertia != "exact" && pa.inertia != "none")
    throw InputError("scenario key 'particles.inertia' = \"" + pa.inertia + "\": expected \"exact\" or \"none\"");
  pa.cell_fraction = r.real("particles.cell_fraction");
  pa.rtol = r.real("particles.rtol");
  pa.atol_m = r.real("particles.atol_nm") * 1e-9;
  pa.n_batches = static_cast<int>(whole("particles.n_batches", 2, 1000));
  pa.n_trajectories = static_cast<int>(whole("particles.n_trajectories", 0, 100000));
  auto& sa = sc.saccade;
  sa.duration_intercept_s = r.real("saccade.duration_intercept_ms") * 1e-3;
  sa.duration_slope_s_per_deg = r.real("saccade.duration_slope_ms_deg") * 1e-3;
  sa.rotation_centre_behind_apex_m = r.real("saccade.rotation_centre_mm") * 1e-3;
  for (const char* key : {"saccade.steps_per_leg", "saccade.steps_per_level"}) {
    const double v = r.real(key);
    if (v != std::floor(v) || v < 1 || v > 1e6)
      throw InputError("scenario key '" + std::string(key) + "' = " + sc.raw[key] + ": expected a whole number >= 1");
  }
  sa.steps_per_leg = static_cast<int>(r.real("saccade.steps_per_leg"));
  if (sa.steps_per_leg < 20)
    throw InputError("scenario key 'saccade.steps_per_leg' = " + sc.raw["saccade.steps_per_leg"] +
                     ": expected at least 20 steps per leg to resolve the saccade");
  sa.dt_growth = r.real("saccade.dt_growth");
  if (sa.dt_growth < 1.0)
    throw InputError("scenario key 'saccade.dt_growth' = " + sc.raw["saccade.dt_growth"] + ": expected a factor >= 1");
  sa.steps_per_level = static_cast<int>(r.real("saccade.steps_per_level"));
  sa.dt_max_s = r.real("saccade.dt_max_s");
  sa.ke_fraction = r.real("saccade.ke_fraction");
  sa.t_max_s = r.real("saccade.t_max_s");
  return sc;
}
}  // namespace

}  // namespace aqueous::scenario
