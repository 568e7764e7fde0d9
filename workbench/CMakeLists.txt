# workbench: the model against measurements — compare, where it fails, which effect is missing.
add_library(emadiag_workbench
  compare.cpp
  predictions_csv.cpp
  excitation.cpp
  explain.cpp
  explain_context.cpp
  naming_checks.cpp
  refit_confirmation.cpp
  score_test.cpp
  sensor_fault_check.cpp
  showability.cpp
  verdict_words.cpp
  held_out_prediction.cpp
  friction_signature.cpp
  misfit_shapes.cpp
  effort_model.cpp
  effort_reference.cpp
  parameter_change.cpp
  workbench_report.cpp
  model_ledger.cpp
)
target_link_libraries(emadiag_workbench PUBLIC emadiag_estimation emadiag_lib nlohmann_json::nlohmann_json PRIVATE emadiag_warnings)
