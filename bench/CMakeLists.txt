find_package(benchmark REQUIRED)
add_executable(bench_control bench_control.cc)
target_link_libraries(bench_control PRIVATE safecell_runner benchmark::benchmark safecell_warnings)
target_compile_definitions(bench_control PRIVATE SAFECELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The link-level clearances (twin only: no runner).
add_executable(bench_clearance bench_clearance.cc)
target_link_libraries(bench_clearance PRIVATE safecell_clearance benchmark::benchmark safecell_warnings)
target_compile_definitions(bench_clearance PRIVATE SAFECELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
