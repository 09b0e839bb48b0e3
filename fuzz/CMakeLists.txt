# Fuzz targets (libFuzzer, clang) and their corpus replays (any compiler, part of ctest).
#   fuzz/fuzz_<name>.c     LLVMFuzzerTestOneInput over one input format
#   fuzz/corpus/<name>/    committed seeds: valid files, examples, near misses, and every input
#                          that once made a fuzzer fail (regression_*)
# With -DPNEU_FUZZ=ON (clang only; the top level then instruments the library) the targets
# fuzz_<name> are libFuzzer binaries; `make fuzz FUZZ_SECONDS=N` builds and runs them.
set(PNEU_FUZZ_TARGETS params trace)

foreach(name ${PNEU_FUZZ_TARGETS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.c)
  if(PNEU_BUILD_TESTS)
    add_executable(fuzz_${name}_replay ${src} replay.c)
    target_include_directories(fuzz_${name}_replay PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(fuzz_${name}_replay PRIVATE ${PNEU_WARNINGS})
    target_link_libraries(fuzz_${name}_replay PRIVATE pneudrive m)
    add_test(NAME fuzz_${name}_replay
             COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name}_replay PROPERTIES TIMEOUT 300)
  endif()
  if(PNEU_FUZZ)
    add_executable(fuzz_${name} ${src})
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(fuzz_${name} PRIVATE ${PNEU_WARNINGS} -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${name} PRIVATE PNEU_FUZZING=1)
    target_link_libraries(fuzz_${name} PRIVATE pneudrive m)
  endif()
endforeach()
