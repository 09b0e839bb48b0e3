# The layers' include rules, checked on the sources (cmake -DSRC=<source dir> -P layering.cmake).
#
#   src/trace/                       the bottom: only pneudrive/{export,status,trace}.h
#   src/circuit/ src/solve/ src/control/
#                                    no io or cli header: neither src/io/*, cli/*, nor the public
#                                    headers that the io layer implements (io.h, output.h,
#                                    report.h) or that sit above the solver (fit.h, sweep.h,
#                                    robust.h, study_plot.h, the umbrella pneudrive.h)
#   src/circuit/ src/control/ src/gas/ src/mech/
#                                    no solver header (solve/*, pneudrive/sim.h): the vocabulary
#                                    they share with the solver is pneudrive/trace.h
#   src/io/                          no header of the fitting layer: neither its private ones
#                                    (src/fit/*) nor the public fit.h, sweep.h, robust.h,
#                                    study_plot.h or the umbrella pneudrive.h: fit reads its
#                                    inputs with io's scanners and draws its studies' charts with
#                                    io's plot kit (src/fit/study_plot.c), not the other way round
#   include/pneudrive/{io,output,report,graph}.h
#                                    the public headers the io layer implements: none of the
#                                    fitting layer's public headers either (io must not know
#                                    fit's types; issue 23 item 5)
#   cli/                             only the public API (pneudrive/*.h), its own cli.h and
#                                    system headers ("<...>")
#   the core library (CMakeLists.txt: every library source but the upper layer's src/io/plot*.c,
#   graph.c, graph_drawing.c, matfile.c, src/fit/, src/plant/)
#                                    no header of the upper layer (io/plot.h, io/plot_kit.h,
#                                    fit/, plant/) and
#                                    no header of PLplot, Graphviz, matio, NLopt, libmodbus or
#                                    MPI, so that it links SUNDIALS, Jansson and udunits2 only
#
# Each violation is printed as file:line: the include line; any violation fails the test.
cmake_policy(SET CMP0057 NEW)
if(SRC)
  get_filename_component(SRC "${SRC}" ABSOLUTE)
endif()
if(NOT SRC)
  message(FATAL_ERROR "usage: cmake -DSRC=<source dir> -P layering.cmake")
endif()

set(violations 0)

# check(<glob dirs> <rule name> <regex of a forbidden quoted include> <regex of an allowed one>)
# A quoted include ("...") is forbidden if it matches FORBID, or, when ALLOW is not empty, if it
# does not match ALLOW. Angle-bracket includes are system headers and always allowed.
function(check dirs rule forbid allow)
  foreach(dir ${dirs})
    if(dir MATCHES "\\.[ch]$") # one file
      set(files "")
      if(EXISTS "${SRC}/${dir}")
        set(files "${SRC}/${dir}")
      endif()
    else()
      file(GLOB files "${SRC}/${dir}/*.c" "${SRC}/${dir}/*.h")
    endif()
    foreach(f ${files})
      # One list element per line, empty lines kept (the line numbers stay true); ';', '[' and
      # ']' would split or join list elements, so they are replaced first.
      file(READ "${f}" text)
      string(REGEX REPLACE "[][;]" "_" text "${text}")
      string(REPLACE "\n" ";" lines "${text}")
      set(n 0)
      foreach(line IN LISTS lines)
        math(EXPR n "${n} + 1")
        if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"")
          set(inc "${CMAKE_MATCH_1}")
          set(bad FALSE)
          if(NOT forbid STREQUAL "" AND inc MATCHES "${forbid}")
            set(bad TRUE)
          endif()
          if(NOT allow STREQUAL "" AND NOT inc MATCHES "${allow}")
            set(bad TRUE)
          endif()
          if(bad)
            file(RELATIVE_PATH rel "${SRC}" "${f}")
            message("${rel}:${n}: ${rule}: ${line}")
            math(EXPR violations "${violations} + 1")
          endif()
        endif()
      endforeach()
    endforeach()
  endforeach()
  set(violations ${violations} PARENT_SCOPE)
endfunction()

check("src/trace" "the trace module is the bottom layer" ""
      "^pneudrive/(export|status|trace)\\.h$")
check("src/circuit;src/solve;src/control" "no io or cli header below io"
      "^(io/|cli/|cli\\.h$|pneudrive/(io|output|report|fit|sweep|robust|study_plot|pneudrive)\\.h$)" "")
check("src/circuit;src/control;src/gas;src/mech" "no solver header below the solver"
      "^(solve/|pneudrive/sim\\.h$)" "")
set(fit_headers "pneudrive/(fit|sweep|robust|study_plot|pneudrive)\\.h$")
check("src/io" "io is below the fitting layer" "^(fit/|${fit_headers})" "")
check("include/pneudrive/io.h;include/pneudrive/output.h;include/pneudrive/report.h;include/pneudrive/graph.h"
      "the io layer's public headers carry no fitting type" "^${fit_headers}" "")
check("cli" "the CLI uses the public API only" "" "^(pneudrive/[a-z_]+\\.h|cli\\.h)$")

# The core library's sources: the upper layer's headers and libraries stay out of them.
set(upper_files "src/io/plot.c;src/io/plot_labels.c;src/io/graph.c;src/io/graph_drawing.c;src/io/graph_drawing.h;src/io/matfile.c;src/io/plot.h;src/io/plot_kit.h;src/io/plot_labels.h")
foreach(dir src/trace src/gas src/mech src/control src/circuit src/solve src/io)
  file(GLOB files "${SRC}/${dir}/*.c" "${SRC}/${dir}/*.h")
  foreach(f ${files})
    file(RELATIVE_PATH rel "${SRC}" "${f}")
    if(rel IN_LIST upper_files)
      continue()
    endif()
    file(STRINGS "${f}" incs REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS incs)
      if(line MATCHES "include[ \t]*[<\"](io/plot(_kit)?\\.h|fit/|plant/|plplot|matio|nlopt|graphviz/|gvc|cgraph|modbus|mpi\\.h)")
        message("${rel}: the core library includes a header of the layer above it: ${line}")
        math(EXPR violations "${violations} + 1")
      endif()
    endforeach()
  endforeach()
endforeach()

# The circuit (src/circuit/drive.h, about 83 KB) is built in place once per parameter set and
# passed by pointer: no parameter, return value or local variable of type pneu_circuit. Its two
# owners hold it as their member "pneu_circuit c;": the simulation (src/solve/sim.c) and the
# model (src/circuit/model.c). A struct assignment through pointers (*a = *b) is not seen here.
set(circuit_owners "src/solve/sim.c;src/circuit/model.c")
foreach(dir src/trace src/gas src/mech src/control src/circuit src/solve src/io src/fit src/plant
            src/fmu cli)
  file(GLOB files "${SRC}/${dir}/*.c" "${SRC}/${dir}/*.h")
  foreach(f ${files})
    file(RELATIVE_PATH rel "${SRC}" "${f}")
    file(STRINGS "${f}" uses REGEX "pneu_circuit[ \t]+[A-Za-z_]")
    foreach(line IN LISTS uses)
      if(rel IN_LIST circuit_owners AND line MATCHES "^  pneu_circuit c;")
        continue()
      endif()
      if(line MATCHES "(^|[(,;{])[ \t]*(static[ \t]+)?(const[ \t]+)?pneu_circuit[ \t]+[A-Za-z_]")
        message("${rel}: a pneu_circuit by value (pass a pointer; build it once): ${line}")
        math(EXPR violations "${violations} + 1")
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations GREATER 0)
  message(FATAL_ERROR "${violations} include(s) or copies break the layering (see above)")
endif()
message(STATUS "layering: all includes follow the rules")
