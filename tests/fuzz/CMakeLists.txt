# libFuzzer harnesses (clang, -DSAFECELL_FUZZ=ON; tools/sanitize.sh builds
# and runs them): the scenario loader, the URDF path, the mesh loader. The
# seed corpora are committed under corpus/; a crash found becomes a test.
foreach(h scenario urdf mesh)
  add_executable(fuzz_${h} fuzz_${h}.cc)
  target_link_libraries(fuzz_${h} PRIVATE safecell_scenario safecell_twin)
  target_compile_definitions(fuzz_${h} PRIVATE SAFECELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
endforeach()
