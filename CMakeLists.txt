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
# The static libraries go into the Python module too (apps/python): code
# that a shared object can hold.
if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
include(GNUInstallDirs)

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
include(cmake/safecellDependencies.cmake)

# ---- Warnings for our own code only (third-party headers are SYSTEM) ----
add_library(safecell_warnings INTERFACE)
target_compile_options(safecell_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Woverloaded-virtual -Wdouble-promotion
  $<$<BOOL:${SAFECELL_WERROR}>:-Werror>)

# Precompiled headers: the standard library and Eigen, parsed once per group
# of targets compiled with the same flags instead of once per file (a clean
# build on 2 cores: docs/TESTING.md). safecell_pch(TARGET GROUP [HEADERS...]):
# the group's first target builds the header, the others reuse it (REUSE_FROM;
# a target whose definitions differ from its group's needs a group of its
# own, or the compiler refuses the header).
option(SAFECELL_PCH "Precompile the common standard and Eigen headers" ON)
function(safecell_pch target group)
  if(NOT SAFECELL_PCH)
    return()
  endif()
  get_property(owner GLOBAL PROPERTY SAFECELL_PCH_OWNER_${group})
  if(owner)
    target_precompile_headers(${target} REUSE_FROM ${owner})
  else()
    target_precompile_headers(${target} PRIVATE <algorithm> <cmath> <limits> <map> <memory> <sstream>
                              <stdexcept> <string> <vector> <Eigen/Core> <Eigen/Geometry> ${ARGN})
    set_property(GLOBAL PROPERTY SAFECELL_PCH_OWNER_${group} ${target})
  endif()
endfunction()

# safecell_module(NAME DIR SOURCES... [DEPS ...]): one library per module,
# headers included as "dir/file.h" from the project root.
function(safecell_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  add_library(safecell::${name} ALIAS ${name})
  # Headers as "dir/file.h": from the source root here, from include/safecell
  # once installed (cmake/safecellInstall.cmake).
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/safecell>)
  target_link_libraries(${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} $<BUILD_INTERFACE:safecell_warnings>)
  # Bullet's headers come with BT_USE_DOUBLE_PRECISION: those modules share a header of their own.
  set(pch_group module)
  if("Bullet::Collision" IN_LIST M_PUBLIC_DEPS OR "Bullet::Collision" IN_LIST M_PRIVATE_DEPS)
    set(pch_group module_bullet)
  endif()
  safecell_pch(${name} ${pch_group})
endfunction()

add_subdirectory(control)
add_subdirectory(twin)
add_subdirectory(perception)
add_subdirectory(scenario)
add_subdirectory(validation)
add_subdirectory(sim)
add_subdirectory(apps)
add_subdirectory(tools)

include(cmake/safecellInstall.cmake)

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
