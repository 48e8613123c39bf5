// rom.h5 writer and reader (see rom_file.hpp).
#include "aqueous/rom/storage/rom_file.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/io/hdf5_file.hpp"
#include "aqueous/rom/storage/hdf5_arrays.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <sstream>
#include <string>

namespace aqueous::rom {
namespace {

std::string join(const std::vector<std::string>& v, char sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s.push_back(sep);
    s.append(v[i]);
  }
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

void attr_doubles(io::Hdf5Writer& out, const std::string& obj, const std::string& name, const Eigen::VectorXd& v) {
  out.set_attribute(obj, name, std::span<const double>(v.data(), static_cast<std::size_t>(v.size())));
}

Eigen::VectorXd read_attr_doubles(const io::Hdf5Reader& in, const std::string& obj, const std::string& name,
                                  int expected) {
  const std::vector<double> v = in.attribute_doubles(obj, name);
  if (expected >= 0 && static_cast<int>(v.size()) != expected)
    throw_file_error(in, obj, "attribute " + name + " has " + std::to_string(v.size()) + " values, expected " +
                                  std::to_string(expected));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// An OutputAdjoint (output_adjoint.hpp) as group dg.
void write_adjoint(io::Hdf5Writer& out, const std::string& dg, const OutputAdjoint& d) {
  out.create_group(dg);
  std::string names;
  for (const std::string& name : d.names) names += (names.empty() ? "" : ",") + name;
  out.set_attribute(dg, "names", names);
  out.set_attribute(dg, "reference_form", to_string(d.flow.form));
  out.set_attribute(dg, "reference_diffusivity_m2_s", d.flow.diffusivity_m2_s);
  attr_doubles(out, dg, "reference_velocity_coefficients", d.flow.velocity_coefficients);
  out.set_attribute(dg, "svd_tolerance", d.svd_tolerance);
  out.set_attribute(dg, "integration_rtol", d.integration_rtol);
  out.set_attribute(dg, "crank_nicolson_substeps", d.crank_nicolson_substeps);
  out.set_attribute(dg, "offline_s", d.offline_s);
  write_vector(out, dg + "/volumes_m3", Eigen::Map<const Eigen::VectorXd>(d.volumes_m3.data(), static_cast<Eigen::Index>(d.volumes_m3.size())));
  write_vector(out, dg + "/times_s", Eigen::Map<const Eigen::VectorXd>(d.times_s.data(), static_cast<Eigen::Index>(d.times_s.size())));
  write_dense(out, dg + "/basis_t", d.basis_t);
  write_dense(out, dg + "/coefficients", d.coefficients);
  write_dense(out, dg + "/truncation", d.truncation);
}

void write_route(io::Hdf5Writer& out, const RouteModel& m) {
  const std::string g = "/routes/" + std::string(to_string(m.route));
  out.create_group(g);
  out.set_attribute(g, "rank", m.rank());
  out.set_attribute(g, "energy_tolerance", m.pod.energy_tolerance);
  out.set_attribute(g, "max_rank", m.pod.max_rank);
  out.set_attribute(g, "n_prescribed", m.pod.n_prescribed);
  out.set_attribute(g, "n_snapshots", m.pod.n_snapshots);
  out.set_attribute(g, "total_energy", m.pod.total_energy);
  out.set_attribute(g, "discarded_energy", m.pod.discarded_energy);
  out.set_attribute(g, "injection_radius_m", m.injection ? m.injection->radius_m : 0.0);
  out.set_attribute(g, "snapshot_files", join(m.snapshot_files, '\n'));
  out.set_attribute(g, "reference_form", to_string(m.reference.form));
  out.set_attribute(g, "reference_diffusivity_m2_s", m.reference.diffusivity_m2_s);
  attr_doubles(out, g, "reference_velocity_coefficients", m.reference.velocity_coefficients);
  out.set_attribute(g, "cv_outputs", join(m.cv_outputs, ','));
  const TrainedRange& t = m.trained;
  out.set_attribute(g, "trained_n_runs", t.n_runs);
  attr_doubles(out, g, "trained_timescale_s", Eigen::Vector2d(t.timescale_min_s, t.timescale_max_s));
  attr_doubles(out, g, "trained_location_deg", Eigen::Vector2d(t.location_min_deg, t.location_max_deg));
  attr_doubles(out, g, "trained_location_min_m", t.location_min_m);
  attr_doubles(out, g, "trained_location_max_m", t.location_max_m);
  attr_doubles(out, g, "trained_dose", Eigen::Vector2d(t.dose_min, t.dose_max));

  write_dense(out, g + "/basis", m.basis);
  if (m.pod.singular_values.size() > 0) write_vector(out, g + "/singular_values", m.pod.singular_values);
  const ReducedOperators& r = m.reduced;
  write_dense(out, g + "/reduced/mass", r.mass);
  write_dense(out, g + "/reduced/supg_mass", r.supg_mass);
  write_dense(out, g + "/reduced/diffusion", r.diffusion);
  write_vector(out, g + "/reduced/fluid", r.fluid);
  out.set_attribute(g + "/reduced", "n_velocity_terms", r.n_velocity_terms());
  for (int i = 0; i < r.n_velocity_terms(); ++i) {
    const std::string k = std::string("/").append(std::to_string(i));
    write_dense(out, g + "/reduced/advection" + k, r.advection[i]);
    write_dense(out, g + "/reduced/supg_advection" + k, r.supg_advection[i]);
    write_dense(out, g + "/reduced/divergence" + k, r.divergence[i]);
    write_vector(out, g + "/reduced/outflow" + k, r.outflow[i]);
    write_vector(out, g + "/reduced/divergence_functional" + k, r.divergence_functional[i]);
  }
  out.create_group(g + "/outputs");
  out.set_attribute(g + "/outputs", "n_outputs", static_cast<int>(m.outputs.size()));
  for (std::size_t j = 0; j < m.outputs.size(); ++j) {
    const std::string ds = g + "/outputs/" + std::to_string(j);
    write_vector(out, ds, m.outputs[j].weights);
    out.set_attribute(ds, "name", m.outputs[j].name);
    out.set_attribute(ds, "volume_m3", m.outputs[j].volume_m3);
  }
  out.create_group(g + "/source");
  out.set_attribute(g + "/source", "n_sources", static_cast<int>(m.source_reduced.cols()));
  if (m.source_reduced.cols() > 0) write_dense(out, g + "/source/reduced", m.source_reduced);
  if (!m.source_angles_deg.empty())
    out.write(g + "/source/angles_deg", std::span<const double>(m.source_angles_deg));
  const EstimatorData& e = m.estimator;
  const std::string eg = g + "/estimator";
  out.create_group(eg);
  out.set_attribute(eg, "has_gram", e.gram.size() > 0 ? 1 : 0);
  if (e.gram.size() > 0) write_dense(out, eg + "/gram", e.gram);
  if (e.output_dual_norms.size() > 0) write_vector(out, eg + "/output_dual_norms", e.output_dual_norms);
  if (e.interval_interpolation_errors.size() > 0)
    write_vector(out, eg + "/interval_interpolation_errors", e.interval_interpolation_errors);
  out.set_attribute(eg, "n_sources", e.n_sources);
  out.set_attribute(eg, "n_terms", e.n_terms);
  out.set_attribute(eg, "rank", e.rank);
  out.set_attribute(eg, "stability_s", e.stability_s);
  out.set_attribute(eg, "reduced_stability_s", e.reduced_stability_s);
  out.set_attribute(eg, "source_interpolation_error", e.source_interpolation_error);
  out.set_attribute(eg, "source_interpolation_relative", e.source_interpolation_relative);
  out.set_attribute(eg, "reduced_source_interpolation_relative", e.reduced_source_interpolation_relative);
  out.set_attribute(eg, "fluid_dual_norm", e.fluid_dual_norm);
  out.set_attribute(eg, "outflow_dual_norm", e.outflow_dual_norm);
  out.set_attribute(eg, "calibration", e.calibration);
  out.set_attribute(eg, "enriched_calibration", e.enriched_calibration);
  out.set_attribute(eg, "inner_product_length_m", e.inner_product_length_m);
  if (!m.injection) return;
  const InjectionModel& inj = *m.injection;
  if (!inj.dual.empty()) write_adjoint(out, g + "/adjoint", inj.dual);
  if (!inj.handover.empty()) write_adjoint(out, g + "/handover", inj.handover);
  if (!inj.enrichment.empty()) {  // injection_enrichment.hpp
    out.create_group(g + "/enrichment");
    write_sparse(out, g + "/enrichment/effective_mass", inj.enrichment.effective_mass);
    write_sparse(out, g + "/enrichment/stiffness", inj.enrichment.stiffness);
  }
}

OutputAdjoint read_adjoint(const io::Hdf5Reader& in, const std::string& dg, int n) {
  OutputAdjoint d;
  d.names = split(in.attribute_string(dg, "names"), ',');
  d.flow.form = advection_form_from_string(in.attribute_string(dg, "reference_form"), in.path().string() + ": adjoint reference_form");
  d.flow.diffusivity_m2_s = in.attribute_double(dg, "reference_diffusivity_m2_s");
  d.flow.velocity_coefficients = read_attr_doubles(in, dg, "reference_velocity_coefficients", -1);
  d.svd_tolerance = in.attribute_double(dg, "svd_tolerance");
  d.integration_rtol = in.attribute_double(dg, "integration_rtol");
  if (in.has_attribute(dg, "crank_nicolson_substeps"))
    d.crank_nicolson_substeps = static_cast<int>(in.attribute_int64(dg, "crank_nicolson_substeps"));
  d.offline_s = in.attribute_double(dg, "offline_s");
  const int n_out = static_cast<int>(d.names.size());
  const Eigen::VectorXd vol = read_vector(in, dg + "/volumes_m3", n_out);
  d.volumes_m3.assign(vol.data(), vol.data() + vol.size());
  const Eigen::VectorXd times = read_vector(in, dg + "/times_s");
  d.times_s.assign(times.data(), times.data() + times.size());
  d.basis_t = read_dense(in, dg + "/basis_t", -1, n);
  d.coefficients = read_dense(in, dg + "/coefficients", static_cast<int>(d.basis_t.rows()), n_out * d.n_times());
  d.truncation = read_dense(in, dg + "/truncation", n_out, d.n_times());
  if (n_out == 0 || d.n_times() < 1) throw_file_error(in, dg, "empty output adjoint");
  return d;
}

RouteModel read_route(const io::Hdf5Reader& in, Route route, int n) {
  const std::string g = "/routes/" + std::string(to_string(route));
  RouteModel m;
  m.route = route;
  const int r = static_cast<int>(in.attribute_int64(g, "rank"));
  if (r <= 0 || r > n) throw_file_error(in, g, "rank " + std::to_string(r) + " for " + std::to_string(n) + " dofs");
  m.pod.energy_tolerance = in.attribute_double(g, "energy_tolerance");
  m.pod.max_rank = static_cast<int>(in.attribute_int64(g, "max_rank"));
  m.pod.n_prescribed = static_cast<int>(in.attribute_int64(g, "n_prescribed"));
  m.pod.n_snapshots = static_cast<int>(in.attribute_int64(g, "n_snapshots"));
  m.pod.total_energy = in.attribute_double(g, "total_energy");
  m.pod.discarded_energy = in.attribute_double(g, "discarded_energy");
  if (route == Route::injection) m.injection.emplace().radius_m = in.attribute_double(g, "injection_radius_m");
  m.snapshot_files = split(in.attribute_string(g, "snapshot_files"), '\n');
  m.reference.form = advection_form_from_string(in.attribute_string(g, "reference_form"), in.path().string() + ": reference_form");
  m.reference.diffusivity_m2_s = in.attribute_double(g, "reference_diffusivity_m2_s");
  m.reference.velocity_coefficients = read_attr_doubles(in, g, "reference_velocity_coefficients", -1);
  m.cv_outputs = split(in.attribute_string(g, "cv_outputs"), ',');
  TrainedRange& t = m.trained;
  t.n_runs = static_cast<int>(in.attribute_int64(g, "trained_n_runs"));
  const Eigen::VectorXd ts = read_attr_doubles(in, g, "trained_timescale_s", 2);
  const Eigen::VectorXd ld = read_attr_doubles(in, g, "trained_location_deg", 2);
  const Eigen::VectorXd dose = read_attr_doubles(in, g, "trained_dose", 2);
  t.timescale_min_s = ts(0);
  t.timescale_max_s = ts(1);
  t.location_min_deg = ld(0);
  t.location_max_deg = ld(1);
  t.location_min_m = read_attr_doubles(in, g, "trained_location_min_m", 3);
  t.location_max_m = read_attr_doubles(in, g, "trained_location_max_m", 3);
  t.dose_min = dose(0);
  t.dose_max = dose(1);

  m.basis = read_dense(in, g + "/basis", n, r);
  if (in.exists(g + "/singular_values")) m.pod.singular_values = read_vector(in, g + "/singular_values");
  ReducedOperators& red = m.reduced;
  red.mass = read_dense(in, g + "/reduced/mass", r, r);
  red.supg_mass = read_dense(in, g + "/reduced/supg_mass", r, r);
  red.diffusion = read_dense(in, g + "/reduced/diffusion", r, r);
  red.fluid = read_vector(in, g + "/reduced/fluid", r);
  const int T = static_cast<int>(in.attribute_int64(g + "/reduced", "n_velocity_terms"));
  if (T < 0 || T > 64 || static_cast<int>(m.reference.velocity_coefficients.size()) != T)
    throw_file_error(in, g + "/reduced", "inconsistent number of velocity terms");
  for (int i = 0; i < T; ++i) {
    const std::string k = std::string("/").append(std::to_string(i));
    red.advection.push_back(read_dense(in, g + "/reduced/advection" + k, r, r));
    red.supg_advection.push_back(read_dense(in, g + "/reduced/supg_advection" + k, r, r));
    red.divergence.push_back(read_dense(in, g + "/reduced/divergence" + k, r, r));
    red.outflow.push_back(read_vector(in, g + "/reduced/outflow" + k, r));
    red.divergence_functional.push_back(read_vector(in, g + "/reduced/divergence_functional" + k, r));
  }
  const int n_out = static_cast<int>(in.attribute_int64(g + "/outputs", "n_outputs"));
  for (int j = 0; j < n_out; ++j) {
    const std::string ds = g + "/outputs/" + std::to_string(j);
    ReducedOutput o;
    o.weights = read_vector(in, ds, r);
    o.name = in.attribute_string(ds, "name");
    o.volume_m3 = in.attribute_double(ds, "volume_m3");
    m.outputs.push_back(std::move(o));
  }
  const int Ns = static_cast<int>(in.attribute_int64(g + "/source", "n_sources"));
  m.source_reduced = Ns > 0 ? read_dense(in, g + "/source/reduced", r, Ns) : Eigen::MatrixXd(r, 0);
  if (in.exists(g + "/source/angles_deg")) m.source_angles_deg = in.read_double(g + "/source/angles_deg").data;
  if (route == Route::implant && static_cast<int>(m.source_angles_deg.size()) != Ns)
    throw_file_error(in, g + "/source", "implant source grid and reduced sources differ in size");
  if ((route == Route::lens && Ns != 1) || (route == Route::injection && Ns != 0))
    throw_file_error(in, g + "/source", "wrong number of source vectors for the route");
  const std::string eg = g + "/estimator";
  EstimatorData& e = m.estimator;
  e.n_sources = static_cast<int>(in.attribute_int64(eg, "n_sources"));
  e.n_terms = static_cast<int>(in.attribute_int64(eg, "n_terms"));
  e.rank = static_cast<int>(in.attribute_int64(eg, "rank"));
  if (in.attribute_int64(eg, "has_gram") != 0) {
    if (e.rank != r || e.n_sources != Ns || e.n_terms != n_affine_terms(T))
      throw_file_error(in, eg, "estimator sizes do not match the reduced model");
    const int p = Ns + (e.n_terms + 1) * r;
    e.gram = read_dense(in, eg + "/gram", p, p);
  }
  if (in.exists(eg + "/output_dual_norms")) e.output_dual_norms = read_vector(in, eg + "/output_dual_norms", n_out);
  if (in.exists(eg + "/interval_interpolation_errors"))
    e.interval_interpolation_errors = read_vector(in, eg + "/interval_interpolation_errors");
  e.stability_s = in.attribute_double(eg, "stability_s");
  e.reduced_stability_s = in.attribute_double(eg, "reduced_stability_s");
  e.source_interpolation_error = in.attribute_double(eg, "source_interpolation_error");
  e.source_interpolation_relative = in.attribute_double(eg, "source_interpolation_relative");
  e.reduced_source_interpolation_relative = in.attribute_double(eg, "reduced_source_interpolation_relative");
  e.fluid_dual_norm = in.attribute_double(eg, "fluid_dual_norm");
  e.outflow_dual_norm = in.attribute_double(eg, "outflow_dual_norm");
  e.calibration = in.attribute_double(eg, "calibration");
  if (in.has_attribute(eg, "enriched_calibration")) e.enriched_calibration = in.attribute_double(eg, "enriched_calibration");
  e.inner_product_length_m = in.attribute_double(eg, "inner_product_length_m");
  if (!m.injection) return m;
  InjectionModel& inj = *m.injection;
  if (in.exists(g + "/adjoint")) inj.dual = read_adjoint(in, g + "/adjoint", n);
  if (in.exists(g + "/handover")) inj.handover = read_adjoint(in, g + "/handover", n);
  if (in.exists(g + "/enrichment")) {
    inj.enrichment.effective_mass = read_sparse(in, g + "/enrichment/effective_mass");
    inj.enrichment.stiffness = read_sparse(in, g + "/enrichment/stiffness");
    if (inj.enrichment.effective_mass.rows() != n || inj.enrichment.stiffness.rows() != n)
      throw_file_error(in, g + "/enrichment", "matrices of the wrong size");
  }
  return m;
}

}  // namespace

bool ReducedModel::has_route(Route r) const {
  return std::any_of(routes.begin(), routes.end(), [r](const RouteModel& m) { return m.route == r; });
}

const RouteModel& ReducedModel::route(Route r) const {
  for (const RouteModel& m : routes)
    if (m.route == r) return m;
  throw InputError("the reduced model has no " + std::string(to_string(r)) + " route (train it with --routes)");
}

RouteModel& ReducedModel::route(Route r) {
  return const_cast<RouteModel&>(static_cast<const ReducedModel&>(*this).route(r));
}

void ReducedModel::set_route(RouteModel m) {
  for (RouteModel& existing : routes)
    if (existing.route == m.route) {
      existing = std::move(m);
      return;
    }
  routes.push_back(std::move(m));
}

RouteEvaluator ReducedModel::evaluator(Route r) const {
  return RouteEvaluator(route(r), mesh.vertices.empty() ? nullptr : &mesh, &mass);
}

ReducedModel make_reduced_model(const SnapshotStore& store) {
  if (store.n_runs() == 0) throw InputError("reduced model: no snapshot files read");
  ReducedModel m;
  m.mesh_checksum = store.mesh_checksum();
  m.mass = store.mass();
  m.mesh = store.mesh();
  return m;
}

nlohmann::json rom_info(const ReducedModel& model) {
  nlohmann::json j;
  j["format"] = "aqueous-rom";
  j["format_version"] = kRomFormatVersion;
  j["mesh_checksum"] = model.mesh_checksum;
  if (!model.trained_eye_inputs.empty()) j["trained_eye_inputs"] = model.trained_eye_inputs;
  j["n_dofs"] = model.n_dofs();
  for (const RouteModel& m : model.routes) {
    nlohmann::json r;
    const TrainedRange& t = m.trained;
    r["rank"] = m.rank();
    r["n_runs"] = t.n_runs;
    r["n_snapshots"] = m.pod.n_snapshots;
    r["energy_tolerance"] = m.pod.energy_tolerance;
    r["dose_mol"] = {t.dose_min, t.dose_max};
    if (m.route != Route::injection) r["timescale_s"] = {t.timescale_min_s, t.timescale_max_s};
    if (m.route == Route::implant) {
      r["location_deg"] = {t.location_min_deg, t.location_max_deg};
      r["source_grid_deg"] = {m.source_angles_deg.front(), m.source_angles_deg.back()};
      r["source_grid_points"] = m.source_angles_deg.size();
    }
    if (m.route == Route::injection) {
      r["location_min_m"] = {t.location_min_m.x(), t.location_min_m.y(), t.location_min_m.z()};
      r["location_max_m"] = {t.location_max_m.x(), t.location_max_m.y(), t.location_max_m.z()};
      r["injection_radius_m"] = m.injection ? m.injection->radius_m : 0.0;
    }
    r["reference_velocity_coefficients"] = std::vector<double>(
        m.reference.velocity_coefficients.data(),
        m.reference.velocity_coefficients.data() + m.reference.velocity_coefficients.size());
    r["reference_diffusivity_m2_s"] = m.reference.diffusivity_m2_s;
    r["reference_form"] = std::string(to_string(m.reference.form));
    r["estimator"] = {{"stability_s", m.estimator.stability_s},
                      {"inner_product_length_m", m.estimator.inner_product_length_m},
                      {"calibration", m.estimator.calibration},
                      {"enriched_calibration", m.estimator.enriched_calibration},
                      {"source_interpolation_relative", m.estimator.source_interpolation_relative}};
    r["field_enrichment"] = m.injection && !m.injection->enrichment.empty();
    if (m.injection && !m.injection->handover.empty()) {
      const OutputAdjoint& h = m.injection->handover;
      r["handover"] = {{"time_s", h.times_s.back()}, {"rank", h.rank()}, {"offline_s", h.offline_s},
                       {"crank_nicolson_substeps", h.crank_nicolson_substeps}};
    }
    if (m.injection && !m.injection->dual.empty()) {
      const OutputAdjoint& d = m.injection->dual;
      r["output_adjoint"] = {{"outputs", d.names}, {"rank", d.rank()}, {"n_times", d.n_times()},
                             {"t_end_s", d.times_s.back()}, {"svd_tolerance", d.svd_tolerance},
                             {"integration_rtol", d.integration_rtol}, {"offline_s", d.offline_s}};
    }
    r["snapshot_files"] = m.snapshot_files;
    j["routes"][std::string(to_string(m.route))] = r;
  }
  return j;
}

void write_rom_file(const std::filesystem::path& path, const ReducedModel& model) {
  io::Hdf5Writer out(path);
  out.set_attribute("/", "format", "aqueous-rom");
  out.set_attribute("/", "format_version", kRomFormatVersion);
  if (!model.trained_eye_inputs.empty()) {
    std::string lines;
    for (const auto& [k, v] : model.trained_eye_inputs) lines += k + "=" + v + "\n";
    out.set_attribute("/", "trained_eye_inputs", lines);
  }
  out.set_attribute("/", "mesh_checksum", model.mesh_checksum);
  out.set_attribute("/", "n_dofs", model.n_dofs());
  std::vector<std::string> names;
  for (const RouteModel& m : model.routes) {
    if (m.n_dofs() != model.n_dofs())
      throw InputError("ROM file " + path.string() + ": route " + std::string(to_string(m.route)) + " has " +
                       std::to_string(m.n_dofs()) + " dofs, the mass matrix " + std::to_string(model.n_dofs()));
    names.emplace_back(to_string(m.route));
  }
  out.set_attribute("/", "routes", join(names, ','));
  write_sparse(out, "/mass", model.mass);
  if (!model.mesh.vertices.empty()) write_mesh_data(out, "/mesh", model.mesh);
  for (const RouteModel& m : model.routes) write_route(out, m);
  out.commit();
}

ReducedModel read_rom_file(const std::filesystem::path& path, const std::string& expected_checksum,
                           const std::vector<Route>& only_routes) {
  const std::string file = path.string();
  try {
    const io::Hdf5Reader in(path);
    if (!in.has_attribute("/", "format") || in.attribute_string("/", "format") != "aqueous-rom")
      throw_file_error(in, "/", "not a reduced-model file (format attribute is not aqueous-rom)");
    const std::int64_t version = in.attribute_int64("/", "format_version");
    if (version != kRomFormatVersion)
      throw_file_error(in, "/", "format_version " + std::to_string(version) + ", this build reads version " +
                                    std::to_string(kRomFormatVersion) + " (re-run aqueous train)");
    ReducedModel model;
    model.mesh_checksum = in.attribute_string("/", "mesh_checksum");
    if (in.has_attribute("/", "trained_eye_inputs"))
      for (const std::string& line : split(in.attribute_string("/", "trained_eye_inputs"), '\n')) {
        const auto eq = line.find('=');
        if (eq == std::string::npos || eq == 0) throw_file_error(in, "/", "trained_eye_inputs: a line is not key=value");
        model.trained_eye_inputs.emplace(line.substr(0, eq), line.substr(eq + 1));
      }
    if (!expected_checksum.empty() && expected_checksum != model.mesh_checksum)
      throw_file_error(in, "/", "mesh checksum " + model.mesh_checksum + " differs from the current mesh's " +
                                    expected_checksum + " (trained on another mesh)");
    model.mass = read_sparse(in, "/mass");
    const int n = model.n_dofs();
    if (in.attribute_int64("/", "n_dofs") != n || model.mass.cols() != n) throw_file_error(in, "/mass", "size differs from n_dofs");
    if (in.is_group("/mesh")) {
      model.mesh = read_mesh_data(in, "/mesh");
      if (model.mesh.n_vertices() != n) throw_file_error(in, "/mesh", "vertex count differs from n_dofs");
    }
    for (const std::string& name : split(in.attribute_string("/", "routes"), ',')) {
      const Route route = route_from_string(name, file + ": routes");
      if (only_routes.empty() || std::find(only_routes.begin(), only_routes.end(), route) != only_routes.end())
        model.routes.push_back(read_route(in, route, n));
    }
    for (RouteModel& m : model.routes)  // once here, so that every evaluator shares the derived data
      if (m.injection && !m.injection->enrichment.empty()) m.injection->enrichment.prepare(m.basis, model.mass);
    return model;
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(file) != std::string::npos) throw;
    throw InputError("ROM file " + file + ": " + what);
  }
}

}  // namespace aqueous::rom
