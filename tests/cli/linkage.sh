# The layering of the libraries (CMakeLists.txt, docs/performance.md "Fast start"): the core
# library, the FMU and the pneudrive program link none of the layers above the core (PLplot,
# Graphviz, matio, NLopt, libmodbus, MPI, libzip) and nothing but what their layer allows, and a `run -o FILE.csv` loads neither them
# nor the commands module; a command of the upper layer (graph) does load the module. The
# libraries are found beside the program (the build tree).
. "$2/tests/cli/lib.sh"

DIR=$(dirname "$BIN")
command -v readelf >/dev/null 2>&1 || { fail "readelf (binutils) not found"; finish; }

upper='plplot|gvc|cgraph|matio|hdf5|nlopt|modbus|mpi|libzip|pneudrive-commands|libpneudrive\.so'
# and what each may link at all (issue 23 item 5: the core links SUNDIALS, which is inside it
# unless PNEU_SYSTEM_SUNDIALS, and the parameter/JSON/unit layer, Jansson and udunits2; the FMU
# the core alone, with its static SUNDIALS and Jansson; the program the core): any other
# library fails, not only the upper layer's
libc='libc\.so|libm\.so|libpthread\.so|libdl\.so|librt\.so|ld-linux|libgcc_s\.so|lib[atlm]san\.so|libubsan\.so|libclang_rt'  # and a sanitizer's runtime
sys='libsundials_[a-z_]*\.so|libjansson\.so' # PNEU_SYSTEM_SUNDIALS: the FMU links these shared
allowed_core="^($libc|libjansson\.so|libudunits2\.so|libsundials_[a-z_]*\.so)"
allowed_fmu="^($libc|$sys)"
allowed_bin="^($libc|libpneudrive_core\.so)"
for f in "$BIN" "$DIR/libpneudrive_core.so" "$DIR/pneudrive_fmu.so"; do
  readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' > "$T/needed"
  case "$f" in
    *core.so) allowed=$allowed_core ;;
    *fmu.so) allowed=$allowed_fmu ;;
    *) allowed=$allowed_bin ;;
  esac
  if grep -E "$upper" "$T/needed" > "$T/bad"; then
    fail "$(basename "$f") links a layer above the core: $(tr '\n' ' ' < "$T/bad")"
  elif grep -Ev "$allowed" "$T/needed" > "$T/bad"; then
    fail "$(basename "$f") links a library beyond its layer's: $(tr '\n' ' ' < "$T/bad")"
  else
    ok "$(basename "$f") links: $(tr '\n' ' ' < "$T/needed")"
  fi
done

# what a run maps (the dynamic loader's list of the files it opens)
if LD_DEBUG=files "$BIN" run "$SRC/examples/paper.json" -q -o "$T/x.csv" 2> "$T/run.log" &&
    [ -s "$T/x.csv" ]; then
  n=$(grep -c 'file=' "$T/run.log")
  if grep -E "file=[^ ]*($upper)" "$T/run.log" > "$T/bad"; then
    fail "run -o x.csv loads a layer above the core: $(head -3 "$T/bad")"
  else ok "run -o x.csv loads $n files, none above the core"; fi
else
  fail "run -o x.csv failed: $(tail -3 "$T/run.log")"
fi
if LD_DEBUG=files "$BIN" graph "$SRC/examples/paper.json" -o "$T/g.dot" 2> "$T/graph.log" &&
    grep -q 'file=[^ ]*pneudrive-commands' "$T/graph.log" && [ -s "$T/g.dot" ]; then
  ok "graph loads the commands module and writes its file"
else
  fail "graph did not run through the commands module: $(grep -v 'file=' "$T/graph.log" | tail -3)"
fi

finish
