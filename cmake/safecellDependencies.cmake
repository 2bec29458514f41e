# The libraries safecell builds against, found by name (Debian packages) and
# wrapped as targets where Debian's config exports only variables. One file
# for two readers: the top-level CMakeLists.txt (SAFECELL_DEPENDENCY_MODE
# unset: every package REQUIRED) and the installed safecellConfig.cmake
# (SAFECELL_DEPENDENCY_MODE "consumer": find_dependency, so a consumer's
# find_package(safecell) fails with the missing package's name instead of
# a fatal error). SAFECELL_WITH_MPI: the sweep was built against OpenMPI.
include(CMakeFindDependencyMacro)
macro(safecell_dependency)
  if(SAFECELL_DEPENDENCY_MODE STREQUAL "consumer")
    find_dependency(${ARGN})
  else()
    find_package(${ARGN} REQUIRED)
  endif()
endmacro()

safecell_dependency(Eigen3 3.3 NO_MODULE)
safecell_dependency(urdfdom)
safecell_dependency(orocos_kdl)
safecell_dependency(yaml-cpp)
safecell_dependency(nlohmann_json 3)
safecell_dependency(assimp)
safecell_dependency(Threads)
safecell_dependency(OpenSSL COMPONENTS Crypto)  # the scenario's content hash (SHA-256) in summary.json
safecell_dependency(OpenCV 4 COMPONENTS core imgproc calib3d imgcodecs videoio)  # imgcodecs: the tests; videoio: the video plugin
safecell_dependency(PNG)  # libpng: the program's PNG images (apps/runner/png_file.h)
# Bullet in double precision (Debian ships both builds; the float64 config
# names the -float64 libraries and BT_USE_DOUBLE_PRECISION).
safecell_dependency(Bullet CONFIG CONFIGS BulletConfig-float64.cmake)
if(NOT TARGET Bullet::Collision)
  foreach(lib BulletCollision LinearMath)
    find_library(SAFECELL_${lib}_LIBRARY NAMES ${lib}-float64 REQUIRED
                 HINTS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS})
  endforeach()
  add_library(Bullet::Collision INTERFACE IMPORTED)
  target_include_directories(Bullet::Collision SYSTEM INTERFACE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
  target_compile_definitions(Bullet::Collision INTERFACE BT_USE_DOUBLE_PRECISION)
  target_link_libraries(Bullet::Collision INTERFACE ${SAFECELL_BulletCollision_LIBRARY} ${SAFECELL_LinearMath_LIBRARY})
endif()

# FCL 0.7 (clearances): Debian's config exports the target `fcl`, which
# links libccd (target `ccd`, double precision) and octomap, found by it.
safecell_dependency(fcl 0.7)
safecell_dependency(ccd)
if(NOT TARGET fcl OR NOT TARGET ccd)
  message(FATAL_ERROR "FCL's or libccd's CMake config did not define the targets fcl and ccd (install libfcl-dev libccd-dev)")
endif()

# orocos_kdl's Debian config exports variables only; wrap them in a target.
if(NOT TARGET orocos_kdl::orocos_kdl)
  find_library(SAFECELL_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} REQUIRED)
  add_library(orocos_kdl::orocos_kdl UNKNOWN IMPORTED)
  set_target_properties(orocos_kdl::orocos_kdl PROPERTIES
    IMPORTED_LOCATION "${SAFECELL_KDL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${orocos_kdl_INCLUDE_DIRS}")
  target_link_libraries(orocos_kdl::orocos_kdl INTERFACE Eigen3::Eigen)
endif()

if(SAFECELL_WITH_MPI)
  safecell_dependency(MPI COMPONENTS CXX)
endif()
