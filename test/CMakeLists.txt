add_subdirectory(lib)
add_subdirectory(plant)
add_subdirectory(gait)
add_subdirectory(learn)
