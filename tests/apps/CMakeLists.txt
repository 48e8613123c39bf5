# Smoke tests of the `aqueous` executable: the sample runs shown in --help (on
# the tiny mesh) and the one-line / exit-code-2 contract for bad input.
set(AQ $<TARGET_FILE:aqueous>)
set(SMOKE ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)

add_test(NAME app.help COMMAND ${AQ} --help)
foreach(cmd run mesh heat)
  add_test(NAME app.${cmd}.help COMMAND ${AQ} ${cmd} --help)
endforeach()
add_test(NAME app.bench.mesh.help COMMAND ${AQ} bench mesh --help)
add_test(NAME app.bench.flow.help COMMAND ${AQ} bench flow --help)
add_test(NAME app.bench.flow.tiny COMMAND ${AQ} bench flow --presets tiny --out ${SMOKE}/bench-flow)
add_test(NAME app.bad.bench_flow_preset COMMAND ${EXPECT} 2 "nope" "${SMOKE}/bench-flow-bad/*" --
         ${AQ} bench flow --presets tiny,nope --out ${SMOKE}/bench-flow-bad)

add_test(NAME app.run.tiny COMMAND ${AQ} run --config paper --preset tiny --quiet --out ${SMOKE}/run-tiny)
add_test(NAME app.heat.physiological.tiny
         COMMAND ${AQ} heat --config physiological --preset tiny --quiet --out ${SMOKE}/heat-tiny)
add_test(NAME app.mesh.implant.tiny
         COMMAND ${AQ} mesh --config paper --preset tiny --set implant.enabled=true --quiet --out ${SMOKE}/mesh-implant)
add_test(NAME app.figures.run.tiny COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/figures.py ${SMOKE}/run-tiny)
set_tests_properties(app.figures.run.tiny PROPERTIES DEPENDS app.run.tiny)

# Bad input: one line naming the key/path, exit code 2, nothing written.
add_test(NAME app.bad.unknown_key COMMAND ${EXPECT} 2 "geometry.pupil_radiu_mm" "${SMOKE}/bad1/*" --
         ${AQ} mesh --preset tiny --set geometry.pupil_radiu_mm=2 --out ${SMOKE}/bad1)
add_test(NAME app.bad.pupil_too_large COMMAND ${EXPECT} 2 "geometry.pupil_radius_mm" "${SMOKE}/bad2/mesh.msh*" --
         ${AQ} mesh --preset tiny --set geometry.pupil_radius_mm=6 --out ${SMOKE}/bad2)
add_test(NAME app.bad.negative_length COMMAND ${EXPECT} 2 "geometry.iris_thickness_mm" "${SMOKE}/bad3/*" --
         ${AQ} mesh --preset tiny --set geometry.iris_thickness_mm=-1 --out ${SMOKE}/bad3)
add_test(NAME app.bad.wrong_type COMMAND ${EXPECT} 2 "a number" "${SMOKE}/bad4/*" --
         ${AQ} mesh --preset tiny --set geometry.lens_radius_mm=big --out ${SMOKE}/bad4)
add_test(NAME app.bad.missing_config COMMAND ${EXPECT} 2 "no_such.toml" "${SMOKE}/bad5/*" --
         ${AQ} mesh --config no_such.toml --out ${SMOKE}/bad5)
add_test(NAME app.bad.unknown_preset COMMAND ${EXPECT} 2 "huge" "${SMOKE}/bad6/mesh.msh*" --
         ${AQ} mesh --preset huge --out ${SMOKE}/bad6)
add_test(NAME app.bad.implant_too_long COMMAND ${EXPECT} 2 "implant" "${SMOKE}/bad7/mesh.msh*" --
         ${AQ} mesh --preset tiny --set implant.enabled=true --set implant.length_mm=9 --out ${SMOKE}/bad7)
add_test(NAME app.bad.unwritable_out COMMAND ${EXPECT} 2 "/proc/aqueous-out" - --
         ${AQ} mesh --preset tiny --out /proc/aqueous-out)
add_test(NAME app.bad.unknown_option COMMAND ${EXPECT} 2 - - -- ${AQ} mesh --bogus)

# Flow: sample run, and bad flow input.
add_test(NAME app.flow.help COMMAND ${AQ} flow --help)
add_test(NAME app.flow.supine.tiny
         COMMAND ${AQ} flow --config paper --preset tiny --posture supine --quiet --out ${SMOKE}/flow-tiny)
add_test(NAME app.bad.zero_viscosity COMMAND ${EXPECT} 2 "fluid.viscosity_Pa_s" "${SMOKE}/bad8/*" --
         ${AQ} flow --preset tiny --set fluid.viscosity_Pa_s=0 --out ${SMOKE}/bad8)
add_test(NAME app.bad.negative_permeability COMMAND ${EXPECT} 2 "fluid.tm_permeability_m2" "${SMOKE}/bad9/*" --
         ${AQ} flow --preset tiny --set fluid.tm_permeability_m2=-1e-16 --out ${SMOKE}/bad9)
add_test(NAME app.bad.zero_inflow COMMAND ${EXPECT} 2 "fluid.inflow_ul_min" "${SMOKE}/bad10/*" --
         ${AQ} flow --preset tiny --set fluid.inflow_ul_min=0 --out ${SMOKE}/bad10)
add_test(NAME app.bad.zero_gravity_vector COMMAND ${EXPECT} 2 "fluid.posture" "${SMOKE}/bad11/*" --
         ${AQ} flow --preset tiny --posture 0,0,0 --out ${SMOKE}/bad11)

# Mesh-independence study: help, the tiny sample run, a bad preset.
add_test(NAME app.mesh-study.help COMMAND ${AQ} mesh-study --help)
add_test(NAME app.mesh-study.tiny
         COMMAND ${AQ} mesh-study --config paper --presets tiny --quiet --out ${SMOKE}/mesh-study-tiny)
add_test(NAME app.bad.mesh_study_preset COMMAND ${EXPECT} 2 "huge" "${SMOKE}/bad-ms/*" --
         ${AQ} mesh-study --presets tiny,huge --out ${SMOKE}/bad-ms)

# The solver choice: a bad numerics.flow_solver, and PETSc options PETSc rejects.
add_test(NAME app.bad.flow_solver COMMAND ${EXPECT} 2 "numerics.flow_solver" "${SMOKE}/bad-fs1/*" --
         ${AQ} flow --preset tiny --set numerics.flow_solver=\"fast\" --out ${SMOKE}/bad-fs1)
add_test(NAME app.bad.petsc_options COMMAND ${EXPECT} 2 "no_such_pc" "${SMOKE}/bad-fs2/flow*" --
         ${AQ} flow --preset tiny --set numerics.flow_solver=\"iterative\"
                 --set "numerics.flow_petsc_options=\"-ksp_type cg -pc_type no_such_pc\"" --quiet --out ${SMOKE}/bad-fs2)
# Flow fidelity checks: heat advection and TM calibration on tiny, their numbers,
# and bad input (EVP not below the IOP, zero heat capacity).
add_test(NAME app.flow.checks.tiny
         COMMAND ${AQ} flow --config paper --preset tiny --heat-advection --calibrate-tm --quiet
                 --out ${SMOKE}/flow-checks)
add_test(NAME app.flow.checks.numbers
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_flow_checks.py ${SMOKE}/flow-checks)
set_tests_properties(app.flow.checks.numbers PROPERTIES DEPENDS app.flow.checks.tiny)
add_test(NAME app.bad.evp_above_iop COMMAND ${EXPECT} 2 "fluid.episcleral_venous_pressure_mmHg" "${SMOKE}/bad12/*" --
         ${AQ} flow --preset tiny --calibrate-tm --set fluid.episcleral_venous_pressure_mmHg=30 --out ${SMOKE}/bad12)
add_test(NAME app.bad.zero_heat_capacity COMMAND ${EXPECT} 2 "thermal.heat_capacity_J_kg_K" "${SMOKE}/bad13/*" --
         ${AQ} flow --preset tiny --heat-advection --set thermal.heat_capacity_J_kg_K=0 --out ${SMOKE}/bad13)

# Transport: the three routes on tiny (21 output times) through one mesh + flow cache,
# the file contract and mass balance, a cached re-run, compare-routes and its figures, bad input.
set(TRANSPORT_ENV "AQUEOUS_CACHE=${SMOKE}/cache")
set(FEW --preset tiny --quiet --set transport.n_times=21)
foreach(cmd transport compare-routes)
  add_test(NAME app.${cmd}.help COMMAND ${AQ} ${cmd} --help)
endforeach()
foreach(route injection implant lens)
  add_test(NAME app.transport.${route}.tiny COMMAND ${AQ} transport ${FEW} --route ${route} --out ${SMOKE}/tr-${route})
  add_test(NAME app.transport.${route}.numbers
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_transport.py ${SMOKE}/tr-${route})
  set_tests_properties(app.transport.${route}.numbers PROPERTIES DEPENDS app.transport.${route}.tiny)
  set_tests_properties(app.transport.${route}.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
endforeach()
add_test(NAME app.transport.cached.tiny
         COMMAND ${AQ} transport ${FEW} --route injection --out ${SMOKE}/tr-injection-again)
set_tests_properties(app.transport.cached.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} DEPENDS app.transport.injection.tiny)
add_test(NAME app.transport.cached.numbers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_transport.py ${SMOKE}/tr-injection ${SMOKE}/tr-injection-again)
set_tests_properties(app.transport.cached.numbers PROPERTIES DEPENDS "app.transport.cached.tiny;app.transport.injection.tiny")
add_test(NAME app.transport.explicit_flow.tiny
         COMMAND ${AQ} transport ${FEW} --route lens --mesh ${SMOKE}/flow-tiny/mesh.msh --flow ${SMOKE}/flow-tiny/flow.h5
                 --out ${SMOKE}/tr-explicit)
set_tests_properties(app.transport.explicit_flow.tiny PROPERTIES DEPENDS app.flow.supine.tiny)
add_test(NAME app.compare-routes.tiny COMMAND ${AQ} compare-routes ${FEW} --out ${SMOKE}/routes)
set_tests_properties(app.compare-routes.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)

set(TR ${AQ} transport --preset tiny --quiet --set transport.n_times=5)
add_test(NAME app.bad.negative_dose COMMAND ${EXPECT} 2 "drug.dose_ug" "${SMOKE}/bad-tr1/*" --
         ${TR} --route injection --set drug.dose_ug=-1 --out ${SMOKE}/bad-tr1)
add_test(NAME app.bad.negative_timescale COMMAND ${EXPECT} 2 "--timescale-s" "${SMOKE}/bad-tr2/*" --
         ${TR} --route implant --timescale-s -5 --out ${SMOKE}/bad-tr2)
add_test(NAME app.bad.negative_radius COMMAND ${EXPECT} 2 "transport.injection_radius_mm" "${SMOKE}/bad-tr3/*" --
         ${TR} --route injection --set transport.injection_radius_mm=-0.1 --out ${SMOKE}/bad-tr3)
add_test(NAME app.bad.point_outside_fluid COMMAND ${EXPECT} 2 "outside the fluid" "${SMOKE}/bad-tr4/transport*" --
         ${TR} --route injection --location 0,0,5 --out ${SMOKE}/bad-tr4)
add_test(NAME app.bad.point_not_in_ac COMMAND ${EXPECT} 2 "not in the anterior chamber" "${SMOKE}/bad-tr5/transport*" --
         ${TR} --route injection --location 3.5,0,-0.53 --out ${SMOKE}/bad-tr5)
add_test(NAME app.bad.implant_overlaps_wall COMMAND ${EXPECT} 2 "implant" "${SMOKE}/bad-tr6/transport*" --
         ${TR} --route implant --set implant.diameter_mm=1.0 --out ${SMOKE}/bad-tr6)
add_test(NAME app.bad.flow_of_another_mesh COMMAND ${EXPECT} 2 "another mesh" "${SMOKE}/bad-tr7/*" --
         ${TR} --route lens --mesh ${SMOKE}/mesh-implant/mesh.msh --flow ${SMOKE}/flow-tiny/flow.h5 --out ${SMOKE}/bad-tr7)
add_test(NAME app.bad.bad_location COMMAND ${EXPECT} 2 "--location" "${SMOKE}/bad-tr8/*" --
         ${TR} --route implant --location north --out ${SMOKE}/bad-tr8)
add_test(NAME app.bad.unknown_route COMMAND ${EXPECT} 2 "--route" "${SMOKE}/bad-tr9/*" --
         ${TR} --route eyedrop --out ${SMOKE}/bad-tr9)
set_tests_properties(app.bad.flow_of_another_mesh PROPERTIES DEPENDS "app.flow.supine.tiny;app.mesh.implant.tiny")
foreach(t point_outside_fluid point_not_in_ac implant_overlaps_wall)
  set_tests_properties(app.bad.${t} PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
endforeach()

# Reduced models on tiny: train (restartable run folders), query, --info, verify, explore,
# and bad input (ROM of another mesh, corrupt file, timescale outside the hard range, bad grid).
set(ROM ${SMOKE}/rom/rom.h5)
# (a small uncalibrated model: check_rom.py's bounds are for it; the defaults are for coarse)
set(ROM_TRAIN --preset tiny --quiet --set transport.n_times=41 --routes implant,lens --max-runs 4 --tol 0.02
              --pod-tol 1e-6 --calibrate 0 --n-timescales 3 --n-angles 4 --implant-grid-step-deg 5
              --implant-location-deg -30:30)
foreach(cmd train query verify explore)
  add_test(NAME app.${cmd}.help COMMAND ${AQ} ${cmd} --help)
endforeach()
add_test(NAME app.train.tiny COMMAND ${AQ} train ${ROM_TRAIN} --out ${ROM})
add_test(NAME app.train.restart.tiny COMMAND ${AQ} train ${ROM_TRAIN} --out ${SMOKE}/rom/rom-again.h5 --work ${ROM}.runs)
add_test(NAME app.query.info COMMAND ${AQ} query --rom ${ROM} --info)
add_test(NAME app.query.implant.tiny
         COMMAND ${AQ} query --rom ${ROM} --preset tiny --set transport.n_times=41 --route implant --timescale-s 5e6
                 --location 12.5 --fields --out ${SMOKE}/rom-query)
add_test(NAME app.query.implant.outputs_only.tiny
         COMMAND ${AQ} query --rom ${ROM} --preset tiny --set transport.n_times=41 --route implant --timescale-s 5e6
                 --location 12.5 --outputs-only --out ${SMOKE}/rom-query-outputs)
add_test(NAME app.verify.tiny
         COMMAND ${AQ} verify --rom ${ROM} --preset tiny --quiet --set transport.n_times=41 --samples 2 --out ${SMOKE}/rom-verify)
add_test(NAME app.explore.tiny
         COMMAND ${AQ} explore --rom ${ROM} --preset tiny --set transport.n_times=41 --route implant
                 --grid "timescale_s=1e6:1e8:6:log,location=-30:30:5" --out ${SMOKE}/rom-explore)
add_test(NAME app.bench.rom.help COMMAND ${AQ} bench rom --help)
add_test(NAME app.bench.rom.tiny
         COMMAND ${AQ} bench rom --rom ${ROM} --preset tiny --set transport.n_times=41 --queries 5 --out ${SMOKE}/rom-bench)
add_test(NAME app.rom.numbers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_rom.py ${SMOKE})
set_tests_properties(app.train.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
set_tests_properties(app.train.restart.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} DEPENDS app.train.tiny)
set_tests_properties(app.verify.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} DEPENDS app.train.tiny)
foreach(t app.query.info app.query.implant.tiny app.query.implant.outputs_only.tiny app.explore.tiny app.bench.rom.tiny)
  set_tests_properties(${t} PROPERTIES DEPENDS app.train.tiny)
endforeach()
set_tests_properties(app.rom.numbers PROPERTIES
                     DEPENDS "app.train.restart.tiny;app.query.implant.tiny;app.query.implant.outputs_only.tiny;app.verify.tiny;app.explore.tiny;app.bench.rom.tiny")

file(WRITE ${SMOKE}/not-a-rom.h5 "this is not an HDF5 file\n")
add_test(NAME app.bad.corrupt_rom COMMAND ${EXPECT} 2 "not-a-rom.h5" "${SMOKE}/bad-rom1/*" --
         ${AQ} query --rom ${SMOKE}/not-a-rom.h5 --route implant --out ${SMOKE}/bad-rom1)
add_test(NAME app.bad.rom_other_mesh COMMAND ${EXPECT} 2 "mesh" "${SMOKE}/bad-rom2/*" --
         ${AQ} verify --rom ${ROM} --preset tiny --quiet --set geometry.pupil_radius_mm=2.0 --samples 1 --out ${SMOKE}/bad-rom2)
add_test(NAME app.bad.rom_hard_range COMMAND ${EXPECT} 2 "--timescale-s" "${SMOKE}/bad-rom3/*" --
         ${AQ} query --rom ${ROM} --preset tiny --route implant --timescale-s 1e12 --out ${SMOKE}/bad-rom3)
add_test(NAME app.bad.rom_route_missing COMMAND ${EXPECT} 2 "injection" "${SMOKE}/bad-rom4/*" --
         ${AQ} query --rom ${ROM} --preset tiny --route injection --out ${SMOKE}/bad-rom4)
add_test(NAME app.bad.explore_grid COMMAND ${EXPECT} 2 "--grid" "${SMOKE}/bad-rom5/*" --
         ${AQ} explore --rom ${ROM} --route implant --grid "location=-30:30" --out ${SMOKE}/bad-rom5)
add_test(NAME app.bad.rom_angle_outside COMMAND ${EXPECT} 2 "location" "${SMOKE}/bad-rom6/*" --
         ${AQ} query --rom ${ROM} --preset tiny --route implant --location 170 --out ${SMOKE}/bad-rom6)
add_test(NAME app.bad.rom_fields_outputs_only COMMAND ${EXPECT} 2 "--outputs-only" "${SMOKE}/bad-rom7/*" --
         ${AQ} query --rom ${ROM} --preset tiny --route implant --timescale-s 5e6 --location 0 --fields --outputs-only
                 --out ${SMOKE}/bad-rom7)
foreach(t rom_other_mesh rom_hard_range rom_route_missing explore_grid rom_angle_outside rom_fields_outputs_only)
  set_tests_properties(app.bad.${t} PROPERTIES DEPENDS app.train.tiny ENVIRONMENT ${TRANSPORT_ENV})
endforeach()

# Input that used to be taken silently (a -1 timescale as "not given", 720 deg as 0 deg, a dose
# beyond double range, duplicate or fractional grid axes, a NaN target) and settings that
# used to fail only after the full-order runs: one line, exit 2, nothing left behind.
add_test(NAME app.bad.timescale_negative COMMAND ${EXPECT} 2 "--timescale-s" "${SMOKE}/rel1/*" --
         ${AQ} transport --preset tiny --route implant --timescale-s -1 --out ${SMOKE}/rel1)
add_test(NAME app.bad.injection_timescale COMMAND ${EXPECT} 2 "no release timescale" "${SMOKE}/rel2/*" --
         ${AQ} transport --preset tiny --route injection --timescale-s -1 --out ${SMOKE}/rel2)
add_test(NAME app.bad.implant_angle_turn COMMAND ${EXPECT} 2 "[-180, 180]" "${SMOKE}/rel3/*" --
         ${AQ} transport --preset tiny --route implant --location 720 --out ${SMOKE}/rel3)
add_test(NAME app.bad.dose_overflow COMMAND ${EXPECT} 2 "beyond the range of double" "${SMOKE}/rel4/*" --
         ${AQ} transport --preset tiny --quiet --route injection --set drug.dose_ug=1e308 --out ${SMOKE}/rel4)
add_test(NAME app.bad.query_timescale_negative COMMAND ${EXPECT} 2 "--timescale-s" "${SMOKE}/rel5/*" --
         ${AQ} query --rom ${ROM} --preset tiny --route implant --timescale-s -1 --out ${SMOKE}/rel5)
add_test(NAME app.bad.explore_axis_twice COMMAND ${EXPECT} 2 "given twice" "${SMOKE}/rel6/*" --
         ${AQ} explore --rom ${ROM} --route implant --grid "location=-30:30:3,location=-30:30:3" --out ${SMOKE}/rel6)
add_test(NAME app.bad.explore_fractional_n COMMAND ${EXPECT} 2 "whole number" "${SMOKE}/rel7/*" --
         ${AQ} explore --rom ${ROM} --route implant --grid "timescale_s=1e6:1e8:2.5" --out ${SMOKE}/rel7)
add_test(NAME app.bad.explore_target_nan COMMAND ${EXPECT} 2 "--target-ng-ml" "${SMOKE}/rel8/*" --
         ${AQ} explore --rom ${ROM} --route implant --grid "location=-30:30:3" --target-ng-ml nan --out ${SMOKE}/rel8)
add_test(NAME app.bad.train_out_folder COMMAND ${EXPECT} 2 "is a folder" "${SMOKE}/rel9/rom.h5*" --
         ${AQ} train ${ROM_TRAIN} --out ${SMOKE})
add_test(NAME app.bad.train_angle_range COMMAND ${EXPECT} 2 "--implant-location-deg" "${SMOKE}/rel10*" --
         ${AQ} train --preset tiny --routes implant --implant-location-deg=-720:720 --out ${SMOKE}/rel10.h5)
add_test(NAME app.bad.end_time_overflow COMMAND ${EXPECT} 2 "transport.t_star_end" "${SMOKE}/rel11/transport*" --
         ${AQ} transport --preset tiny --quiet --route implant --timescale-s 1e308 --out ${SMOKE}/rel11)
foreach(point iris:-3,0,0 apex:0,0,2.63 pupil:0,0,-0.2)
  string(REPLACE ":" ";" pair ${point})
  list(GET pair 0 where)
  list(GET pair 1 xyz)
  add_test(NAME app.bad.injection_on_${where} COMMAND ${EXPECT} 2 "reaches out of the anterior chamber" "${SMOKE}/rel-${where}/transport*" --
           ${AQ} transport --preset tiny --quiet --route injection --location=${xyz} --out ${SMOKE}/rel-${where})
  set_tests_properties(app.bad.injection_on_${where} PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
endforeach()
foreach(t timescale_negative injection_timescale implant_angle_turn dose_overflow train_out_folder train_angle_range
        end_time_overflow)
  set_tests_properties(app.bad.${t} PROPERTIES ENVIRONMENT ${TRANSPORT_ENV})
endforeach()
# --info evaluates nothing: a query option beside it is refused, not ignored; a command-line
# parse error is one line too; a key given twice with two values is refused
add_test(NAME app.bad.query_info_with_route COMMAND ${EXPECT} 2 "excludes --info" "${SMOKE}/rel12/*" --
         ${AQ} query --rom ${ROM} --route implant --info --out ${SMOKE}/rel12)
add_test(NAME app.bad.parse_error_one_line COMMAND ${EXPECT} 2 "(see 'aqueous query --help')" - --
         ${AQ} query --rom ${ROM} --route implant --timescale-s abc)
add_test(NAME app.bad.preset_given_twice COMMAND ${EXPECT} 2 "'mesh.preset' given twice" "${SMOKE}/rel13/*" --
         ${AQ} query --rom ${ROM} --preset tiny --set mesh.preset=coarse --route implant --timescale-s 5e6
         --location 10 --out ${SMOKE}/rel13)
foreach(t query_timescale_negative explore_axis_twice explore_fractional_n explore_target_nan query_info_with_route
        parse_error_one_line preset_given_twice)
  set_tests_properties(app.bad.${t} PROPERTIES DEPENDS app.train.tiny ENVIRONMENT ${TRANSPORT_ENV})
endforeach()

# SIGINT / SIGTERM: exit 130 / 143, one line, no temporary left (output folder, cold cache);
# a dead process's temporaries are removed by the next run.
add_test(NAME app.signals COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_signals.sh ${AQ} ${SMOKE}/signals)

# Damaged cache entries rebuilt with one warning; damaged flow / ROM files refused naming the
# dataset; two runs on one cold cache entry (the second waits) and on one output folder (the
# second is refused); a query for another geometry or preset than its model's refused.
add_test(NAME app.reliability COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_reliability.sh ${AQ} ${SMOKE}/reliability ${ROM})
set_tests_properties(app.reliability PROPERTIES DEPENDS app.train.tiny)

# Seeded random mutations of valid command lines (query, explore, --info, a tiny transport):
# exit 0, or exit 2 with one printable line; no crash, hang or leftover temporary.
add_test(NAME app.fuzz.cli COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_cli.py ${AQ} ${ROM}
                                   ${SMOKE}/fuzz-cli --cases 100)
set_tests_properties(app.fuzz.cli PROPERTIES DEPENDS app.train.tiny ENVIRONMENT ${TRANSPORT_ENV})

# The installed package: cmake --install into a temporary prefix, examples/cpp built
# against it with find_package(aqueous), its query equal to the CLI's.
add_test(NAME app.install.example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ROM} ${SMOKE}/install)
set_tests_properties(app.install.example PROPERTIES DEPENDS app.train.tiny)

# Particles: the three routes on tiny (400 particles, 21 output times), the file contract
# and count conservation, the benchmark on tiny, bad input.
add_test(NAME app.particles.help COMMAND ${AQ} particles --help)
add_test(NAME app.bench.particles.help COMMAND ${AQ} bench particles --help)
foreach(route injection implant lens)
  add_test(NAME app.particles.${route}.tiny COMMAND ${AQ} particles ${FEW} --route ${route} --n 400 --out ${SMOKE}/pa-${route})
  add_test(NAME app.particles.${route}.numbers
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_particles.py ${SMOKE}/pa-${route})
  set_tests_properties(app.particles.${route}.numbers PROPERTIES DEPENDS app.particles.${route}.tiny)
  set_tests_properties(app.particles.${route}.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
endforeach()
add_test(NAME app.bench.particles.tiny
         COMMAND ${AQ} bench particles --preset tiny --set transport.n_times=11 --n 200 --routes injection,lens
                 --out ${SMOKE}/bench-particles)
set_tests_properties(app.bench.particles.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
add_test(NAME app.compare-routes.particles.tiny
         COMMAND ${AQ} compare-routes ${FEW} --particles 300 --threads 2 --out ${SMOKE}/routes-particles)
add_test(NAME app.compare-routes.particles.numbers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compare_particles.py ${SMOKE}/routes-particles 300)
set_tests_properties(app.compare-routes.particles.tiny PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
set_tests_properties(app.compare-routes.particles.numbers PROPERTIES DEPENDS app.compare-routes.particles.tiny)
add_test(NAME app.bad.compare_routes_particles COMMAND ${EXPECT} 2 "--particles" "${SMOKE}/bad-cr1/*" --
         ${AQ} compare-routes --preset tiny --quiet --particles 0 --out ${SMOKE}/bad-cr1)
add_test(NAME app.bad.compare_routes_walls COMMAND ${EXPECT} 2 "--walls" "${SMOKE}/bad-cr2/*" --
         ${AQ} compare-routes --preset tiny --quiet --particles 10 --walls glue --out ${SMOKE}/bad-cr2)
set(PA ${AQ} particles --preset tiny --quiet --set transport.n_times=5)
add_test(NAME app.bad.particles_n COMMAND ${EXPECT} 2 "--n" "${SMOKE}/bad-pa1/*" -- ${PA} --route injection --n 0 --out ${SMOKE}/bad-pa1)
add_test(NAME app.bad.particles_walls COMMAND ${EXPECT} 2 "--walls" "${SMOKE}/bad-pa2/*" --
         ${PA} --route lens --walls glue --out ${SMOKE}/bad-pa2)
add_test(NAME app.bad.particles_diameter COMMAND ${EXPECT} 2 "particles.diameter_nm" "${SMOKE}/bad-pa3/*" --
         ${PA} --route lens --set particles.diameter_nm=-200 --out ${SMOKE}/bad-pa3)
add_test(NAME app.bad.particles_density COMMAND ${EXPECT} 2 "particles.density_g_cm3" "${SMOKE}/bad-pa4/*" --
         ${PA} --route lens --set particles.density_g_cm3=0 --out ${SMOKE}/bad-pa4)
add_test(NAME app.bad.particles_point_not_in_ac COMMAND ${EXPECT} 2 "the injection point is outside the fluid" "${SMOKE}/bad-pa5/particle*" --
         ${PA} --route injection --location 0,0,5 --out ${SMOKE}/bad-pa5)
set_tests_properties(app.bad.particles_point_not_in_ac PROPERTIES ENVIRONMENT ${TRANSPORT_ENV} RESOURCE_LOCK eye_cache)
# Saccade (eqs. 8-10): a short 6 deg run on tiny (20 steps per leg), and bad input.
add_test(NAME app.saccade.help COMMAND ${AQ} saccade --help)
add_test(NAME app.saccade.tiny COMMAND ${AQ} saccade --config paper --preset tiny --amplitude-deg 6 --steps-per-leg 20
         --quiet --out ${SMOKE}/saccade-tiny)
add_test(NAME app.bad.saccade_amplitude COMMAND ${EXPECT} 2 "--amplitude-deg" "${SMOKE}/saccade-bad1/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 95 --out ${SMOKE}/saccade-bad1)
add_test(NAME app.bad.saccade_duration COMMAND ${EXPECT} 2 "--duration-ms" "${SMOKE}/saccade-bad2/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --duration-ms -5 --out ${SMOKE}/saccade-bad2)
# Figure 6: the implant drug through a 50 deg saccade (20 steps per leg) against the steady flow.
add_test(NAME app.saccade.transport.tiny COMMAND ${AQ} saccade --config paper --preset tiny --amplitude-deg 50
         --steps-per-leg 20 --transport implant --quiet --out ${SMOKE}/saccade-transport)
add_test(NAME app.saccade.transport.numbers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_saccade.py ${SMOKE}/saccade-transport)
set_tests_properties(app.saccade.transport.numbers PROPERTIES DEPENDS app.saccade.transport.tiny)
add_test(NAME app.figures.saccade.tiny COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/figures.py
         ${SMOKE}/saccade-transport)
set_tests_properties(app.figures.saccade.tiny PROPERTIES DEPENDS app.saccade.transport.tiny)
add_test(NAME app.bad.saccade_transport COMMAND ${EXPECT} 2 "--transport" "${SMOKE}/saccade-bad4/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --transport lens --out ${SMOKE}/saccade-bad4)
add_test(NAME app.bad.saccade_at_t_star COMMAND ${EXPECT} 2 "--at-t-star" "${SMOKE}/saccade-bad5/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --transport implant --at-t-star 0 --out ${SMOKE}/saccade-bad5)
add_test(NAME app.bad.saccade_coriolis COMMAND ${EXPECT} 2 "--coriolis" "${SMOKE}/saccade-bad6/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --coriolis sometimes --out ${SMOKE}/saccade-bad6)
# A train of saccades: two step sizes alternate, two factorisations.
add_test(NAME app.saccade.train.tiny COMMAND ${AQ} saccade --config paper --preset tiny --amplitude-deg 6 --steps-per-leg 20
         --repeat 2 --interval-ms 150 --quiet --out ${SMOKE}/saccade-train)
add_test(NAME app.bad.saccade_interval COMMAND ${EXPECT} 2 "--interval-ms" "${SMOKE}/saccade-bad7/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --repeat 2 --interval-ms 50 --out ${SMOKE}/saccade-bad7)
add_test(NAME app.bad.saccade_repeat COMMAND ${EXPECT} 2 "--repeat" "${SMOKE}/saccade-bad8/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --repeat 0 --out ${SMOKE}/saccade-bad8)
add_test(NAME app.bad.saccade_axis COMMAND ${EXPECT} 2 "--axis" "${SMOKE}/saccade-bad3/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --axis diagonal --out ${SMOKE}/saccade-bad3)
add_test(NAME app.bad.saccade_steps COMMAND ${EXPECT} 2 "--steps-per-leg" "${SMOKE}/saccade-bad4/*" --
         ${AQ} saccade --preset tiny --amplitude-deg 6 --steps-per-leg 10 --out ${SMOKE}/saccade-bad4)

# reproduce: the paper end to end on tiny (every step, with the slow-flow diagnostic), its report,
# and the restart of one step.
add_test(NAME app.reproduce.help COMMAND ${AQ} reproduce --help)
set(REPRODUCE_TINY ${AQ} reproduce --config paper --preset tiny --particles 500 --verify-samples 3 --saccade-steps-per-leg 20
    --also paper-slow-flow --quiet
    --cache ${SMOKE}/reproduce-cache --out ${SMOKE}/reproduce-tiny)
add_test(NAME app.reproduce.tiny COMMAND ${REPRODUCE_TINY})
add_test(NAME app.reproduce.tiny.check
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_reproduce.py ${SMOKE}/reproduce-tiny -- ${REPRODUCE_TINY})
set_tests_properties(app.reproduce.tiny.check PROPERTIES DEPENDS app.reproduce.tiny)
add_test(NAME app.bad.reproduce_skip COMMAND ${EXPECT} 2 "--skip 'meshstudy'" "${SMOKE}/bad-rep1/*" --
         ${AQ} reproduce --preset tiny --skip meshstudy --out ${SMOKE}/bad-rep1)
add_test(NAME app.bad.reproduce_also COMMAND ${EXPECT} 2 "--also 'no-such-scenario'" "${SMOKE}/bad-rep2/*" --
         ${AQ} reproduce --preset tiny --also no-such-scenario --out ${SMOKE}/bad-rep2)
add_test(NAME app.bad.reproduce_out_file COMMAND ${EXPECT} 2 "is a file" - --
         ${AQ} reproduce --preset tiny --out ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
