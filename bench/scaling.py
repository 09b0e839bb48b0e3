#!/usr/bin/env python3
"""How the cost of a cycle grows with stroke length and with tolerance (docs/performance.md).

  bench/scaling.py [--pneudrive build-bench/pneudrive] [--repeat 50] [--peer]

Stroke: 0.4 m (the article) to 3 m; the switching points x_slow, x_brake, x_close, the target and
the jet nozzles' area tables are scaled with the stroke, sim.t_end too. Tolerance: rtol = atol
from 1e-4 to 1e-10 on examples/paper.json. --peer adds the SciPy LSODA peer to the tolerance
sweep (work-precision). Prints Markdown tables.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER = os.path.join(ROOT, "examples", "paper.json")


def bench(pd, configs, args):
    out = subprocess.run([pd, "bench", "--json", *args, *configs], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)["runs"]


def stroke_sets(L):
    s = L / 0.4
    a1, a2 = math.pi * 0.002 ** 2 / 4, math.pi * 0.006 ** 2 / 4
    tab = lambda b1, b2, a: f"[[0, {a!r}], [{b1 * s!r}, {a!r}], [{b2 * s!r}, {0.01 * a!r}]]"
    sets = {"cylinder.stroke": L, "control.x_slow": 0.31 * s, "control.x_brake": 0.363 * s,
            "control.x_close": 0.3677 * s, "control.x_target": 0.363 * s, "sim.t_end": 1.0 * s}
    out = []
    for k, v in sets.items():
        out += ["--set", f"{k}={v!r}"]
    out += ["--set", "valve.nozzle1_area=" + tab(0.306, 0.31, a1)]
    out += ["--set", "valve.nozzle2_area=" + tab(0.359, 0.363, a2)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pneudrive", default=os.path.join(ROOT, "build-bench", "pneudrive"))
    ap.add_argument("--repeat", type=int, default=50)
    ap.add_argument("--peer", action="store_true", help="add SciPy LSODA to the tolerance sweep")
    a = ap.parse_args()
    pd = a.pneudrive

    print("### Cost against stroke length (program level, rtol = atol = 1e-6)\n")
    print("| stroke m | solver | median µs | min µs | RTF | steps | RHS | Jac | events | "
          "t_stop s | µs per m | max\\|Δx\\| m |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for L in (0.4, 0.8, 1.5, 2.0, 3.0):
        for r in bench(pd, [PAPER], ["--repeat", str(a.repeat), "--rtol", "1e-6",
                                     *stroke_sets(L)]):
            print(f"| {L:g} | {r['solver']} | {r['us_per_cycle_median']:.0f} | "
                  f"{r['us_per_cycle_min']:.0f} | {r['realtime_factor']:.0f} | {r['steps']} | "
                  f"{r['rhs_evals']} | {r['jac_evals']} | {r['events']} | {r['t_stop_s']:.3f} | "
                  f"{r['us_per_cycle_median'] / L:.0f} | {r['max_dx_m']:.1e} |")
        sys.stdout.flush()

    print("\n### Cost against tolerance (examples/paper.json, rtol = atol)\n")
    print("| rtol | solver | median µs | min µs | RTF | steps | RHS | Jac | max\\|Δx\\| m | "
          "max\\|ΔP1\\| Pa |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for rtol in ("1e-4", "1e-5", "1e-6", "1e-7", "1e-8", "1e-9", "1e-10"):
        for r in bench(pd, [PAPER], ["--repeat", str(a.repeat), "--rtol", rtol]):
            print(f"| {rtol} | {r['solver']} | {r['us_per_cycle_median']:.0f} | "
                  f"{r['us_per_cycle_min']:.0f} | {r['realtime_factor']:.0f} | {r['steps']} | "
                  f"{r['rhs_evals']} | {r['jac_evals']} | {r['max_dx_m']:.1e} | "
                  f"{r['max_dp1_Pa']:.1e} |")
        sys.stdout.flush()

    if a.peer:
        import numpy as np  # noqa: E402  (Debian python3-numpy)
        sys.path.insert(0, HERE)
        sys.dont_write_bytecode = True  # no __pycache__ in the source tree
        from compare import maxdiff, read_csv_trace  # noqa: E402
        ref_csv = os.path.join(ROOT, "out", "bench", "scaling_ref.csv")
        os.makedirs(os.path.dirname(ref_csv), exist_ok=True)
        subprocess.run([pd, "run", PAPER, "-q", "--dt-out", "1e-4", "--rtol", "1e-10", "--atol",
                        "1e-10", "-o", ref_csv], check=True)
        ref = read_csv_trace(ref_csv)
        print("\n### SciPy LSODA peer against tolerance (work-precision)\n")
        print("| rtol | median µs | min µs | RHS | Jac | max\\|Δx\\| m vs pneudrive reference |")
        print("|---|---|---|---|---|---|")
        for rtol in ("1e-5", "1e-6", "1e-7", "1e-8"):
            js = os.path.join(ROOT, "out", "bench", f"scaling_peer_{rtol}.json")
            subprocess.run([sys.executable, os.path.join(HERE, "peer_scipy.py"), PAPER,
                            "--pneudrive", pd, "--repeat", "3", "--rtol", rtol, "--method",
                            "LSODA", "--json", js], check=True, stderr=subprocess.DEVNULL)
            with open(js, encoding="utf-8") as f:
                p = json.load(f)["runs"][0]
            tr = {k: np.array(v) for k, v in p["trace"].items()}
            print(f"| {rtol} | {p['us_per_cycle_median']:.0f} | {p['us_per_cycle_min']:.0f} | "
                  f"{p['nfev']} | {p['njev']} | {maxdiff(tr, ref, 'x', 1e-4):.1e} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
