add_subdirectory(aqueous)
