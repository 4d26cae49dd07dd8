# The fuzz corpus (floe_fuzz.py): mutated planning problems, GP models,
# replay CSVs and run configs through the real floe binary. Label `fuzz`;
# scripts/test-sanitized runs it under ASan + UBSan too.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND OR NOT TARGET floe)
  message(STATUS "fuzz corpus skipped: needs python3 and the floe tool")
  return()
endif()
add_test(NAME fuzz.corpus
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/floe_fuzz.py
          --bin ${CMAKE_BINARY_DIR}/bin --source ${FLOE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/corpus
          --seed 13 --jobs 2)
# Every case has its own timeout (60 s, FLOE_FUZZ_TIMEOUT); this one only
# bounds the whole run on a loaded machine.
set_tests_properties(fuzz.corpus PROPERTIES LABELS "fuzz" TIMEOUT 1800 PROCESSORS 2)
