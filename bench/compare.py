#!/usr/bin/env python3
"""`make bench`: pneudrive (BDF, RK45) side by side with the independent SciPy peer.

1. `pneudrive bench --json` on examples/paper.json (and examples/paper_circuit.json if present):
   median/min µs per cycle, solver statistics, accuracy against BDF at rtol 1e-10.
2. `pneudrive run -o` traces on a 1e-4 s grid: BDF and RK45 at the benchmark tolerance and the
   rtol-1e-10 reference.
3. bench/peer_scipy.py on paper.json at the same tolerance (LSODA and Radau): µs per cycle and
   its trace.
5. robust (issue 13): its cost per sample against bench's cycle, and 2 threads against 1.
4. One table: time per cycle, how many times slower than pneudrive BDF, accuracy against the
   reference (max |Δx|, max |ΔP1|), agreement with pneudrive BDF (max |Δx|, max |ΔP1|, stop time
   and stop position differences), then the issue's targets.
"""
import argparse
import csv
import json
import os
import subprocess
import time
import sys
import tempfile

try:
    import numpy as np
except ImportError:  # pragma: no cover
    sys.exit("bench: NumPy missing: use Debian's /usr/bin/python3 (python3-numpy, scripts/setup.sh)")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(cmd, **kw):
    print("+ " + " ".join(cmd), file=sys.stderr)
    return subprocess.run(cmd, check=True, **kw)


def read_csv_trace(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    col = lambda name: np.array([float(r[name]) for r in rows])
    return {"time": col("time_s"), "x": col("x_m"), "p1": col("p1_Pa")}


def maxdiff(a, b, key, dt):
    """max |a - b| of trace column `key` on the common grid k·dt (both linearly interpolated)."""
    t_end = min(a["time"][-1], b["time"][-1])
    grid = np.append(np.arange(0.0, t_end, dt), t_end)
    return float(np.max(np.abs(np.interp(grid, a["time"], a[key]) -
                               np.interp(grid, b["time"], b[key]))))


def fmt(v, spec):
    if v is None or (isinstance(v, float) and v != v):
        return "-".rjust(int(spec.split(".")[0]))
    return format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pneudrive", default=os.path.join(ROOT, "build-bench", "pneudrive"))
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--repeat", type=int, default=200, help="pneudrive timed cycles")
    ap.add_argument("--peer-repeat", type=int, default=10, help="SciPy timed cycles")
    ap.add_argument("--dt", type=float, default=1e-4, help="comparison grid [s]")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench"),
                    help="folder for the JSON and CSV results")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    paper = os.path.join(ROOT, "examples", "paper.json")
    circuit = os.path.join(ROOT, "examples", "paper_circuit.json")
    configs = [paper] + ([circuit] if os.path.exists(circuit) else [])
    tol = ["--rtol", repr(a.rtol), "--atol", repr(a.rtol)]

    bench_json = os.path.join(a.out, "pneudrive_bench.json")
    run([a.pneudrive, "bench", "--json", "--repeat", str(a.repeat), "--rtol", repr(a.rtol),
         "--dt-cmp", repr(a.dt), "-o", bench_json, *configs], stdout=subprocess.DEVNULL)
    with open(bench_json, encoding="utf-8") as f:
        bench = json.load(f)["runs"]
    # work-precision: pneudrive BDF one decade tighter, for the equal-accuracy comparison
    tight_json = os.path.join(a.out, "pneudrive_bench_tight.json")
    run([a.pneudrive, "bench", "--json", "--repeat", str(a.repeat), "--solver", "bdf", "--rtol",
         repr(a.rtol / 10), "--dt-cmp", repr(a.dt), "-o", tight_json, paper],
        stdout=subprocess.DEVNULL)
    with open(tight_json, encoding="utf-8") as f:
        tight = json.load(f)["runs"][0]

    traces = {}
    for name, extra in (("bdf", ["--solver", "bdf", *tol]), ("rk45", ["--solver", "rk45", *tol]),
                        ("ref", ["--solver", "bdf", "--rtol", "1e-10", "--atol", "1e-10"])):
        path = os.path.join(a.out, f"pneudrive_{name}.csv")
        run([a.pneudrive, "run", paper, "-q", "--dt-out", repr(a.dt), "-o", path, *extra])
        traces[name] = read_csv_trace(path)

    peer_json = os.path.join(a.out, "scipy_peer.json")
    run([sys.executable, os.path.join(HERE, "peer_scipy.py"), paper, "--pneudrive", a.pneudrive,
         "--repeat", str(a.peer_repeat), "--rtol", repr(a.rtol), "--dt-out", repr(a.dt),
         "--json", peer_json])
    with open(peer_json, encoding="utf-8") as f:
        peer = json.load(f)["runs"]

    paper_rows = {r["solver"]: r for r in bench if r["config"] == paper}
    bdf = paper_rows["bdf"]
    rows = []
    for s in ("bdf", "rk45"):
        r = paper_rows[s]
        tr = traces[s]
        rows.append({"name": f"pneudrive {s}", "us": r["us_per_cycle_median"],
                     "us_min": r["us_per_cycle_min"], "dx_ref": r["max_dx_m"],
                     "dp_ref": r["max_dp1_Pa"],
                     "dx_bdf": maxdiff(tr, traces["bdf"], "x", a.dt),
                     "dp_bdf": maxdiff(tr, traces["bdf"], "p1", a.dt),
                     "dts": r["t_stop_s"] - bdf["t_stop_s"], "dxs": r["x_stop_m"] - bdf["x_stop_m"],
                     "rhs": r["rhs_evals"], "jac": r["jac_evals"]})
    rows.append({"name": "pneudrive bdf/10", "us": tight["us_per_cycle_median"],
                 "us_min": tight["us_per_cycle_min"], "dx_ref": tight["max_dx_m"],
                 "dp_ref": tight["max_dp1_Pa"], "dx_bdf": None, "dp_bdf": None,
                 "dts": tight["t_stop_s"] - bdf["t_stop_s"],
                 "dxs": tight["x_stop_m"] - bdf["x_stop_m"], "rhs": tight["rhs_evals"],
                 "jac": tight["jac_evals"]})
    for p in peer:
        tr = {k: np.array(v) for k, v in p["trace"].items()}
        rows.append({"name": f"scipy {p['solver']}", "us": p["us_per_cycle_median"],
                     "us_min": p["us_per_cycle_min"],
                     "dx_ref": maxdiff(tr, traces["ref"], "x", a.dt),
                     "dp_ref": maxdiff(tr, traces["ref"], "p1", a.dt),
                     "dx_bdf": maxdiff(tr, traces["bdf"], "x", a.dt),
                     "dp_bdf": maxdiff(tr, traces["bdf"], "p1", a.dt),
                     "dts": p["t_stop"] - bdf["t_stop_s"], "dxs": p["x_stop"] - bdf["x_stop_m"],
                     "rhs": p["nfev"], "jac": p["njev"]})

    print()
    print(f"pneudrive vs SciPy: {os.path.relpath(paper, ROOT)}, program level, rtol = atol = "
          f"{a.rtol:g} (atol relative to each state's scale)")
    print(f"medians of {a.repeat} (pneudrive) / {a.peer_repeat} (SciPy) cycles; accuracy on a "
          f"{a.dt:g} s grid against pneudrive BDF at rtol 1e-10; bdf/10: BDF at rtol "
          f"{a.rtol / 10:g}")
    head = (f"{'solver':16s} {'us/cycle':>10s} {'min us':>10s} {'x bdf':>7s} {'RHS':>6s} "
            f"{'Jac':>4s} | {'ref: max|dx|':>12s} {'max|dP1|':>9s} | {'bdf: max|dx|':>12s} "
            f"{'max|dP1|':>9s} {'dt_stop':>9s} {'dx_stop':>9s}")
    units = (f"{'':16s} {'':>10s} {'':>10s} {'':>7s} {'':>6s} {'':>4s} | {'m':>12s} {'Pa':>9s} | "
             f"{'m':>12s} {'Pa':>9s} {'s':>9s} {'m':>9s}")
    print(head)
    print(units)
    print("-" * len(head))
    for r in rows:
        print(f"{r['name']:16s} {r['us']:10.1f} {r['us_min']:10.1f} {r['us'] / bdf['us_per_cycle_median']:7.1f} "
              f"{r['rhs']:6d} {r['jac']:4d} | {fmt(r['dx_ref'], '12.2e')} {fmt(r['dp_ref'], '9.2e')} | "
              f"{fmt(r['dx_bdf'], '12.2e')} {fmt(r['dp_bdf'], '9.2e')} {fmt(r['dts'], '9.1e')} "
              f"{fmt(r['dxs'], '9.1e')}")
    others = [r for r in bench if r["config"] != paper]
    for r in others:
        print(f"{'pneudrive ' + r['solver']:16s} {r['us_per_cycle_median']:10.1f} "
              f"{r['us_per_cycle_min']:10.1f} {'':>7s} {r['rhs_evals']:6d} {r['jac_evals']:4d} | "
              f"{fmt(r['max_dx_m'], '12.2e')} {fmt(r['max_dp1_Pa'], '9.2e')} |   "
              f"({os.path.relpath(r['config'], ROOT)}, {r['model']} level)")

    # targets of issue 5
    print()
    lsoda = next((r for r in rows if r["name"] == "scipy LSODA"), None)
    checks = [("program level BDF median <= 500 us", bdf["us_per_cycle_median"] <= 500.0,
               f"{bdf['us_per_cycle_median']:.0f} us")]
    circ = [r for r in others if r["solver"] == "bdf" and r["model"] == "circuit"]
    if circ:
        checks.append(("circuit level BDF median <= 2 ms", circ[0]["us_per_cycle_median"] <= 2000.0,
                       f"{circ[0]['us_per_cycle_median']:.0f} us"))
    if lsoda:
        ratio = lsoda["us"] / bdf["us_per_cycle_median"]
        checks.append((">= 50x faster than SciPy LSODA", ratio >= 50.0, f"{ratio:.0f}x"))
        checks.append(("accuracy at equal tolerance equal or better than LSODA (max|dx|)",
                       bdf["max_dx_m"] <= lsoda["dx_ref"],
                       f"{bdf['max_dx_m']:.2e} m vs {lsoda['dx_ref']:.2e} m"))
        best = bdf if bdf["max_dx_m"] <= lsoda["dx_ref"] else tight
        if best["max_dx_m"] <= lsoda["dx_ref"]:
            r2 = lsoda["us"] / best["us_per_cycle_median"]
            checks.append((f">= 50x faster than LSODA at equal or better accuracy (BDF rtol "
                           f"{best['rtol']:g})", r2 >= 50.0,
                           f"{r2:.0f}x, max|dx| {best['max_dx_m']:.2e} m vs {lsoda['dx_ref']:.2e} m"))
    checks.append(("max|dx| <= 1e-5 m vs rtol-1e-10 reference", bdf["max_dx_m"] <= 1e-5,
                   f"{bdf['max_dx_m']:.2e} m"))
    for what, ok, val in checks:
        print(f"  [{'met ' if ok else 'MISS'}] {what}: {val}")

    # issue 12: one `pneudrive optimal` run with one switch against one cycle of the same drive
    # (examples/afe.json, BDF), both timed in one `pneudrive bench --optimal` process
    afe = os.path.join(ROOT, "examples", "afe.json")
    opt_json = os.path.join(a.out, "pneudrive_optimal.json")
    run([a.pneudrive, "bench", "--json", "--optimal", "--solver", "bdf", "--repeat", str(a.repeat),
         "--rtol", repr(a.rtol), "--dt-cmp", repr(a.dt), "-o", opt_json, afe],
        stdout=subprocess.DEVNULL)
    with open(opt_json, encoding="utf-8") as f:
        o = json.load(f)["runs"][0]
    print(f"\noptimal, one switch, {os.path.relpath(afe, ROOT)} (BDF, medians, one process): one "
          f"cycle {o['us_per_cycle_median']:.1f} us; the search of F (with peaks, air, "
          f"sensitivities) {o['optimal_search_us'] / 1e3:.1f} ms = "
          f"{o['optimal_search_ratio']:.0f} cycles; with the maximum-principle check "
          f"{o['optimal_afe_us'] / 1e3:.1f} ms = {o['optimal_afe_ratio']:.0f} cycles; the whole "
          f"comparison (the trapezoid tuned too) {o['optimal_us'] / 1e3:.1f} ms = "
          f"{o['optimal_ratio']:.0f} cycles")
    for what, ok, val in (
            ("optimal, one switch (the search of F) <= 100 cycles",
             o["optimal_search_ratio"] <= 100.0, f"{o['optimal_search_ratio']:.0f}x"),
            ("... with the maximum-principle check <= 100 cycles",
             o["optimal_afe_ratio"] <= 100.0, f"{o['optimal_afe_ratio']:.0f}x"),
            ("... the whole comparison (trapezoid tuned) <= 100 cycles",
             o["optimal_ratio"] <= 100.0, f"{o['optimal_ratio']:.0f}x")):
        print(f"  [{'met ' if ok else 'MISS'}] {what}: {val}")

    # throughput of a parameter sweep on all cores (900 untraced cycles, wall clock)
    sweep_csv = os.path.join(a.out, "sweep.csv")
    t0 = time.perf_counter()
    run([a.pneudrive, "sweep", paper, "--vary", "control.x_slow:280mm:345mm:30",
         "--vary", "control.x_brake:346mm:366mm:30", "-q", "-o", sweep_csv])
    wall = time.perf_counter() - t0
    print(f"\nsweep, 30 x 30 grid of x_slow x x_brake on {os.cpu_count()} cores: 900 cycles in "
          f"{wall:.2f} s, {900 / wall:.0f} cycles/s (process start and CSV included)")
    robust_ratios(a, paper)
    print(f"\nresults: {os.path.relpath(a.out, ROOT)}/")


def child_cpu(cmd):
    """CPU seconds (user + system) of one child process."""
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def robust_ratios(a, paper, rounds=3, n1=100, n2=500):
    """Issue 13's targets, as ratios measured side by side in `rounds` interleaved rounds
    (the median of the rounds' ratios is kept):
    1. robust's cost per sample against bench's cycle, both as the marginal CPU time per cycle,
       (CPU(n2) - CPU(n1)) / (n2 - n1), which leaves out the process start, the parsing and
       bench's reference runs, and does not move with the machine's load as wall time does;
       robust on one thread over a disturbance without effect at the program level
       (control.dp_slow), so that every sample is the bench's cycle;
    2. robust's throughput on 2 threads against 1 over the issue's disturbances (mass 4-9 kg,
       supply 5.4-6.6 bar, F_ext 0-60 N), as samples per second of wall time (the run only,
       robust's own "seconds"): this one needs two idle cores to mean anything; beside it the
       CPU per sample on 2 threads against 1 (marginal, as above): the work the second thread
       adds (contention, the lock of the progress count), which bounds the speed-up on idle
       cores by 2 / that ratio.
    """
    same = ["--disturb", "control.dp_slow:0.5bar:1.5bar"]
    issue = ["--disturb", "carriage.mass:4kg:9kg", "--disturb", "gas.p_supply:5.4bar:6.6bar",
             "--disturb", "carriage.F_ext:0N:60N"]

    def robust_cmd(dist, n, jobs):
        return [a.pneudrive, "robust", paper, *dist, "--samples", str(n), "--jobs", str(jobs),
                "-q"]

    def bench_cmd(n):
        return [a.pneudrive, "bench", "--repeat", str(n), "--solver", "bdf", paper]

    def wall_per_sample(dist, n, jobs):
        out = subprocess.run(robust_cmd(dist, n, jobs)[:-1] + ["--json"], check=True,
                             capture_output=True, text=True).stdout
        return json.loads(out)["seconds"] / n

    rows = []
    for _ in range(rounds):
        b = (child_cpu(bench_cmd(n2)) - child_cpu(bench_cmd(n1))) / (n2 - n1)
        r = (child_cpu(robust_cmd(same, n2, 1)) - child_cpu(robust_cmd(same, n1, 1))) / (n2 - n1)
        w1 = wall_per_sample(issue, n2, 1)
        w2 = wall_per_sample(issue, n2, 2)
        c1 = (child_cpu(robust_cmd(issue, n2, 1)) - child_cpu(robust_cmd(issue, n1, 1))) / (n2 - n1)
        c2 = (child_cpu(robust_cmd(issue, n2, 2)) - child_cpu(robust_cmd(issue, n1, 2))) / (n2 - n1)
        rows.append((b, r, w1, w2, c1, c2))
    med = lambda v: float(np.median(np.array(v)))
    b, r, w1, w2, c1, c2 = (med([x[k] for x in rows]) for k in range(6))
    work = med([x[5] / x[4] for x in rows])
    cost = med([x[1] / x[0] for x in rows])
    speed = med([x[2] / x[3] for x in rows])
    print(f"\nrobust ({rounds} interleaved rounds, medians; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores)")
    print(f"  bench, CPU per cycle ({n2} - {n1} cycles):            {1e6 * b:9.1f} us")
    print(f"  robust, CPU per sample, 1 thread, the same cycle:     {1e6 * r:9.1f} us   "
          f"ratio {cost:.3f}")
    print(f"  robust, wall per sample, issue's box, 1 thread:       {1e6 * w1:9.1f} us")
    print(f"  robust, wall per sample, issue's box, 2 threads:      {1e6 * w2:9.1f} us   "
          f"throughput x{speed:.2f}")
    print(f"  robust, CPU per sample, issue's box, 1 / 2 threads:   {1e6 * c1:9.1f} / {1e6 * c2:.1f} us"
          f"   ratio {work:.3f} (the work 2 threads add per sample; throughput on two idle cores"
          f" <= 2 / this)")
    print(f"  [{'met ' if cost <= 1.10 else 'MISS'}] robust cost per sample within 10 % of "
          f"bench's cycle: {cost:.3f}")
    print(f"  [{'met ' if speed >= 1.8 else 'MISS'}] 2 jobs >= 1.8x the throughput of 1: "
          f"{speed:.2f}x")


if __name__ == "__main__":
    main()
