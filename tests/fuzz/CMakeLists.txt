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

# The mesh harness once more without ASan (UBSan + libFuzzer only), built
# from the mesh loader's own sources: assimp's OBJ reader allocates and
# fills a 16 MB line buffer for every file, which ASan maps afresh each
# time (65 ms per OBJ input under ASan, 1.2 ms without, measured); this is
# the build that reaches the execution count, fuzz_mesh the one that sees
# memory errors.
add_executable(fuzz_mesh_ubsan fuzz_mesh.cc ${PROJECT_SOURCE_DIR}/twin/mesh_io.cc ${PROJECT_SOURCE_DIR}/twin/mesh.cc)
target_include_directories(fuzz_mesh_ubsan PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_mesh_ubsan PRIVATE Eigen3::Eigen assimp::assimp)
set(ubsan_only -fsanitize=fuzzer,undefined,float-cast-overflow -fno-sanitize-recover=all)
set_property(TARGET fuzz_mesh_ubsan PROPERTY COMPILE_OPTIONS ${ubsan_only} -fno-omit-frame-pointer -gline-tables-only)
set_property(TARGET fuzz_mesh_ubsan PROPERTY LINK_OPTIONS ${ubsan_only})
