# `cmake --install BUILD [--prefix P]` and CPack's .deb (docs/INSTALL.md):
#   P/bin/safecell                     the program
#   P/lib/libsafecell_*.a              the libraries, with
#   P/lib/cmake/safecell/              the package config: find_package(safecell)
#                                      gives safecell::safecell_runner & co.
#   P/include/safecell/<module>/*.h    their headers, included as "module/file.h"
#   P/share/safecell/{scenarios,assets}  the shipped scenarios and what they load
#   P/share/man/man1/safecell.1        the manual, from every verb's --help
#   P/share/bash-completion/completions/safecell
include(CMakePackageConfigHelpers)

set(SAFECELL_LIBRARIES safecell_control safecell_twin safecell_clearance_fcl safecell_clearance_bullet safecell_clearance
    safecell_perception safecell_scenario safecell_validation
    safecell_validation_report safecell_sim safecell_runner safecell_sweep)
install(TARGETS ${SAFECELL_LIBRARIES} EXPORT safecellTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safecell)
install(TARGETS safecell EXPORT safecellTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS safecell_video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/safecell COMPONENT runtime)

foreach(module control twin perception scenario sim validation apps/runner apps/sweep)
  get_filename_component(leaf ${module} NAME)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safecell/${leaf}
          COMPONENT dev FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/apps/generated/safecell_build_info.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/safecell
        COMPONENT dev)

set(SAFECELL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/safecell)
install(EXPORT safecellTargets NAMESPACE safecell:: DESTINATION ${SAFECELL_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/safecellConfig.cmake.in
  ${PROJECT_BINARY_DIR}/safecellConfig.cmake INSTALL_DESTINATION ${SAFECELL_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/safecellConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/safecellConfig.cmake ${PROJECT_BINARY_DIR}/safecellConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/safecellDependencies.cmake
        DESTINATION ${SAFECELL_CMAKE_DIR} COMPONENT dev)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/assets
        DESTINATION ${CMAKE_INSTALL_DATADIR}/safecell COMPONENT runtime)

# The manual and the completion script, written by the program itself.
set(SAFECELL_MAN ${PROJECT_BINARY_DIR}/share/safecell.1)
set(SAFECELL_COMPLETION ${PROJECT_BINARY_DIR}/share/safecell.bash)
add_custom_command(OUTPUT ${SAFECELL_MAN} ${SAFECELL_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share
  COMMAND safecell manpage > ${SAFECELL_MAN}
  COMMAND safecell completion > ${SAFECELL_COMPLETION}
  DEPENDS safecell VERBATIM)
add_custom_target(safecell_man ALL DEPENDS ${SAFECELL_MAN} ${SAFECELL_COMPLETION})
install(FILES ${SAFECELL_MAN} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
install(FILES ${SAFECELL_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME safecell COMPONENT runtime)

# ---- CPack: `cpack -G DEB` in the build folder (tests/package/deb_test.sh) ----
# Two packages, as Debian splits them: safecell (the program, the scenarios,
# the manual; its library dependencies found by dpkg-shlibdeps) and
# safecell-dev (the libraries, headers and package config; it depends on
# safecell and on the -dev packages that find_package(safecell) needs).
set(CPACK_PACKAGE_NAME safecell)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "digital twin of a multi-robot work cell shared with people: headless runs, safety reports, sweeps")
set(CPACK_PACKAGE_CONTACT "safecell maintainers <safecell@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME safecell)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "gnuplot-nox, libjs-three")  # the report's figures; replay.html's three.js
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "chromium")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME safecell-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "safecell (= ${PROJECT_VERSION}), cmake, libeigen3-dev, liburdfdom-dev, liborocos-kdl-dev, libbullet-dev, libfcl-dev, libccd-dev, libassimp-dev, libopencv-dev, libyaml-cpp-dev, nlohmann-json3-dev, libssl-dev, libopenmpi-dev")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "the safecell program, the shipped scenarios and assets, safecell(1)")
set(CPACK_COMPONENT_DEV_DESCRIPTION "safecell's libraries, headers and CMake package config (find_package(safecell))")
include(CPack)
