# lib: what everything stands on — units, recordings and their CSV and MAT-files (matio), the EMA model and its effects
# catalog, model TOML, numerics.
# The effects: one file each (doc/adding-an-effect.md), picked up as they are added.
file(GLOB effect_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/effects/*.cpp)
add_library(emadiag_lib
  error.cpp
  random.cpp
  units.cpp
  channels.cpp
  recording.cpp
  io/recording_csv.cpp
  io/recording_column.cpp
  io/recording_mat.cpp
  io/csv_fields.cpp
  io/sample_clock.cpp
  io/column_mapping.cpp
  io/mapped_csv.cpp
  io/toml_file.cpp
  io/input_file.cpp
  io/atomic_file.cpp
  io/output_directory.cpp
  io/part_files.cpp
  io/recording_sink.cpp
  model/parameter.cpp
  model/effects_catalog.cpp
  model/ema_model.cpp
  model/model_toml.cpp
  numerics/chi_square.cpp
  numerics/student_t.cpp
  numerics/fisher_f.cpp
  report/svg_plot.cpp
  ${effect_sources}
)
# Included by path from the repository root (#include "lib/model/ema_model.h"); installed under
# include/emadiag (doc/formats.md, the C++ package).
target_include_directories(emadiag_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:include/emadiag>)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
target_link_libraries(emadiag_lib
  PUBLIC Eigen3::Eigen fmt::fmt emadiag_isa
  PRIVATE tomlplusplus::tomlplusplus PkgConfig::MATIO emadiag_warnings)
