# A project outside safecell's tree that uses the installed package, as a
# user's would: find_package(safecell), link a library, run a scenario.
# Built by tests/package/install_test.sh against `cmake --install`'s tree.
cmake_minimum_required(VERSION 3.22)
project(safecell_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(safecell 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE safecell::safecell_runner)
target_compile_definitions(consumer PRIVATE SAFECELL_DATA_DIR="${safecell_DATA_DIR}")
