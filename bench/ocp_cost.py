#!/usr/bin/env python3
"""The cost of `pneudrive optimal --method direct` on the reference drive as a ratio to one cycle
(issue 25 item 3: at most 2,000 cycles), measured two ways, both independent of the machine's
load:

1. cycles counted: the model runs the call makes, from its JSON (`cycles`: the whole call, AFE,
   multi-switch, ABCDE, direct method, traces; `direct.cycles`: the direct method's own);
2. instructions counted by callgrind: the whole `optimal --method direct` process divided by the
   instructions of one cycle, the marginal cost of a cycle of `pneudrive bench` on the same drive
   ((I(bench --repeat N2) - I(bench --repeat N1)) / (N2 - N1), BDF, no trace: what a search's
   run costs; the process start, parsing and bench's reference runs cancel).

usage: ocp_cost.py --pneudrive BUILD/pneudrive [--switches N] [--no-callgrind]

Without --switches the call is the default one: the direct method starts from the fastest of
the 2-, 3- and 4-switch searches, all three counted.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def instructions(cmd):
    """Instructions of one process under callgrind (its "Collected" total)."""
    with tempfile.TemporaryDirectory() as d:
        p = subprocess.run(["valgrind", "--tool=callgrind",
                            "--callgrind-out-file=" + os.path.join(d, "cg.out"), *cmd],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if p.returncode != 0:
            sys.exit("callgrind failed: " + " ".join(cmd) + "\n" + p.stderr[-2000:])
        m = re.search(r"Collected : (\d+)", p.stderr)
        if not m:
            sys.exit("no instruction count from callgrind:\n" + p.stderr[-2000:])
        return int(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pneudrive", required=True)
    ap.add_argument("--config", default=os.path.join(ROOT, "examples", "afe.json"))
    ap.add_argument("--switches", type=int, default=0)
    ap.add_argument("--n1", type=int, default=5)
    ap.add_argument("--n2", type=int, default=25)
    ap.add_argument("--no-callgrind", action="store_true")
    a = ap.parse_args()
    opt = [a.pneudrive, "optimal", a.config, "--method", "direct"]
    if a.switches:
        opt += ["--switches", str(a.switches)]
    out = subprocess.run(opt + ["--json"], check=True, capture_output=True, text=True).stdout
    js = json.loads(out)
    cycles, direct = js["cycles"], js["direct"]["cycles"]
    asked = f" --switches {a.switches}" if a.switches else f" (start: {js['switches']} switches)"
    print(f"optimal --method direct{asked} on {os.path.relpath(a.config, ROOT)}:"
          f" t_ocp {js['t_ocp_s']:.7f} s (multi-switch {js['t_multi_s']:.7f} s)")
    print(f"  cycles counted (JSON): {cycles} for the whole call, {direct} of the direct method"
          f" (at most 2000: {'yes' if cycles <= 2000 else 'NO'})")
    if a.no_callgrind or not shutil.which("valgrind"):
        print("  instructions: not measured (--no-callgrind or no valgrind)")
        return
    bench = [a.pneudrive, "bench", "--solver", "bdf", a.config]
    i1 = instructions(bench[:2] + ["--repeat", str(a.n1)] + bench[2:])
    i2 = instructions(bench[:2] + ["--repeat", str(a.n2)] + bench[2:])
    per_cycle = (i2 - i1) / (a.n2 - a.n1)
    total = instructions(opt + ["-q"])
    ratio = total / per_cycle
    print(f"  instructions (callgrind): one bench cycle {per_cycle / 1e6:.2f} M (marginal, "
          f"repeat {a.n1} -> {a.n2}); optimal --method direct {total / 1e6:.0f} M: "
          f"{ratio:.0f} cycles (at most 2000: {'yes' if ratio <= 2000 else 'NO'})")


if __name__ == "__main__":
    main()
