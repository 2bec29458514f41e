cmake_minimum_required(VERSION 3.22)
project(safecell VERSION 0.1.0 LANGUAGES CXX)

# Build type: optimised by default, the controller runs at 1 kHz.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SAFECELL_WERROR "Treat warnings in safecell's own code as errors" ON)
option(SAFECELL_BUILD_TESTS "Build the test suite" ON)
option(SAFECELL_BUILD_BENCH "Build the benchmarks" ON)
# tools/sanitize.sh: clang with ASan + UBSan (float-cast-overflow included,
# every report fatal), and the libFuzzer harnesses of tests/fuzz/.
option(SAFECELL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAFECELL_FUZZ "Build the libFuzzer harnesses (clang; implies SAFECELL_SANITIZE)" OFF)
if(SAFECELL_FUZZ)
  set(SAFECELL_SANITIZE ON)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SAFECELL_FUZZ needs clang (libFuzzer): CXX=clang++ cmake ...")
  endif()
endif()
if(SAFECELL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
  if(SAFECELL_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

# ---- Dependencies: Debian packages, found by name, linked as targets ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # the scenario's content hash (SHA-256) in summary.json
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs videoio)
# Bullet in double precision (Debian ships both builds; the float64 config
# names the -float64 libraries and BT_USE_DOUBLE_PRECISION).
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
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
find_package(fcl 0.7 REQUIRED)
find_package(ccd REQUIRED)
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

# ---- Warnings for our own code only (third-party headers are SYSTEM) ----
add_library(safecell_warnings INTERFACE)
target_compile_options(safecell_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Woverloaded-virtual -Wdouble-promotion
  $<$<BOOL:${SAFECELL_WERROR}>:-Werror>)

# Precompiled headers: the standard library and Eigen, parsed once per target
# instead of once per file (a clean build on 2 cores: docs/TESTING.md).
option(SAFECELL_PCH "Precompile the common standard and Eigen headers" ON)
function(safecell_pch target)
  if(SAFECELL_PCH)
    target_precompile_headers(${target} PRIVATE <algorithm> <cmath> <limits> <map> <memory> <sstream>
                              <stdexcept> <string> <vector> <Eigen/Core> <Eigen/Geometry> ${ARGN})
  endif()
endfunction()

# safecell_module(NAME DIR SOURCES... [DEPS ...]): one library per module,
# headers included as "dir/file.h" from the project root.
function(safecell_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  add_library(safecell::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} safecell_warnings)
  safecell_pch(${name})
endfunction()

add_subdirectory(control)
add_subdirectory(twin)
add_subdirectory(perception)
add_subdirectory(scenario)
add_subdirectory(validation)
add_subdirectory(sim)
add_subdirectory(apps)
add_subdirectory(tools)

if(SAFECELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SAFECELL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SAFECELL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
