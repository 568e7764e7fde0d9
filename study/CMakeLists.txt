# study: the comparative study (hybrid vs data-driven) — data, pipelines, metrics, sweeps, report.
add_library(emadiag_study
  study_config.cpp
  study_data.cpp
  study.cpp
  study_pipeline.cpp
  study_report.cpp
  study_html.cpp
  study_markdown.cpp
)
target_link_libraries(emadiag_study
  PUBLIC emadiag_workbench emadiag_classifier emadiag_estimation emadiag_observers emadiag_datasets emadiag_lib
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json emadiag_warnings)
