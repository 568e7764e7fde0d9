# The foreign stand: a second EMA simulator written apart from lib/model and the test stand (no
# emadiag code at all), on which the workbench and the study are judged (doc/workbench.md).
add_library(emadiag_foreign_stand foreign_stand/foreign_stand.cpp foreign_stand/family.cpp)
target_include_directories(emadiag_foreign_stand PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                        $<INSTALL_INTERFACE:include/emadiag>)
target_link_libraries(emadiag_foreign_stand PRIVATE emadiag_warnings)

# datasets: the test-stand simulator, sensor-fault injection, the scenario catalog, the catalog's
# scenarios on the foreign stand.
add_library(emadiag_datasets
  sensor_faults.cpp
  vibration.cpp
  test_stand.cpp
  sensor_fault_sink.cpp
  scenarios.cpp
  foreign_stand_run.cpp
)
target_link_libraries(emadiag_datasets PUBLIC emadiag_lib PRIVATE emadiag_foreign_stand emadiag_warnings)
