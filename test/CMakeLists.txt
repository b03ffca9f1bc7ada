add_subdirectory(lib)
add_subdirectory(plant)
add_subdirectory(gait)
add_subdirectory(learn)

# No project file refers to anything outside the repository.
add_test(NAME SelfContained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/self_contained_test.sh ${PROJECT_SOURCE_DIR})

# End-to-end CLI checks (JSON interface, bad-input errors).
add_test(NAME CliEndToEnd COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR})

# Hostile input to the CLI: huge, endless, deeply nested or malformed files and values.
add_test(NAME CliBadInput COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR})
