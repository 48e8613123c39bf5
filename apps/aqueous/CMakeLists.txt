# The single user-facing executable: thin subcommands over the libraries
# (options -> one library call -> printing), and the child-process benchmark runner.
add_executable(aqueous
  main.cpp
  common_options.cpp
  figure_process.cpp
  child_process.cpp
  reports.cpp
  cmd_run.cpp
  cmd_mesh.cpp
  cmd_heat.cpp
  cmd_flow.cpp
  cmd_bench.cpp
  cmd_bench_flow.cpp
  cmd_bench_transport.cpp
  cmd_bench_rom.cpp
  cmd_mesh_study.cpp
  cmd_transport.cpp
  cmd_compare_routes.cpp
  cmd_train.cpp
  cmd_query.cpp
  cmd_verify.cpp
  cmd_explore.cpp
  cmd_particles.cpp
  cmd_bench_particles.cpp
  cmd_saccade.cpp
  cmd_reproduce.cpp
)
target_link_libraries(aqueous PRIVATE aqueous_reproduce aqueous_rom aqueous_fullorder CLI11::CLI11)

target_compile_definitions(aqueous PRIVATE AQUEOUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(aqueous PRIVATE OpenMP::OpenMP_CXX)
