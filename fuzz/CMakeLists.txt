# libFuzzer targets, one per reader and one for Controller::update (docs/architecture.md,
# "Fuzzing"). Built by the `fuzz` preset with clang (ASan + UBSan, the library instrumented by
# BATON_FUZZ). ctest -L fuzz runs each for BATON_FUZZ_SECONDS on its corpus: the seeds (shipped
# files under models/ and fuzz/seeds/) and what earlier runs found (build/fuzz/fuzz/corpus/).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BATON_FUZZ needs clang (libFuzzer): use the fuzz preset")
endif()

set(BATON_FUZZ_SECONDS 4 CACHE STRING "Seconds each fuzz target runs under ctest -L fuzz")
set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
set(models ${PROJECT_SOURCE_DIR}/models)

# baton_add_fuzzer(<name> LIBS <targets...> SEEDS <folders...>)
function(baton_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;SEEDS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE BATON_MODELS_DIR="${models}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  baton_set_compile_options(${name})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${corpus})
  set(findings ${CMAKE_CURRENT_BINARY_DIR}/findings)
  file(MAKE_DIRECTORY ${findings})
  add_test(NAME ${name}
    COMMAND ${name} -max_total_time=${BATON_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
      -print_final_stats=1 -artifact_prefix=${findings}/${name}- ${corpus} ${ARG_SEEDS})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 120
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endfunction()

baton_add_fuzzer(fuzz_scenario LIBS baton_sim SEEDS ${models}/scenarios)
baton_add_fuzzer(fuzz_parameters LIBS baton_handover SEEDS ${models}/parameters)
baton_add_fuzzer(fuzz_protocol LIBS baton_sim SEEDS ${seeds}/protocol)
baton_add_fuzzer(fuzz_replay LIBS baton_sim SEEDS ${models}/replay)
baton_add_fuzzer(fuzz_urdf LIBS baton_model SEEDS ${seeds}/urdf)
baton_add_fuzzer(fuzz_description LIBS baton_sim SEEDS ${models}/panda)
baton_add_fuzzer(fuzz_qp_instance LIBS baton_qp SEEDS ${seeds}/qp)
baton_add_fuzzer(fuzz_campaign_merge LIBS baton_sim SEEDS ${seeds}/campaign)
baton_add_fuzzer(fuzz_controller LIBS baton_control SEEDS ${seeds}/controller)
