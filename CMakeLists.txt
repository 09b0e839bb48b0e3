cmake_minimum_required(VERSION 3.18)
project(pneudrive VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PNEU_WERROR "Treat warnings as errors" OFF)
option(PNEU_BUILD_TESTS "Build the tests" ON)
option(PNEU_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the whole build)" OFF)
if(PNEU_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PNEU_FUZZ needs clang: cmake -DCMAKE_C_COMPILER=clang -DPNEU_FUZZ=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(SUNDIALS REQUIRED)
# The FMU's own copies of its dependencies, static and position-independent, so that its binary
# needs only the C library where it is imported (docs/fmu.md, "A portable binary"): SUNDIALS and
# jansson built from Debian's source packages by scripts/deps.sh (run by scripts/setup.sh, and
# here, once, if they are missing) into PNEU_DEPS_DIR; a second configure finds them and builds
# nothing. With PNEU_SYSTEM_SUNDIALS the FMU links the system's shared SUNDIALS and jansson
# instead (it then needs those packages wherever it runs; tests/cli/fmu.sh skips its ldd check).
option(PNEU_SYSTEM_SUNDIALS "The FMU links the system's shared SUNDIALS and jansson (not portable)"
       OFF)
set(PNEU_DEPS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/.deps" CACHE PATH
    "Where scripts/deps.sh builds SUNDIALS and jansson for the FMU")
set(PNEU_FMU_STATIC_DEPS "")
if(NOT PNEU_SYSTEM_SUNDIALS)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PNEU_DEPS_DIR=${PNEU_DEPS_DIR}
                          sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/deps.sh RESULT_VARIABLE deps_rc)
  if(deps_rc)
    message(FATAL_ERROR "scripts/deps.sh could not build SUNDIALS and jansson into "
                        "${PNEU_DEPS_DIR} (see above); configure with -DPNEU_SYSTEM_SUNDIALS=ON "
                        "to link the FMU against the system's libraries instead")
  endif()
  foreach(lib sundials/lib/libsundials_cvode.a sundials/lib/libsundials_nvecserial.a
              sundials/lib/libsundials_sunlinsoldense.a sundials/lib/libsundials_sunmatrixdense.a
              sundials/lib/libsundials_generic.a jansson/lib/libjansson.a)
    list(APPEND PNEU_FMU_STATIC_DEPS ${PNEU_DEPS_DIR}/${lib})
  endforeach()
endif()
if(PNEU_SYSTEM_SUNDIALS)
  message(STATUS "FMU: the system's shared SUNDIALS and jansson (PNEU_SYSTEM_SUNDIALS)")
else()
  message(STATUS "FMU: static SUNDIALS and jansson from ${PNEU_DEPS_DIR}")
endif()
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(UDUNITS REQUIRED IMPORTED_TARGET udunits)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc)
pkg_check_modules(XDOT REQUIRED IMPORTED_TARGET libxdot) # Graphviz's drawing operations (libgraphviz-dev)
# libmodbus (Debian libmodbus-dev): the Modbus TCP plant, src/plant/
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)

set(PNEU_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(PNEU_WERROR)
  list(APPEND PNEU_WARNINGS -Werror)
endif()

# The library, one folder per layer (see Layout in README.md), in two layers:
#   the core (libpneudrive_core): trace, gas, mech, control, circuit, solve and io without the
#     plots, graphs and MAT files; it links SUNDIALS and the parameter/JSON/unit layer (Jansson,
#     udunits2) only. The FMU links it alone; the pneudrive program links it alone and opens the
#     rest when a command needs it (cli/lazy.c).
#   the upper layer (libpneudrive): the plots (PLplot), graphs (Graphviz), MAT files (matio),
#     fitting, tuning and studies (NLopt) and the Modbus plant (libmodbus), above the core.
# Each layer is compiled once (position-independent, hidden visibility: only the PNEU_API
# functions of include/pneudrive/ are exported) into a static and a shared library: the static
# libpneudrive.a holds both layers (the tests link it: they reach internal functions), the
# static libpneudrive_core.a the core; the shared ones export the public API only, the upper
# one needing the core one (tests/exports.sh checks the exported set, tests/linkage.sh what
# each links).
file(GLOB PNEU_LIB_SOURCES CONFIGURE_DEPENDS
  src/trace/*.c src/gas/*.c src/mech/*.c src/control/*.c src/circuit/*.c src/solve/*.c src/fit/*.c
  src/io/*.c src/plant/*.c)
file(GLOB PNEU_UPPER_SOURCES CONFIGURE_DEPENDS
  src/io/plot*.c src/io/graph*.c src/io/matfile.c src/fit/*.c src/plant/*.c)
list(REMOVE_ITEM PNEU_LIB_SOURCES ${PNEU_UPPER_SOURCES})
# The article's drive as data: the reference netlists data/netlist/{program,circuit,proportional}.json
# (read by the loader's netlist reader, src/io/reference.c) compiled into the core library as
# char arrays by data/embed.cmake: nothing is read from disk at run time, nothing installed.
set(PNEU_REFERENCE_C ${CMAKE_CURRENT_BINARY_DIR}/generated/reference_data.c)
set(PNEU_REFERENCE_JSON "")
foreach(name program circuit proportional)
  list(APPEND PNEU_REFERENCE_JSON ${CMAKE_CURRENT_SOURCE_DIR}/data/netlist/${name}.json)
endforeach()
add_custom_command(OUTPUT ${PNEU_REFERENCE_C}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${PNEU_REFERENCE_C}
          -DNAMES=program,circuit,proportional -P ${CMAKE_CURRENT_SOURCE_DIR}/data/embed.cmake
  DEPENDS ${PNEU_REFERENCE_JSON} ${CMAKE_CURRENT_SOURCE_DIR}/data/embed.cmake
  COMMENT "Embedding the reference netlists data/netlist/*.json" VERBATIM)
list(APPEND PNEU_LIB_SOURCES ${PNEU_REFERENCE_C})
# src/solve/fast_kernels.c replaces SUNDIALS' serial vector, dense matrix and dense LU operations
# (Debian's SUNDIALS is built at -O0) and relies on SUNDIALS 6.4's object layouts (the ops tables,
# the dense solver's content): it is built only for SUNDIALS 6.4.x, by default where supported.
# tests/test_kernels.c compares the reference cycles with and without it (a runtime switch).
if(SUNDIALS_VERSION VERSION_GREATER_EQUAL 6.4 AND SUNDIALS_VERSION VERSION_LESS 6.5)
  set(PNEU_FAST_KERNELS_SUPPORTED ON)
else()
  set(PNEU_FAST_KERNELS_SUPPORTED OFF)
endif()
option(PNEU_FAST_KERNELS "Replace SUNDIALS' vector, dense matrix and LU kernels (SUNDIALS 6.4 only)"
       ${PNEU_FAST_KERNELS_SUPPORTED})
if(PNEU_FAST_KERNELS AND NOT PNEU_FAST_KERNELS_SUPPORTED)
  message(FATAL_ERROR "PNEU_FAST_KERNELS needs SUNDIALS 6.4.x (src/solve/fast_kernels.c uses its "
                      "internals); found SUNDIALS ${SUNDIALS_VERSION}: configure with "
                      "-DPNEU_FAST_KERNELS=OFF")
endif()
if(NOT PNEU_FAST_KERNELS)
  list(FILTER PNEU_LIB_SOURCES EXCLUDE REGEX "/src/solve/fast_kernels\\.c$")
endif()
message(STATUS "SUNDIALS ${SUNDIALS_VERSION}; fast kernels (PNEU_FAST_KERNELS): ${PNEU_FAST_KERNELS}")

# SUNDIALS: the optimised static copy scripts/deps.sh builds (CVODE, ARKODE, the serial vector,
# dense matrix and solver, from Debian's source package; docs/performance.md "Instructions per
# bench cycle": a fifth fewer instructions per cycle than Debian's -O0 build, the same
# trajectory), inside libpneudrive_core; with PNEU_SYSTEM_SUNDIALS the system's shared libraries.
if(PNEU_SYSTEM_SUNDIALS)
  set(PNEU_SUNDIALS_DEPS SUNDIALS::cvode_shared SUNDIALS::arkode_shared
      SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
else()
  set(PNEU_SUNDIALS_DEPS "")
  foreach(lib cvode arkode nvecserial sunlinsoldense sunmatrixdense generic)
    list(APPEND PNEU_SUNDIALS_DEPS ${PNEU_DEPS_DIR}/sundials/lib/libsundials_${lib}.a)
  endforeach()
  # their headers (the same version as the system's, configured as built) come first
  include_directories(BEFORE ${PNEU_DEPS_DIR}/sundials/include)
endif()
set(PNEU_LIB_DEPS ${PNEU_SUNDIALS_DEPS} PkgConfig::JANSSON PkgConfig::UDUNITS)
set(PNEU_UPPER_DEPS PkgConfig::PLPLOT PkgConfig::MATIO PkgConfig::NLOPT PkgConfig::GVC PkgConfig::XDOT
    PkgConfig::MODBUS)
# calls between the library's own functions bind inside it (no PLT), as in the static library
include(CheckLinkerFlag)
check_linker_flag(C "-Wl,-Bsymbolic-functions" PNEU_HAVE_BSYMBOLIC_FUNCTIONS)
# The library is position-independent (one set of objects for the static and the shared
# library): let the compiler inline and call its own exported functions directly, as in a
# static build (docs/performance.md, "The netlist engine"); a caller cannot interpose them.
include(CheckCCompilerFlag)
check_c_compiler_flag(-fno-semantic-interposition PNEU_HAVE_NO_SEMANTIC_INTERPOSITION)
foreach(layer core upper)
  if(layer STREQUAL "core")
    set(srcs ${PNEU_LIB_SOURCES})
    set(deps ${PNEU_LIB_DEPS})
  else()
    set(srcs ${PNEU_UPPER_SOURCES})
    set(deps ${PNEU_LIB_DEPS} ${PNEU_UPPER_DEPS})
  endif()
  add_library(pneudrive_${layer}_objects OBJECT ${srcs})
  set_target_properties(pneudrive_${layer}_objects PROPERTIES
    POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)
  target_include_directories(pneudrive_${layer}_objects
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(pneudrive_${layer}_objects PRIVATE ${PNEU_WARNINGS})
  if(PNEU_HAVE_NO_SEMANTIC_INTERPOSITION)
    target_compile_options(pneudrive_${layer}_objects PRIVATE -fno-semantic-interposition)
  endif()
  if(PNEU_FAST_KERNELS)
    target_compile_definitions(pneudrive_${layer}_objects PRIVATE PNEU_FAST_KERNELS=1)
  endif()
  target_link_libraries(pneudrive_${layer}_objects PRIVATE ${deps})
endforeach()

add_library(pneudrive_core STATIC $<TARGET_OBJECTS:pneudrive_core_objects>)
add_library(pneudrive STATIC $<TARGET_OBJECTS:pneudrive_core_objects>
                             $<TARGET_OBJECTS:pneudrive_upper_objects>)
add_library(pneudrive_core_shared SHARED $<TARGET_OBJECTS:pneudrive_core_objects>)
add_library(pneudrive_shared SHARED $<TARGET_OBJECTS:pneudrive_upper_objects>)
# Link-time optimisation of the shared libraries (GCC, not in a sanitizer build): the objects
# carry GCC's intermediate code beside their machine code (fat LTO objects), and the shared
# libraries, which the pneudrive program and its commands run on, are optimised across the
# library's files at link time (the right-hand side's calls between src/circuit, src/gas and
# src/mech inlined). The static libraries (the tests, the FMU) link the machine code as before.
# The results are the same to the last bit (no contraction without -march, ISO C); the cost of
# a cycle falls by about 5 % (docs/performance.md, "Instructions per bench cycle").
string(FIND "${CMAKE_C_FLAGS} ${CMAKE_SHARED_LINKER_FLAGS}" "-fsanitize" PNEU_SANITIZED)
if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND PNEU_SANITIZED EQUAL -1)
  set(PNEU_LTO_DEFAULT ON)
else()
  set(PNEU_LTO_DEFAULT OFF)
endif()
option(PNEU_LTO "Link-time optimisation of the shared libraries (GCC)" ${PNEU_LTO_DEFAULT})
if(PNEU_LTO AND NOT CMAKE_C_COMPILER_ID STREQUAL "GNU")
  message(FATAL_ERROR "PNEU_LTO needs GCC (fat LTO objects); configure with -DPNEU_LTO=OFF")
endif()
if(PNEU_LTO)
  foreach(layer core upper)
    target_compile_options(pneudrive_${layer}_objects PRIVATE -flto=auto -ffat-lto-objects)
  endforeach()
  foreach(lib pneudrive_core_shared pneudrive_shared)
    target_link_options(${lib} PRIVATE -flto=auto)
  endforeach()
endif()
message(STATUS "link-time optimisation of the shared libraries (PNEU_LTO): ${PNEU_LTO}")

foreach(lib pneudrive_core pneudrive pneudrive_core_shared pneudrive_shared)
  target_include_directories(${lib}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${lib} PUBLIC m Threads::Threads)
endforeach()
target_link_libraries(pneudrive_core PRIVATE ${PNEU_LIB_DEPS})
target_link_libraries(pneudrive PRIVATE ${PNEU_LIB_DEPS} ${PNEU_UPPER_DEPS})
target_link_libraries(pneudrive_core_shared PRIVATE ${PNEU_LIB_DEPS})
target_link_libraries(pneudrive_shared PUBLIC pneudrive_core_shared
                      PRIVATE ${PNEU_LIB_DEPS} ${PNEU_UPPER_DEPS})
set_target_properties(pneudrive_core_shared PROPERTIES
  OUTPUT_NAME pneudrive_core VERSION ${PROJECT_VERSION} SOVERSION 0)
set_target_properties(pneudrive_shared PROPERTIES
  OUTPUT_NAME pneudrive VERSION ${PROJECT_VERSION} SOVERSION 0)
# --no-undefined proves each library names all it needs; a sanitizer build cannot have it (clang
# links its runtime into the program only, leaving __asan_*/__ubsan_* undefined in the libraries)
foreach(lib pneudrive_core_shared pneudrive_shared)
  if(PNEU_SANITIZED EQUAL -1)
    target_link_options(${lib} PRIVATE "-Wl,--no-undefined")
  endif()
  # static dependencies (SUNDIALS) stay inside: only the PNEU_API functions are exported
  target_link_options(${lib} PRIVATE "-Wl,--as-needed" "-Wl,--exclude-libs,ALL")
  if(PNEU_HAVE_BSYMBOLIC_FUNCTIONS)
    target_link_options(${lib} PRIVATE "-Wl,-Bsymbolic-functions")
  endif()
endforeach()

# The pneudrive program: its own commands (run, check, params, convert) link the core library
# alone; the others are the module pneudrive-commands.so, opened when used (cli/lazy.c). The
# program exports its symbols (cli_error, cli_opt, ...) for the module.
set(PNEU_CLI_CORE_SOURCES cli/main.c cli/lazy.c cli/options.c cli/outputs.c cli/report.c
    cli/cmd_run.c cli/cmd_check.c cli/cmd_params.c cli/cmd_convert.c cli/units.c)
file(GLOB PNEU_CLI_SOURCES CONFIGURE_DEPENDS cli/*.c)
list(REMOVE_ITEM PNEU_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.c)
foreach(f ${PNEU_CLI_CORE_SOURCES})
  list(REMOVE_ITEM PNEU_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
add_executable(pneudrive_cli ${PNEU_CLI_CORE_SOURCES})
set_target_properties(pneudrive_cli PROPERTIES OUTPUT_NAME pneudrive ENABLE_EXPORTS ON
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_compile_options(pneudrive_cli PRIVATE ${PNEU_WARNINGS})
target_link_libraries(pneudrive_cli PRIVATE pneudrive_core_shared ${CMAKE_DL_LIBS})
target_link_options(pneudrive_cli PRIVATE "-Wl,--as-needed")
add_library(pneudrive_commands MODULE ${PNEU_CLI_SOURCES})
set_target_properties(pneudrive_commands PROPERTIES PREFIX "" OUTPUT_NAME pneudrive-commands
  C_VISIBILITY_PRESET hidden INSTALL_RPATH "$ORIGIN/..")
target_compile_options(pneudrive_commands PRIVATE ${PNEU_WARNINGS})
target_link_libraries(pneudrive_commands PRIVATE pneudrive_shared)
foreach(t pneudrive_cli pneudrive_commands)
  target_compile_definitions(${t} PRIVATE
    PNEU_MODULE_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/pneudrive"
    PNEU_MODULE_FROM_BIN="../${CMAKE_INSTALL_LIBDIR}/pneudrive")
endforeach()
add_dependencies(pneudrive_cli pneudrive_commands)
install(TARGETS pneudrive_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/pneudrive)
# Runs across machines (cli/mpi.c, docs/cluster.md): `mpirun -n N pneudrive robust|sweep` splits
# the samples across the ranks; an optional feature, on where MPI is found (Debian: libopenmpi-dev).
find_package(MPI COMPONENTS C QUIET)
option(PNEU_MPI "robust and sweep split their samples across MPI ranks under mpirun" ${MPI_C_FOUND})
if(PNEU_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "PNEU_MPI needs MPI for C (Debian: libopenmpi-dev); configure with -DPNEU_MPI=OFF")
  endif()
  target_link_libraries(pneudrive_commands PRIVATE MPI::MPI_C)
  target_compile_definitions(pneudrive_commands PRIVATE PNEU_HAVE_MPI=1)
endif()
message(STATUS "MPI (PNEU_MPI): ${PNEU_MPI}")

# The drive as a Functional Mock-up Unit (docs/fmu.md): a module of the library's objects (from
# the static library, so only what the FMU needs is linked) that exports the fmi3* and fmi2*
# functions only (src/fmu/fmu.map); `pneudrive fmu` finds it beside itself or in
# LIBDIR/pneudrive and zips it with libzip.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
file(GLOB PNEU_FMU_SOURCES CONFIGURE_DEPENDS src/fmu/*.c)
add_library(pneudrive_fmu MODULE ${PNEU_FMU_SOURCES})
set_target_properties(pneudrive_fmu PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/fmu/fmu.map)
target_include_directories(pneudrive_fmu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(pneudrive_fmu PRIVATE ${PNEU_WARNINGS})
# the static copies come before the core's own (shared) dependencies, which --as-needed then
# drops; src/fmu/fmu_units.c stands in for the core's udunits2 conversion (the FMU reads SI
# numbers only), so udunits2 and expat are not linked at all
target_link_libraries(pneudrive_fmu PRIVATE pneudrive_core ${PNEU_FMU_STATIC_DEPS} ${PNEU_LIB_DEPS})
target_link_options(pneudrive_fmu PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/fmu/fmu.map -Wl,--as-needed)
target_link_libraries(pneudrive_commands PRIVATE PkgConfig::LIBZIP)
target_compile_definitions(pneudrive_commands PRIVATE
  PNEU_FMU_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/pneudrive")
add_dependencies(pneudrive_cli pneudrive_fmu)
install(TARGETS pneudrive_fmu LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/pneudrive)

install(TARGETS pneudrive_core pneudrive pneudrive_core_shared pneudrive_shared pneudrive_cli)
install(DIRECTORY include/pneudrive DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES docs/pneudrive.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
# pkg-config file, relocatable: its prefix is found from its own place (${pcfiledir}), so a
# `cmake --install --prefix DIR` elsewhere than CMAKE_INSTALL_PREFIX still gives a working file.
file(RELATIVE_PATH PNEU_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" PNEU_PC_TO_PREFIX "${PNEU_PC_TO_PREFIX}")
foreach(dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    set(PNEU_PC_${dir} "${CMAKE_INSTALL_${dir}}")
  else()
    set(PNEU_PC_${dir} "\${prefix}/${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()
configure_file(pneudrive.pc.in ${CMAKE_CURRENT_BINARY_DIR}/pneudrive.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pneudrive.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

add_subdirectory(examples/plc)

if(PNEU_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
