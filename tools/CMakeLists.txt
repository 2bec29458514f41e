# tools/: the project's own mesh generator (assets/meshes/ is its output).
add_executable(generate_meshes generate_meshes.cc)
target_link_libraries(generate_meshes PRIVATE safecell_twin safecell_warnings)
