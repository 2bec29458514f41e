# apps/runner: what turns a simulation into files (run, render, snapshot).
# apps/safecell: the command-line program.
add_library(safecell_runner STATIC
  runner/coverage.cc
  runner/png_file.cc
  runner/render.cc
  runner/replay.cc
  runner/replay_html.cc
  runner/run.cc
  runner/run_folder.cc
  runner/snapshot.cc
  runner/summary_json.cc
  runner/timeseries.cc
  runner/video_writer.cc)
add_library(safecell::safecell_runner ALIAS safecell_runner)
# The version, build type and git commit, written at every build
# (cmake/BuildInfo.cmake; the commit is "" without git): summary.json's
# program, the report, `safecell --version`.
find_package(Git QUIET)
set(SAFECELL_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/safecell_build_info.h)
add_custom_target(safecell_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${SAFECELL_BUILD_INFO} -DGIT=${GIT_EXECUTABLE}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${SAFECELL_BUILD_INFO}
  COMMENT "" VERBATIM)
add_dependencies(safecell_runner safecell_build_info)
target_include_directories(safecell_runner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/safecell>)
target_link_libraries(safecell_runner
  PUBLIC safecell_sim safecell_scenario safecell_control safecell_twin safecell_perception
  PRIVATE safecell_validation_report nlohmann_json::nlohmann_json PNG::PNG ${CMAKE_DL_LIBS}
          opencv_imgproc $<BUILD_INTERFACE:safecell_warnings>)
# The watchers' videos: OpenCV's videoio in a plugin loaded only for
# `render --video` (runner/video_writer.h), beside the program in the build
# tree, in lib/safecell/ once installed.
add_library(safecell_video MODULE runner/video_plugin.cc)
target_link_libraries(safecell_video PRIVATE opencv_core opencv_videoio)
set_target_properties(safecell_video PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} PREFIX "lib")
file(RELATIVE_PATH SAFECELL_PLUGIN_RELDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/safecell)
target_compile_definitions(safecell_runner PRIVATE SAFECELL_PLUGIN_RELDIR="${SAFECELL_PLUGIN_RELDIR}"
                           SAFECELL_BUILD_PLUGIN_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(safecell_runner safecell_video)
# replay.html inlines three.js from Debian's libjs-three.
set(SAFECELL_THREE_JS_DIR /usr/share/javascript/three CACHE PATH "three.js (libjs-three) for replay.html")
target_compile_definitions(safecell_runner PRIVATE SAFECELL_THREE_JS_DIR="${SAFECELL_THREE_JS_DIR}")

# apps/sweep: `safecell sweep`, many runs in parallel (threads; MPI ranks
# when OpenMPI is found); `safecell calibrate`, a sweep of random walks.
add_library(safecell_sweep STATIC
  sweep/calibrate.cc
  sweep/sweep.cc
  sweep/sweep_driver.cc
  sweep/sweep_html.cc
  sweep/sweep_rows.cc)
target_link_libraries(safecell_sweep
  PUBLIC safecell_runner
  PRIVATE safecell_validation_report safecell_validation nlohmann_json::nlohmann_json opencv_core opencv_imgproc
          $<BUILD_INTERFACE:safecell_warnings>)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(safecell_sweep PRIVATE sweep/sweep_mpi.cc)
  target_link_libraries(safecell_sweep PUBLIC MPI::MPI_CXX)
  target_compile_definitions(safecell_sweep PUBLIC SAFECELL_HAVE_MPI=1)
  set(SAFECELL_WITH_MPI ON PARENT_SCOPE)  # the package config finds MPI too
else()
  message(STATUS "safecell: OpenMPI not found (apt-get install libopenmpi-dev openmpi-bin): sweeps use threads only")
endif()

find_package(CLI11 CONFIG REQUIRED)  # the command line (Debian libcli11-dev)
add_executable(safecell safecell_main.cc cli_verbs.cc)
target_link_libraries(safecell PRIVATE safecell_runner safecell_sweep safecell_validation_report CLI11::CLI11
                      safecell_warnings)
# The program sits at the top of the build tree: build/safecell.
set_target_properties(safecell PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_subdirectory(python)
