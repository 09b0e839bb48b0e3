#!/usr/bin/env python3
"""This build against an older commit, side by side in one run (issue 10: the netlist engine's
program-level cycle at most 10 % slower than the engine before it, d7a74b1).

1. The old commit is taken from git (`git archive COMMIT`) into OUT/base-SHA/src and built there
   (cmake Release, the CLI only); the build is kept for the next run.
2. `pneudrive bench --json --solver bdf --rtol R --repeat N` of both builds on each build's own
   examples (paper.json, the program level; paper_circuit.json, the circuit level), in ROUNDS
   rounds, alternately and in ABBA order (old, new, new, old, ...) so that a drift of the
   machine's load falls on both; the estimate of each is the minimum over all rounds of the
   per-run minimum (the machine is shared: the minimum is the undisturbed time), the medians
   are shown beside it.
3. With valgrind: the instructions per cycle of each (callgrind; the difference between N2 and
   N1 timed cycles divided by N2 - N1, so start-up and the accuracy runs cancel), the
   deterministic judge when the wall times are noisy.
4. The ratios new/old and the target: program level <= 1.10.

--set KEY=VALUE (repeatable) overrides a parameter in both builds' runs: `--set control.dwell=0`
measures the cycle as it was before issue 25's dwell at rest (the stop plus sim.t_hold), the
cycle issue 26's targets were set on (docs/performance.md).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import io

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def git(*args):
    return subprocess.run(["git", "-C", ROOT, *args], check=True, capture_output=True).stdout


def build_old(commit, out, jobs):
    """Build COMMIT's CLI in OUT/base-SHA; returns (sha, path of its pneudrive, its root)."""
    sha = git("rev-parse", "--verify", commit + "^{commit}").decode().strip()
    base = os.path.join(out, "base-" + sha[:12])
    src, bld = os.path.join(base, "src"), os.path.join(base, "build")
    exe = os.path.join(bld, "pneudrive")
    if os.path.exists(exe):
        return sha, exe, src
    log(f"against: building {sha[:12]} in {os.path.relpath(base, ROOT)} (kept for the next run)")
    shutil.rmtree(base, ignore_errors=True)
    os.makedirs(src)
    with tarfile.open(fileobj=io.BytesIO(git("archive", "--format=tar", sha))) as t:
        t.extractall(src)
    subprocess.run(["cmake", "-S", src, "-B", bld, "-DCMAKE_BUILD_TYPE=Release",
                    "-DPNEU_BUILD_TESTS=OFF"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", bld, "-j", str(jobs), "--target", "pneudrive_cli"],
                   check=True, stdout=subprocess.DEVNULL)
    return sha, exe, src


def sets(overrides):
    """--set KEY=VALUE for each override (applied to both builds)."""
    return [a for kv in overrides for a in ("--set", kv)]


def bench(exe, config, repeat, rtol, overrides=()):
    r = subprocess.run([exe, "bench", "--json", "--solver", "bdf", "--rtol", repr(rtol),
                        "--repeat", str(repeat), *sets(overrides), config], check=True,
                       capture_output=True)
    return json.loads(r.stdout)["runs"][0]


def instructions(exe, config, rtol, n1, n2, overrides=()):
    """Instructions per timed cycle (callgrind), or None without valgrind."""
    if not shutil.which("valgrind"):
        return None

    def ir(n):
        r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                            exe, "bench", "--solver", "bdf", "--rtol", repr(rtol), "--repeat",
                            str(n), *sets(overrides), config], capture_output=True, text=True)
        m = re.search(r"Collected : (\d+)", r.stderr)
        if r.returncode != 0 or not m:
            raise RuntimeError(f"callgrind of {exe} failed: {r.stderr[-400:]}")
        return int(m.group(1))

    return (ir(n2) - ir(n1)) / (n2 - n1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pneudrive", default=os.path.join(ROOT, "build", "pneudrive"))
    ap.add_argument("--commit", default="d7a74b1", help="the older commit (default d7a74b1)")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--repeat", type=int, default=300, help="timed cycles per run")
    ap.add_argument("--rounds", type=int, default=8, help="runs of each build (alternating)")
    ap.add_argument("--callgrind", type=int, default=1, help="0: no instruction counts")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--limit", type=float, default=1.10, help="target: new/old at most this")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a parameter in both builds' runs (repeatable), e.g. "
                         "control.dwell=0 for the cycle without the dwell at rest (issue 26's)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    try:
        sha, old_exe, old_root = build_old(a.commit, a.out, a.jobs)
    except (subprocess.CalledProcessError, FileNotFoundError) as e:
        sys.exit(f"against: cannot build {a.commit} from git: {e}")
    new_sha = "working tree"
    try:
        new_sha = git("rev-parse", "--short=12", "HEAD").decode().strip()
    except subprocess.CalledProcessError:
        pass
    sides = {"old": (old_exe, old_root), "new": (a.pneudrive, ROOT)}
    levels = [("program", "paper.json"), ("circuit", "paper_circuit.json")]
    runs = {(s, lv): [] for s in sides for lv, _ in levels}
    for k in range(a.rounds):
        order = ["old", "new"] if k % 2 == 0 else ["new", "old"]
        for s in order:
            exe, root = sides[s]
            for lv, ex in levels:
                cfg = os.path.join(root, "examples", ex)
                if os.path.exists(cfg):
                    runs[(s, lv)].append(bench(exe, cfg, a.repeat, a.rtol, a.set))
        log(f"against: round {k + 1}/{a.rounds}")
    result = {"commit_old": sha, "commit_new": new_sha, "rtol": a.rtol, "repeat": a.repeat,
              "rounds": a.rounds, "set": a.set, "levels": {}}
    for lv, ex in levels:
        if not runs[("old", lv)] or not runs[("new", lv)]:
            continue
        row = {}
        for s in sides:
            rs = runs[(s, lv)]
            meds = sorted(r["us_per_cycle_median"] for r in rs)
            row[s] = {"us_min": min(r["us_per_cycle_min"] for r in rs),
                      "us_median": meds[len(meds) // 2],
                      "us_min_per_round": [r["us_per_cycle_min"] for r in rs],
                      "steps": rs[0]["steps"], "rhs_evals": rs[0]["rhs_evals"],
                      "jac_evals": rs[0]["jac_evals"], "root_evals": rs[0].get("root_evals")}
            if a.callgrind:
                exe, root = sides[s]
                row[s]["instructions"] = instructions(exe, os.path.join(root, "examples", ex),
                                                      a.rtol, 10, 60, a.set)
        row["ratio_min"] = row["new"]["us_min"] / row["old"]["us_min"]
        row["ratio_median"] = row["new"]["us_median"] / row["old"]["us_median"]
        if row["old"].get("instructions") and row["new"].get("instructions"):
            row["ratio_instructions"] = row["new"]["instructions"] / row["old"]["instructions"]
        result["levels"][lv] = row

    print(f"\nthis build ({new_sha}) against {sha[:12]}, BDF rtol = atol = {a.rtol:g}, "
          f"{a.rounds} alternating rounds of {a.repeat} cycles each"
          + (f", with --set {' --set '.join(a.set)}" if a.set else ""))
    head = (f"{'level':8s} {'build':6s} {'min us':>9s} {'median us':>10s} {'steps':>6s} "
            f"{'RHS':>5s} {'Jac':>4s} {'instr/cycle':>12s}")
    print(head)
    print("-" * len(head))
    for lv, row in result["levels"].items():
        for s in ("old", "new"):
            r = row[s]
            ins = f"{r['instructions'] / 1e6:10.3f} M" if r.get("instructions") else f"{'-':>12s}"
            print(f"{lv:8s} {s:6s} {r['us_min']:9.1f} {r['us_median']:10.1f} {r['steps']:6d} "
                  f"{r['rhs_evals']:5d} {r['jac_evals']:4d} {ins}")
        ri = f", instructions {row['ratio_instructions']:.3f}" if "ratio_instructions" in row else ""
        print(f"{lv:8s} new/old: min {row['ratio_min']:.3f}, median {row['ratio_median']:.3f}{ri}")
    prog = result["levels"].get("program")
    if prog:
        worst = max(prog["ratio_min"], prog.get("ratio_instructions", 0.0))
        ok = worst <= a.limit
        print(f"  [{'met ' if ok else 'MISS'}] program-level cycle at most "
              f"{100 * (a.limit - 1):.0f} % slower than {sha[:12]}: min wall time "
              f"{100 * (prog['ratio_min'] - 1):+.1f} %"
              + (f", instructions {100 * (prog['ratio_instructions'] - 1):+.1f} %"
                 if "ratio_instructions" in prog else ""))
    path = os.path.join(a.out, "against.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    print(f"results: {os.path.relpath(path, ROOT)}")


if __name__ == "__main__":
    main()
