# The single user-facing executable: thin subcommands over the libraries.
add_executable(aqueous
  main.cpp
)
target_link_libraries(aqueous PRIVATE aqueous_fullorder CLI11::CLI11)
