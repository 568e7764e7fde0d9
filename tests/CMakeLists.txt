# The test suite: GoogleTest unit, property and regression tests, and CLI end-to-end tests.
include(GoogleTest)
add_executable(emadiag_tests
  test_units.cpp
  test_random.cpp
  test_recording_csv.cpp
  test_model.cpp
  test_physics.cpp
  test_sensor_faults.cpp
  test_scenarios.cpp
)
target_link_libraries(emadiag_tests PRIVATE emadiag_datasets emadiag_lib GTest::gtest_main emadiag_warnings)
target_compile_definitions(emadiag_tests PRIVATE
  EMADIAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(emadiag_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:emadiag>)
