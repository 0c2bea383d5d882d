# The loader fuzz target. With LASERBT_FUZZ=ON (needs clang) it is a libFuzzer binary:
#   CXX=clang++ cmake -S . -B build-fuzz -DLASERBT_FUZZ=ON && cmake --build build-fuzz --target xml_loader_fuzz
#   build-fuzz/bin/xml_loader_fuzz tests/fuzz/corpus -max_total_time=60
# Otherwise a replay program runs the seed corpus once, as a ctest.
if(LASERBT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LASERBT_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_executable(xml_loader_fuzz xml_loader_fuzz.cpp)
  target_compile_options(xml_loader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(xml_loader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(xml_loader_fuzz PRIVATE laserbt::build_options laserbt::bt)
else()
  add_executable(xml_loader_fuzz_replay xml_loader_fuzz.cpp replay_main.cpp)
  target_link_libraries(xml_loader_fuzz_replay PRIVATE laserbt::build_options laserbt::bt)
  add_test(NAME xml_loader_fuzz_replay
           COMMAND xml_loader_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  set_tests_properties(xml_loader_fuzz_replay PROPERTIES LABELS engine)
endif()
