pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
# zlib (Debian zlib1g-dev) reads the compressed golden traces in tests/data/.
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)

# One cmocka executable per tests/test_*.c; each is one ctest.
file(GLOB PNEU_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${PNEU_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${PNEU_WARNINGS})
  target_link_libraries(${name} PRIVATE pneudrive PkgConfig::CMOCKA m)
  target_compile_definitions(${name} PRIVATE
    PNEU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PNEU_CLI="$<TARGET_FILE:pneudrive_cli>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endforeach()
target_link_libraries(test_golden PRIVATE PkgConfig::ZLIB)
# the compiled unit table is checked against udunits2 itself
target_link_libraries(test_units PRIVATE PkgConfig::UDUNITS)
# the Modbus plant's tests are libmodbus clients, in threads
target_link_libraries(test_plant PRIVATE PkgConfig::MODBUS Threads::Threads)

# Shell-level CLI tests: tests/cli/*.sh get the program path and the source dir.
file(GLOB PNEU_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
list(REMOVE_ITEM PNEU_CLI_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/lib.sh) # what they source
foreach(sh ${PNEU_CLI_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME cli_${name} COMMAND sh ${sh} $<TARGET_FILE:pneudrive_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${name} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77) # 77: skipped; 900 s: a loaded machine
  if(name STREQUAL "fmu" AND NOT PNEU_SYSTEM_SUNDIALS)
    set_tests_properties(cli_fmu PROPERTIES ENVIRONMENT PNEU_FMU_PORTABLE=1) # its ldd check
  endif()
endforeach()

# The layers' include rules (tests/layering.cmake), and the same check on a fixture that breaks
# them (an io header in src/circuit/, the output API in src/solve/, the sweep's types in src/io/,
# the robustness study's in the output API's header, PLplot in a core io file, a circuit passed
# by value in src/fit/): it must fail.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
add_test(NAME layering_detects COMMAND ${CMAKE_COMMAND}
         -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/layering_bad -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
set_tests_properties(layering_detects PROPERTIES
  PASS_REGULAR_EXPRESSION
  "src/circuit/bad.h:3: .*src/solve/bad.c:3: .*src/io/study.c:3: io is below the fitting layer: #include \"pneudrive/sweep.h\".*include/pneudrive/output.h:3: the io layer's public headers carry no fitting type: #include \"pneudrive/robust.h\".*src/io/core_plot.c: .*plplot.*src/fit/copy.c: a pneu_circuit by value.*6 include\\(s\\) or copies break")

# The shared library exports the public API only (PNEU_API, hidden visibility otherwise).
add_test(NAME exports COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/exports.sh
         $<TARGET_FILE:pneudrive_shared>:$<TARGET_FILE:pneudrive_core_shared> ${PROJECT_SOURCE_DIR}
         $<TARGET_FILE:pneudrive>)

# The FMU (docs/fmu.md) through the importer of tests/fmu/ (dlopen, libxml2, libzip, CVODE):
# one cmocka executable per tests/fmu/test_*.c, each with the importer (fmu/importer.c).
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
file(GLOB PNEU_FMU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmu/test_*.c)
foreach(src ${PNEU_FMU_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/fmu/importer.c)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${PNEU_WARNINGS})
  target_link_libraries(${name} PRIVATE pneudrive PkgConfig::CMOCKA PkgConfig::LIBXML2
    PkgConfig::LIBZIP SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared ${CMAKE_DL_LIBS} m)
  target_compile_definitions(${name} PRIVATE
    PNEU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PNEU_CLI="$<TARGET_FILE:pneudrive_cli>")
  add_dependencies(${name} pneudrive_fmu pneudrive_cli)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endforeach()

# A component type defined in one file under tests/ (tests/extending/relief_like.c), built as a
# module the program loads (PNEUDRIVE_TYPES): params, the CSV header, graph, the FMU's
# modelDescription and plant --map must know it with nothing else edited (docs/extending.md).
add_library(relief_like MODULE ${CMAKE_CURRENT_SOURCE_DIR}/extending/relief_like.c)
set_target_properties(relief_like PROPERTIES PREFIX "")
target_include_directories(relief_like PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(relief_like PRIVATE ${PNEU_WARNINGS})
target_link_libraries(relief_like PRIVATE pneudrive_core_shared)
add_test(NAME extending COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/extending/extending.sh
         $<TARGET_FILE:pneudrive_cli> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:relief_like>)
set_tests_properties(extending PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
