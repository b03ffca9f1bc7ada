gaitlab_tests(gaitlab_plant)

# The closed-form contact checks once more with every force explicit at a 0.5 ms step, the
# previous default (test_util::PlantParamsUnderTest reads the variable).
gtest_discover_tests(test_contact TEST_PREFIX "Explicit05ms." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 ENVIRONMENT "GAITLAB_TEST_EXPLICIT_CONTACT=1")

# The PNG height-map test writes its PNG through libpng, when the build reads PNG maps.
find_package(PNG QUIET)
if(PNG_FOUND)
  target_link_libraries(test_terrain PRIVATE PNG::PNG)
  target_compile_definitions(test_terrain PRIVATE GAITLAB_HAVE_PNG)
endif()
