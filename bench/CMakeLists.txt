find_package(benchmark REQUIRED)
add_executable(bench_control bench_control.cc)
target_link_libraries(bench_control PRIVATE safecell_runner benchmark::benchmark safecell_warnings)
target_compile_definitions(bench_control PRIVATE SAFECELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
