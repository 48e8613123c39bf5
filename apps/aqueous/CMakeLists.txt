# The single user-facing executable: thin subcommands over the libraries.
add_executable(aqueous
  main.cpp
  common_options.cpp
  child_process.cpp
  pipeline.cpp
  pipeline_flow.cpp
  field_helpers.cpp
  cmd_run.cpp
  cmd_mesh.cpp
  cmd_heat.cpp
  cmd_flow.cpp
  cmd_bench.cpp
  cmd_bench_flow.cpp
  cmd_bench_transport.cpp
  cmd_bench_rom.cpp
  cmd_mesh_study.cpp
  eye_cache.cpp
  pipeline_transport.cpp
  cmd_transport.cpp
  compare_routes.cpp
  cmd_compare_routes.cpp
  rom_session.cpp
  rom_training.cpp
  cmd_train.cpp
  cmd_query.cpp
  cmd_verify.cpp
  cmd_explore.cpp
)
target_link_libraries(aqueous PRIVATE aqueous_rom aqueous_fullorder CLI11::CLI11)

target_compile_definitions(aqueous PRIVATE AQUEOUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(aqueous PRIVATE OpenMP::OpenMP_CXX)
