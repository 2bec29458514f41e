# apps/python: `import safecell` (pybind11, Debian pybind11-dev). The package
# is laid out in BUILD/python/safecell (the module _safecell beside
# __init__.py): PYTHONPATH=BUILD/python. Debian's interpreter by default,
# the one apt's python3-numpy and python3-pytest serve.
option(SAFECELL_BUILD_PYTHON "Build the Python bindings (pybind11-dev, python3-dev, python3-numpy)" ON)
if(NOT SAFECELL_BUILD_PYTHON)
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "safecell: no Python bindings (apt-get install pybind11-dev python3-dev python3-numpy)")
  return()
endif()

pybind11_add_module(_safecell MODULE NO_EXTRAS safecell_python.cc)  # NO_EXTRAS: no LTO (the libraries have none)
target_link_libraries(_safecell PRIVATE safecell_runner safecell_sweep safecell_validation_report
                      $<BUILD_INTERFACE:safecell_warnings>)
set_target_properties(_safecell PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/safecell)
set(SAFECELL_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter of the bindings' tests")
configure_file(safecell/__init__.py ${PROJECT_BINARY_DIR}/python/safecell/__init__.py COPYONLY)
