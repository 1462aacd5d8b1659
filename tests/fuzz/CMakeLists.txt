# The fuzz targets of the loaders and of the checks of received samples (docs/hardening.md, "Fuzzing"). Each
# <target>_fuzz.cpp defines LLVMFuzzerTestOneInput. With PMA_FUZZ (clang, scripts/fuzz.sh) each becomes a libFuzzer
# program fuzz_<target>; in the normal build each is linked with replay_main.cpp into fuzz_replay_<target>, and the
# ctest fuzz_corpus.<target> replays the committed corpus (corpus/<target>/), so a change that makes one of those
# inputs crash fails the ordinary suite.
set(PMA_FUZZ_TARGETS scenario start campaign demonstrations_csv demonstrations_mat gmr_model plant_samples
  state_intake gains disturbance_entries)

# The fuzz sources include their helpers as "tests/fuzz/..."; the project's headers only through the libraries.
set(fuzz_include_root ${PROJECT_BINARY_DIR}/include/tests)
if(NOT EXISTS ${fuzz_include_root}/tests)
  file(MAKE_DIRECTORY ${fuzz_include_root})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tests ${fuzz_include_root}/tests SYMBOLIC)
endif()

foreach(target IN LISTS PMA_FUZZ_TARGETS)
  if(PMA_FUZZ)
    set(exe fuzz_${target})
    add_executable(${exe} ${target}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    list(APPEND fuzz_executables ${exe})
  else()
    set(exe fuzz_replay_${target})
    add_executable(${exe} ${target}_fuzz.cpp replay_main.cpp)
    target_compile_options(${exe} PRIVATE ${PMA_TEST_OPTIMIZATION})  # test code, as pma_add_test compiles it
    add_test(NAME fuzz_corpus.${target} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_corpus.${target} PROPERTIES TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE pma::tuning pma::runtime pma_warnings)
  target_include_directories(${exe} PRIVATE ${fuzz_include_root})
endforeach()

if(PMA_FUZZ)
  add_custom_target(fuzz_targets DEPENDS ${fuzz_executables})
endif()
