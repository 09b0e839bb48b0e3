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
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(UDUNITS REQUIRED IMPORTED_TARGET udunits)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
find_package(Threads REQUIRED)

set(PNEU_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(PNEU_WERROR)
  list(APPEND PNEU_WARNINGS -Werror)
endif()

# The library, one folder per layer (see docs/architecture in README).
file(GLOB PNEU_LIB_SOURCES CONFIGURE_DEPENDS
  src/trace/*.c src/gas/*.c src/mech/*.c src/valve/*.c src/control/*.c src/circuit/*.c src/solve/*.c src/fit/*.c
  src/io/*.c)
add_library(pneudrive ${PNEU_LIB_SOURCES})
target_include_directories(pneudrive
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(pneudrive PRIVATE ${PNEU_WARNINGS})
target_link_libraries(pneudrive
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          PkgConfig::JANSSON PkgConfig::UDUNITS PkgConfig::PLPLOT PkgConfig::MATIO PkgConfig::NLOPT
  PUBLIC m Threads::Threads)
set_target_properties(pneudrive PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

file(GLOB PNEU_CLI_SOURCES CONFIGURE_DEPENDS cli/*.c)
add_executable(pneudrive_cli ${PNEU_CLI_SOURCES})
set_target_properties(pneudrive_cli PROPERTIES OUTPUT_NAME pneudrive)
target_include_directories(pneudrive_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(pneudrive_cli PRIVATE ${PNEU_WARNINGS})
target_link_libraries(pneudrive_cli PRIVATE pneudrive)

install(TARGETS pneudrive pneudrive_cli)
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

if(PNEU_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
