# datasets: the test-stand simulator, sensor-fault injection, the scenario catalog.
add_library(emadiag_datasets
  sensor_faults.cpp
  vibration.cpp
  test_stand.cpp
  sensor_fault_sink.cpp
  scenarios.cpp
)
target_link_libraries(emadiag_datasets PUBLIC emadiag_lib PRIVATE emadiag_warnings)
