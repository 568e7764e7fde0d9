# libFuzzer harnesses (clang only; -DEMADIAG_FUZZ=ON, scripts/fuzz.sh builds and runs them). The
# whole build is instrumented for coverage and AddressSanitizer + UndefinedBehaviorSanitizer
# (top-level CMakeLists.txt); each harness links libFuzzer's main.
foreach(name recording_csv model_toml column_mapping)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE emadiag_lib)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
# the study configuration's reader alone, not the study it configures
add_executable(study_config_fuzz study_config_fuzz.cpp ${PROJECT_SOURCE_DIR}/study/study_config.cpp)
target_link_libraries(study_config_fuzz PRIVATE emadiag_datasets emadiag_classifier emadiag_lib)
target_link_options(study_config_fuzz PRIVATE -fsanitize=fuzzer)
