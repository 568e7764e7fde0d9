# apps: the emadiag command-line tool; thin, each subcommand a call into the libraries.
add_executable(emadiag main.cpp cli_support.cpp cmd_effort.cpp cmd_import.cpp cmd_inspect.cpp cmd_model.cpp cmd_simulate.cpp cmd_residuals.cpp cmd_identify.cpp cmd_study.cpp cmd_workbench.cpp)
target_link_libraries(emadiag PRIVATE emadiag_workbench emadiag_study emadiag_estimation emadiag_observers emadiag_datasets emadiag_lib CLI11::CLI11
                                      nlohmann_json::nlohmann_json Threads::Threads emadiag_warnings)
target_compile_definitions(emadiag PRIVATE EMADIAG_VERSION="${PROJECT_VERSION}")
