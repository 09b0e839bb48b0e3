#!/usr/bin/env python3
"""Is there any (supply diameter, Coulomb friction) that meets the article's nine other targets
and also puts command D at 0.65 +- 0.03 s?  (docs/validation.md, section 3)

Runs `pneudrive sweep` over the plane of the two identified values for one example file, keeps
the points that meet the nine targets other than the time of D (tolerances of
examples/paper_targets.json), and prints the range of D over them.
usage: validation_sweep.py PNEUDRIVE EXAMPLE.json [OUT.csv]"""
import csv
import json
import os
import subprocess
import sys
import tempfile

D = "positioning.t_end_s"


def main():
    exe, cfg = sys.argv[1], sys.argv[2]
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with open(os.path.join(src, "examples", "paper_targets.json")) as f:
        raw = json.load(f)["targets"]
    # the targets in SI, as the sweep writes them
    si = {"s": 1.0, "m/s": 1.0, "bar": 1e5}
    targets = []
    for t in raw:
        v, unit = t["value"].split()
        tol, tunit = t["tol"].split()
        targets.append((t["feature"], float(v) * si[unit], float(tol) * si[tunit]))
    others = [t for t in targets if t[0] not in (D, "braking.t_start_s")]
    if len(sys.argv) > 3:
        out = sys.argv[3]
    else:
        with tempfile.NamedTemporaryFile(suffix=".csv", delete=False) as tmp:
            out = tmp.name
    cmd = [exe, "sweep", cfg, "--vary", "valve.supply.d:5.5mm:7.5mm:41",
           "--vary", "carriage.F_coulomb:0:60:31", "--set", "carriage.F_static=70",
           "--feature", D, "-q", "-o", out]
    for name, _, _ in others:
        cmd += ["--feature", name]
    subprocess.run(cmd, check=True)
    with open(out) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    good = [r for r in rows
            if r[D] != "" and all(r[n] != "" and abs(float(r[n]) - v) <= tol for n, v, tol in others)]
    print("%s: %d points, %d meet the %d other targets" % (cfg, len(rows), len(good), len(others)))
    if good:
        ds = sorted(float(r[D]) for r in good)
        late = max(good, key=lambda r: float(r[D]))
        print("  D among them: %.4f to %.4f s (article 0.65 +- 0.03 s); latest at d = %s m, "
              "F_c = %s N" % (ds[0], ds[-1], late["valve.supply.d[m]"], late["carriage.F_coulomb[N]"]))


if __name__ == "__main__":
    main()
