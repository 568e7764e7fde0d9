# The test suite: GoogleTest unit, property and regression tests, and CLI end-to-end tests.
include(GoogleTest)
# A command that writes the foreign stand's recordings (datasets/foreign_stand, doc/workbench.md).
add_executable(foreign_stand_sim foreign_stand_sim.cpp)
target_link_libraries(foreign_stand_sim PRIVATE emadiag_foreign_stand emadiag_warnings)

add_executable(emadiag_tests
  test_units.cpp
  test_random.cpp
  test_recording_csv.cpp
  test_recording_mat.cpp
  test_mapped_csv.cpp
  test_effort.cpp
  test_model.cpp
  test_physics.cpp
  test_sensor_faults.cpp
  test_scenarios.cpp
  test_kalman.cpp
  test_state_space.cpp
  test_parity.cpp
  test_observer_bank.cpp
  test_ema_ekf.cpp
  test_least_squares.cpp
  test_identification.cpp
  test_identification_data.cpp
  test_fit_usability.cpp
  test_prepared_recordings.cpp
  test_kinematic_parity.cpp
  test_classifier.cpp
  test_paper_features.cpp
  test_windowed_parameters.cpp
  test_study.cpp
  test_workbench.cpp
  test_explain.cpp
  test_explain_data.cpp
  test_excitation.cpp
  test_svg_plot.cpp
  test_foreign_stand.cpp
  test_foreign_stand_study.cpp
  test_signatures.cpp
  test_write_failure.cpp
)
target_link_libraries(emadiag_tests PRIVATE emadiag_foreign_stand emadiag_workbench emadiag_study emadiag_classifier emadiag_estimation emadiag_observers emadiag_datasets emadiag_lib PkgConfig::MATIO GTest::gtest_main emadiag_warnings)
target_compile_definitions(emadiag_tests PRIVATE
  EMADIAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EMADIAG_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/reference")
gtest_discover_tests(emadiag_tests DISCOVERY_TIMEOUT 60)
if(EMADIAG_SANITIZE)
  # GCC 12 inlines libstdc++'s <regex> automaton differently under -fsanitize and then warns that
  # a std::function member of its states "may be used uninitialized" (a false positive, in the
  # library's code); these two files use <regex>.
  set_source_files_properties(test_least_squares.cpp test_svg_plot.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()

add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:emadiag>)

# Compiled with Eigen's malloc guard (and throwing asserts): its own executable, so no other code
# shares its inline Eigen functions.
add_executable(emadiag_no_malloc_tests test_kalman_no_malloc.cpp)
target_include_directories(emadiag_no_malloc_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(emadiag_no_malloc_tests PRIVATE Eigen3::Eigen GTest::gtest_main emadiag_warnings)
gtest_discover_tests(emadiag_no_malloc_tests DISCOVERY_TIMEOUT 60)

# The C++ package: installed into a temporary prefix, and an outside project built against it
# (not in the sanitizer build: its libraries need the sanitizers' runtime, which the outside
# project does not link).
if(NOT EMADIAG_SANITIZE)
  add_test(NAME cmake_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh ${PROJECT_BINARY_DIR})
endif()
