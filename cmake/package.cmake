# The C++ package: `cmake --install build --prefix P` installs the libraries as namespaced targets
# (emadiag::lib, emadiag::foreign_stand, emadiag::datasets, emadiag::observers,
# emadiag::estimation, emadiag::classifier, emadiag::study, emadiag::workbench), their headers under P/include/emadiag, the emadiag command
# and P/lib/cmake/emadiag/emadiagConfig.cmake, so that another project writes
#   find_package(emadiag 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE emadiag::workbench)
# The same names work after add_subdirectory(emadiag) (the ALIAS targets below).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(emadiag_libraries lib foreign_stand datasets observers estimation classifier study workbench)
foreach(name IN LISTS emadiag_libraries)
  set_target_properties(emadiag_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(emadiag::${name} ALIAS emadiag_${name})
endforeach()
list(TRANSFORM emadiag_libraries PREPEND emadiag_ OUTPUT_VARIABLE emadiag_library_targets)
set_target_properties(emadiag_isa PROPERTIES EXPORT_NAME isa)
set_target_properties(emadiag_warnings PROPERTIES EXPORT_NAME project_warnings)

# emadiag_warnings is exported only because the libraries name it (a link-only dependency of a
# static library: its flags never reach the user); emadiag_isa carries the instruction set.
install(TARGETS ${emadiag_library_targets} emadiag_isa emadiag_warnings
        EXPORT emadiagTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS emadiag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir lib datasets observers estimation classifier study workbench)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION include/emadiag/${dir}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(EXPORT emadiagTargets NAMESPACE emadiag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emadiag)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/emadiagConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/emadiagConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emadiag)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/emadiagConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/emadiagConfig.cmake
              ${PROJECT_BINARY_DIR}/emadiagConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emadiag)
