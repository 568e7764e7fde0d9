# estimation: parameter identification (Ipopt, NLopt), uncertainty, identifiability.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED)
add_library(emadiag_estimation
  least_squares.cpp
  least_squares_problem.cpp
  global_start.cpp
  ema_identification.cpp
  ema_output_error.cpp
  identifiability_report.cpp
  identification_series.cpp
  input_noise_term.cpp
  one_step_rows.cpp
  outlier_refits.cpp
  parameter_selection.cpp
  prepared_recordings.cpp
  thermal_rows.cpp
  fit_usability.cpp
  kinematic_parity.cpp
  row_influence.cpp
  windowed_parameters.cpp
)
target_link_libraries(emadiag_estimation PUBLIC emadiag_lib PRIVATE PkgConfig::IPOPT NLopt::nlopt emadiag_warnings)
