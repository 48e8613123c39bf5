// The ROM file rom.h5 (rom/storage/rom_file.hpp): a written model reads back and answers
// queries identically; another mesh, another version, a file of another kind, a
// truncated file, random byte flips and an unwritable path fail with one clear InputError
// naming the file.
#include "aqueous/common/error.hpp"
#include "aqueous/io/hdf5_file.hpp"
#include "aqueous/physics/transport_sources.hpp"
#include "aqueous/rom/offline/pod.hpp"
#include "aqueous/rom/offline/route_training.hpp"
#include "aqueous/rom/storage/rom_file.hpp"
#include "aqueous/rom/offline/transport_adapter.hpp"
#include "expect_input_error.hpp"
#include "rom_test_utils.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <random>

namespace aqueous {
namespace {

using test::expect_input_error_naming;

TEST(RomFile, RoundTripAndBadFiles) {
  const auto dir = test::output_dir("file");
  const test::BoxTransport box(4, 1.0, 0.7, 0.02);
  const rom::FullOrderOperators ops = rom::full_order_operators(*box.op);
  std::mt19937 gen(11);
  std::normal_distribution<double> g;
  Eigen::MatrixXd Phi(ops.n_dofs(), 9);
  for (Eigen::Index i = 0; i < Phi.size(); ++i) Phi.data()[i] = g(gen);
  Phi.col(0).setOnes();
  rom::m_orthonormalise(Phi, ops.mass);
  rom::RouteSources src;
  src.injection_radius_m = 0.2;
  src.lens_distribution = physics::lens_release(*box.op, {box.mesh.boundary_tag("zmax")}, 1.0, 1.0).source.distribution;
  const auto& op = *box.op;
  src.implant_angles_deg = {-20, 0, 20, 40, 60};
  src.implant_distribution = [&op](double angle) {
    physics::Rod rod;
    rod.centre_m = Eigen::Vector3d(0.5 + 0.2 * std::cos(angle * M_PI / 180), 0.5 + 0.2 * std::sin(angle * M_PI / 180), 0.5);
    rod.length_m = 0.3;
    rod.diameter_m = 0.15;
    return physics::implant_release(op, rod, 0.05, 1.0, 1.0).distribution;
  };
  rom::BuildOptions build;
  build.reference = {box.reference_coefficients, box.diffusivity_m2_s, rom::AdvectionForm::conservative};
  rom::OutputFunctional half{"half", ops.mass * Eigen::VectorXd::Ones(ops.n_dofs()) * 0.5, 0.5};
  build.outputs = {half};
  build.cv_outputs = {};
  rom::ReducedModel model;
  model.mesh_checksum = "0123456789abcdef";
  model.mass = ops.mass;
  model.mesh = rom::mesh_data(box.mesh);
  for (rom::Route r : {rom::Route::injection, rom::Route::implant, rom::Route::lens})
    model.set_route(rom::build_route_model(r, Phi, ops, src, build));
  {  // injection outputs from the adjoint at the query times below (output_adjoint.hpp)
    const Eigen::VectorXd fluid = ops.mass * Eigen::VectorXd::Ones(ops.n_dofs());
    model.route(rom::Route::injection).injection->dual =
        rom::compute_output_adjoint(ops, build.reference, {{"fluid", fluid, fluid.sum()}, half}, {0.0, 0.1, 0.5, 1.0});
    rom::RouteModel& inj = model.route(rom::Route::injection);  // field enrichment (injection_enrichment.hpp)
    inj.injection->enrichment = rom::make_injection_enrichment(ops, build.reference);
    inj.estimator.enriched_calibration = 0.25;
  }
  model.route(rom::Route::lens).trained.timescale_min_s = 0.5;
  model.route(rom::Route::lens).snapshot_files = {"a/transport.h5", "b/transport.h5"};
  const auto path = dir / "rom.h5";
  rom::write_rom_file(path, model);
  const rom::ReducedModel back = rom::read_rom_file(path, "0123456789abcdef");
  ASSERT_EQ(back.routes.size(), 3u);
  EXPECT_EQ(back.route(rom::Route::lens).snapshot_files, model.route(rom::Route::lens).snapshot_files);
  EXPECT_DOUBLE_EQ(back.route(rom::Route::lens).trained.timescale_min_s, 0.5);
  EXPECT_EQ(back.mesh.n_cells(), model.mesh.n_cells());
  const nlohmann::json info = rom::rom_info(back);
  EXPECT_DOUBLE_EQ(info["routes"]["lens"]["timescale_s"][0].get<double>(), 0.5);
  EXPECT_EQ(info["routes"]["implant"]["source_grid_points"].get<int>(), 5);
  EXPECT_EQ(info["routes"]["injection"]["output_adjoint"]["rank"].get<int>(), model.route(rom::Route::injection).injection->dual.rank());
  EXPECT_FALSE(info["routes"]["implant"].contains("output_adjoint"));
  EXPECT_TRUE(info["routes"]["injection"]["field_enrichment"].get<bool>());
  EXPECT_DOUBLE_EQ(back.route(rom::Route::injection).estimator.enriched_calibration, 0.25);
  for (rom::Route r : {rom::Route::injection, rom::Route::implant, rom::Route::lens}) {
    rom::RouteEvaluator a = model.evaluator(r), b = back.evaluator(r);
    rom::Query q;
    q.timescale_s = 0.4;
    q.location_deg = 13.0;
    q.location_m = Eigen::Vector3d(0.4, 0.5, 0.5);
    q.times_s = {0.0, 0.1, 0.5, 1.0};
    q.enrich_field = true;
    const rom::QueryResult x = a.evaluate(q), y = b.evaluate(q);
    EXPECT_EQ(x.enriched, r == rom::Route::injection);
    EXPECT_EQ(y.enriched, x.enriched);
    EXPECT_EQ(x.adjoint_outputs, r == rom::Route::injection);
    EXPECT_EQ(y.adjoint_outputs, x.adjoint_outputs);
    for (std::size_t n = 0; n < q.times_s.size(); ++n) {
      EXPECT_DOUBLE_EQ(x.retention[n], y.retention[n]);
      EXPECT_DOUBLE_EQ(x.cleared[n], y.cleared[n]);
      EXPECT_DOUBLE_EQ(x.outputs[0].mean[n], y.outputs[0].mean[n]);
      EXPECT_DOUBLE_EQ(x.field_error[n], y.field_error[n]);
    }
  }
  // implant angle outside the source grid: refused
  rom::RouteEvaluator imp = back.evaluator(rom::Route::implant);
  rom::Query q;
  q.timescale_s = 1.0;
  q.location_deg = -40.0;
  q.times_s = {0.0, 1.0};
  EXPECT_THROW(imp.evaluate(q), InputError);
  q.location_deg = 10.0;
  q.timescale_s = -1.0;
  EXPECT_THROW(imp.evaluate(q), InputError);

  // another mesh
  expect_input_error_naming([&] { rom::read_rom_file(path, "fedcba9876543210"); }, "rom.h5", "another mesh");
  // another version
  {
    io::Hdf5Writer w(dir / "v2.h5");
    w.set_attribute("/", "format", "aqueous-rom");
    w.set_attribute("/", "format_version", 2);
    w.commit();
  }
  expect_input_error_naming([&] { rom::read_rom_file(dir / "v2.h5"); }, "v2.h5", "another version");
  // a snapshot file is not a ROM file
  test::SyntheticRun run;
  const auto snap = test::write_snapshot_file(dir, "snap", box.mesh, ops.mass, run, {0.0, 1.0},
                                              Eigen::MatrixXd::Zero(ops.n_dofs(), 2));
  expect_input_error_naming([&] { rom::read_rom_file(snap); }, "snap.h5", "another kind of file");
  // truncated
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(dir / "truncated.h5", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  expect_input_error_naming([&] { rom::read_rom_file(dir / "truncated.h5"); }, "truncated.h5", "truncated file");
  // one flipped byte in a dataset's values (the doubled source): refused naming the dataset
  const std::string bytes = [&] {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  {
    const std::vector<double> reduced = io::Hdf5Reader(path).read_double("/routes/implant/source/reduced").data;
    const std::size_t at = bytes.find(std::string(reinterpret_cast<const char*>(reduced.data()), reduced.size() * 8));
    ASSERT_NE(at, std::string::npos);
    std::string flipped = bytes;
    flipped[at + 8 * (reduced.size() / 2) + 6] ^= 0x01;  // a relative change of ~1e-3 in one value
    std::ofstream(dir / "flipped.h5", std::ios::binary) << flipped;
    expect_input_error_naming([&] { rom::read_rom_file(dir / "flipped.h5"); }, "/routes/implant/source/reduced",
                              "a flipped byte in a dataset");
    EXPECT_NO_THROW(rom::read_rom_file(dir / "flipped.h5", "", {rom::Route::lens}));  // the lens route is intact
  }
  // random byte flips anywhere in the file (values, HDF5 metadata, the superblock): each mutant
  // reads back or is refused with an InputError; nothing crashes, nothing else escapes
  {
    std::mt19937_64 flips(5);
    int refused = 0, read = 0;
    for (int mutant = 0; mutant < 200; ++mutant) {
      std::string m = bytes;
      const int n_flips = 1 + static_cast<int>(flips() % 8);
      for (int k = 0; k < n_flips; ++k) m[flips() % m.size()] ^= static_cast<char>(1u << (flips() % 8));
      std::ofstream(dir / "mutant.h5", std::ios::binary | std::ios::trunc) << m;
      try {
        rom::read_rom_file(dir / "mutant.h5");
        ++read;
      } catch (const InputError&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "mutant " << mutant << ": not an InputError: " << e.what();
      }
    }
    EXPECT_GT(refused, 100) << read << " of 200 mutants read back";
  }
  // unwritable: nothing appears
  EXPECT_THROW(rom::write_rom_file(dir / "missing_folder" / "rom.h5", model), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing_folder" / "rom.h5"));
}

}  // namespace
}  // namespace aqueous
