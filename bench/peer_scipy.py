#!/usr/bin/env python3
"""Independent SciPy implementation of pneudrive's `program` level model (issue 5).

The equations are written again here from the model description (docs/model.md, the article's
eqs. 1, 10-16 and the SimInTech listing), not translated from the C sources, so that the two
implementations check each other:

  carriage   m dv/dt = S (P1 - P2) - F_ext - k v -/+ (F_c + alpha F_t)   while slipping
             dx/dt = v; held (v = 0) while stuck; the end stops are springs c (+ damping) outside
             0 <= x <= L; stick when v reaches 0 and |F| <= F_s + alpha F_t
  chambers   dp/dt = n (R T G - p dW/dt) / W,  n = k (adiabatic) or 1, T = T_m (p/p_m)^((k-1)/k)
             W1 = S (x + x01), W2 = S (L - x + x02); sensor volumes W3, W4; control channel W5
  flows      G = u f pu sqrt((pu^2 - pd^2)/(xi R Tu)) (pd/pu)^((k-1)/(2k)), linear in pu - pd
             above the laminar ratio r_lam; gas from the atmosphere at T_m
  brake      F_t = k_t (P5 - p_a) S_t, alpha = 1 once P5 - p_a exceeds p_engage
  PLC        A at t = 0; B (drain throttled, feed 2 open) at x >= x_slow; D (brake) at
             x >= x_brake; C (supply and drain closed) at x >= x_close

Every switch is an event function of scipy.integrate.solve_ivp (terminal, with a direction);
after each event the mode changes and the integration restarts from the located state.

Parameters: the defaults come from `pneudrive params --example` (a complete parameter file, the
parameter *values* only); the configuration file is read here, with a small table of the unit
strings the example files use. Only the program level with the pressure-applied brake and the
quadratic flow law is implemented.

Output (--json FILE): {"config", "runs": [{"solver", "rtol", "atol", "us_per_cycle_median",
"us_per_cycle_min", "nfev", "njev", "events", "t_stop", "x_stop", "trace": {"time", "x", "v",
"p1", "p2"}}]}.
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
except ImportError:  # pragma: no cover
    sys.exit("peer_scipy: NumPy/SciPy missing: use Debian's /usr/bin/python3 "
             "(python3-numpy, python3-scipy; scripts/setup.sh)")

# ---- parameters -------------------------------------------------------------------------------

# unit string -> factor to SI (pressures absolute)
UNITS = {
    "": 1.0, "1": 1.0, "m": 1.0, "mm": 1e-3, "cm": 1e-2, "m^2": 1.0, "mm^2": 1e-6, "m^3": 1.0,
    "l": 1e-3, "cm^3": 1e-6, "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5, "K": 1.0, "N": 1.0,
    "kg": 1.0, "g": 1e-3, "s": 1.0, "ms": 1e-3, "N.s/m": 1.0, "N/m": 1.0, "J/(kg.K)": 1.0,
    "m^3/(s.Pa)": 1.0, "m/s": 1.0, "m^3/s": 1.0, "l/min": 1e-3 / 60.0,
}


def si(value, key):
    """A JSON value in SI: a number, or "<number> <unit>" with a unit of UNITS."""
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        parts = value.split()
        if len(parts) == 1:
            try:
                return float(parts[0])
            except ValueError:
                return value  # an enum name
        if len(parts) == 2 and parts[1] in UNITS:
            return float(parts[0]) * UNITS[parts[1]]
        raise SystemExit(f"peer_scipy: {key}: unit of {value!r} not in the conversion table")
    return value


def merge(base, over, prefix=""):
    for k, v in over.items():
        if k.startswith("_"):
            continue
        if isinstance(v, dict):
            merge(base.setdefault(k, {}), v, prefix + k + ".")
        else:
            base[k] = v


def to_si(tree, prefix=""):
    out = {}
    for k, v in tree.items():
        if k.startswith("_"):
            continue
        if isinstance(v, dict):
            out[k] = to_si(v, prefix + k + ".")
        elif isinstance(v, list):
            out[k] = v
        else:
            out[k] = si(v, prefix + k)
    return out


def load_params(pneudrive, config, sets):
    text = subprocess.run([pneudrive, "params", "--example"], check=True, capture_output=True,
                          text=True).stdout
    tree = json.loads(text)
    with open(config, encoding="utf-8") as f:
        merge(tree, json.load(f))
    for s in sets:
        key, _, value = s.partition("=")
        node = tree
        *path, last = key.split(".")
        for k in path:
            node = node.setdefault(k, {})
        value = value.strip().strip('"')
        node[last] = value
    return to_si(tree)


# ---- the model --------------------------------------------------------------------------------

STICK, SLIP_POS, SLIP_NEG = 0, 1, 2
IX, IV, IP1, IP2, IP3, IP4, IP5 = range(7)


class Drive:
    def __init__(self, P):
        self.P = P
        g, cyl, car, br, val, sen, ctl = (P["gas"], P["cylinder"], P["carriage"], P["brake"],
                                         P["valve"], P["sensor"], P["control"])
        if ctl["level"] != "program" or br["type"] != "pressure":
            raise SystemExit("peer_scipy: only the program level with the pressure brake")
        for name in ("supply", "drain_fast", "drain_slow", "feed1", "nozzle1", "feed2", "nozzle2",
                     "brake_fill", "brake_vent"):
            if val[name]["law"] != "quadratic":
                raise SystemExit(f"peer_scipy: valve.{name}: only the quadratic law")
        self.R, self.k, self.Tm = g["R"], g["k"], g["T_supply"]
        self.pm, self.pa = g["p_supply"], g["p_atm"]
        self.n = 1.0 if g["thermal"] == "isothermal" else self.k
        self.adiabatic = g["thermal"] != "isothermal"
        self.beta = (self.k - 1) / (2 * self.k) if g.get("temp_factor", "article") == "article" else 0.0
        area = lambda d: math.pi * d * d / 4
        self.S, self.St = area(cyl["bore"]), area(br["bore"])
        self.L, self.x01, self.x02 = cyl["stroke"], cyl["x01"], cyl["x02"]
        self.W3 = sen["line_length"] * area(sen["line_d1"])
        self.W4 = sen["line_length"] * area(sen["line_d2"])
        self.W5 = br["volume"]
        self.m, self.Fext, self.kv = car["mass"], car["F_ext"], car["k_visc"]
        self.Fc, self.Fs = car["F_coulomb"], car["F_static"]
        self.cstop, self.dstop = car["stop_stiffness"], car["stop_damping"]
        self.kt, self.pe = br["k_t"], br["p_engage"]
        # restriction: (area f, xi, r_lam)
        self.rs = {name: (area(v["d"]), v["xi"], v["r_lam"] if 0 < v["r_lam"] < 1 else 0.999)
                   for name, v in val.items() if isinstance(v, dict)}
        self.tab1 = np.array(val["nozzle1_area"], dtype=float)
        self.tab2 = np.array(val["nozzle2_area"], dtype=float)
        self.An1, self.An2 = area(val["nozzle1"]["d"]), area(val["nozzle2"]["d"])
        self.xs, self.xb, self.xc = ctl["x_slow"], ctl["x_brake"], ctl["x_close"]
        self.x_target = ctl["x_target"]
        # the same absolute-tolerance scales as pneudrive (circuit.c): L/10, 0.1 m/s, p_m
        self.scale = np.array([0.1 * self.L, 0.1, self.pm, self.pm, self.pm, self.pm, self.pm])
        sim = P["sim"]
        self.t_end, self.t_hold = sim["t_end"], sim["t_hold"]
        self.y0 = np.array([car["x_init"], 0.0, P["initial"]["p1"], P["initial"]["p2"],
                            P["initial"]["p_sensor"], P["initial"]["p_sensor"], self.pa])

    # gas ----------------------------------------------------------------------------------
    def temp(self, p):
        return self.Tm * (max(p, 1e-6) / self.pm) ** ((self.k - 1) / self.k) if self.adiabatic else self.Tm

    def flow(self, name, u, p_from, T_from, p_to, T_to):
        """Mass flow from port 'from' to port 'to' through restriction `name` opened to u."""
        if u <= 0.0 or p_from == p_to:
            return 0.0
        sign = 1.0
        if p_to > p_from:
            p_from, T_from, p_to, T_to, sign = p_to, T_to, p_from, T_from, -1.0
        f, xi, r_lam = self.rs[name]
        pu, pd, Tu = max(p_from, 1e-6), max(p_to, 1e-6), T_from
        def turbulent(r):
            return u * f * pu * math.sqrt((1 - r * r) / (xi * self.R * Tu)) * r ** self.beta
        r = pd / pu
        G = turbulent(r_lam) * (pu - pd) / pu / (1 - r_lam) if r > r_lam else turbulent(r)
        return sign * G

    @staticmethod
    def table(tab, x):
        return float(np.interp(x, tab[:, 0], tab[:, 1]))

    # modes: dict with carriage, contact, alpha, b, c, d ---------------------------------
    def force(self, y, md):
        x, v, p1, p2 = y[IX], y[IV], y[IP1], y[IP2]
        F = self.S * (p1 - p2) - self.Fext
        if md["contact"] < 0:
            F += -self.cstop * x - self.dstop * v
        elif md["contact"] > 0:
            F += -self.cstop * (x - self.L) - self.dstop * v
        Fb = self.kt * max(0.0, y[IP5] - self.pa) * self.St if md["alpha"] else 0.0
        return F, Fb

    def rhs(self, t, y, md):
        x, v, p1, p2, p3, p4, p5 = y
        pa, pm, Tm = self.pa, self.pm, self.Tm
        T1, T2, T3, T4, T5 = (self.temp(p) for p in (p1, p2, p3, p4, p5))
        supply = 0.0 if md["c"] else 1.0
        drain = 0.0 if md["c"] else 1.0
        fast = 0.0 if (md["b"] or md["c"]) else 1.0
        feed2 = 1.0 if md["b"] else 0.0
        fill = 1.0 if md["d"] else 0.0
        G1 = self.flow("supply", supply, pm, Tm, p1, T1)
        Gf1 = self.flow("feed1", 1.0, p1, T1, p3, T3)
        Gf2 = self.flow("feed2", feed2, p1, T1, p4, T4)
        Gn1 = self.flow("nozzle1", self.table(self.tab1, x) / self.An1, p3, T3, pa, Tm)
        Gn2 = self.flow("nozzle2", self.table(self.tab2, x) / self.An2, p4, T4, pa, Tm)
        G2 = (self.flow("drain_fast", fast * drain, p2, T2, pa, Tm) +
              self.flow("drain_slow", drain, p2, T2, pa, Tm))
        G5 = self.flow("brake_fill", fill, pm, Tm, p5, T5) - self.flow("brake_vent", 1 - fill, p5, T5, pa, Tm)
        W1, W2 = self.S * (x + self.x01), self.S * (self.L - x + self.x02)
        n, R = self.n, self.R
        dydt = np.empty(7)
        held = md["carriage"] == STICK
        dydt[IX] = 0.0 if held else v
        F, Fb = self.force(y, md)
        if held:
            dydt[IV] = 0.0
        else:
            fr = self.Fc + Fb
            dydt[IV] = (F - self.kv * v - (fr if md["carriage"] == SLIP_POS else -fr)) / self.m
        dydt[IP1] = n * (R * T1 * (G1 - Gf1 - Gf2) - p1 * self.S * v) / W1
        dydt[IP2] = n * (R * T2 * (-G2) + p2 * self.S * v) / W2
        dydt[IP3] = n * R * T3 * (Gf1 - Gn1) / self.W3
        dydt[IP4] = n * R * T4 * (Gf2 - Gn2) / self.W4
        dydt[IP5] = n * R * T5 * G5 / self.W5
        return dydt

    # events ---------------------------------------------------------------------------------
    def events(self, md):
        """(function, direction, name) of the switches possible in mode md."""
        ev = []
        def mk(fn, direction, name):
            fn.terminal = True
            fn.direction = direction
            ev.append((fn, name))
        lim = lambda y: self.Fs + self.force(y, md)[1]
        if md["carriage"] == SLIP_POS:
            mk(lambda t, y, *_: y[IV], -1, "v=0")
        elif md["carriage"] == SLIP_NEG:
            mk(lambda t, y, *_: y[IV], +1, "v=0")
        else:
            mk(lambda t, y, *_: self.force(y, md)[0] - lim(y), +1, "breakaway+")
            mk(lambda t, y, *_: self.force(y, md)[0] + lim(y), -1, "breakaway-")
        if md["contact"] == 0:
            mk(lambda t, y, *_: y[IX], -1, "contact-")
            mk(lambda t, y, *_: self.L - y[IX], -1, "contact+")
        elif md["contact"] < 0:
            mk(lambda t, y, *_: y[IX], +1, "release-")
        else:
            mk(lambda t, y, *_: self.L - y[IX], +1, "release+")
        if not md["b"]:
            mk(lambda t, y, *_: y[IX] - self.xs, +1, "B")
        if not md["d"]:
            mk(lambda t, y, *_: y[IX] - self.xb, +1, "D")
        if not md["c"]:
            mk(lambda t, y, *_: y[IX] - self.xc, +1, "C")
        g_alpha = lambda t, y, *_: y[IP5] - self.pa - self.pe
        mk(g_alpha, -1 if md["alpha"] else +1, "alpha")
        return ev

    def rest_mode(self, y, md):
        F, Fb = self.force(y, md)
        lim = self.Fs + Fb
        return SLIP_POS if F > lim else (SLIP_NEG if F < -lim else STICK)

    def apply(self, name, y, md):
        """Mode change of event `name` at state y (modified in place)."""
        if name == "v=0":
            y[IV] = 0.0
            md["carriage"] = self.rest_mode(y, md)
        elif name == "breakaway+":
            md["carriage"] = SLIP_POS
        elif name == "breakaway-":
            md["carriage"] = SLIP_NEG
        elif name == "contact-":
            md["contact"] = -1
        elif name == "contact+":
            md["contact"] = 1
        elif name in ("release-", "release+"):
            md["contact"] = 0
        elif name == "B":
            md["b"] = True
        elif name == "D":
            md["d"] = True
        elif name == "C":
            md["c"] = True
        elif name == "alpha":
            md["alpha"] = not md["alpha"]
        if md["carriage"] == STICK:  # a held carriage pushed beyond breakaway slips at once
            md["carriage"] = self.rest_mode(y, md)
            if md["carriage"] != STICK:
                y[IV] = 0.0

    def initial(self):
        y = self.y0.copy()
        F0 = self.S * (y[IP1] - y[IP2]) - self.Fext
        if y[IX] == 0.0 and F0 < 0.0:  # resting on the low stop spring
            y[IX] = F0 / self.cstop
        md = {"carriage": STICK, "contact": -1 if y[IX] < 0 else 0, "alpha": False,
              "b": y[IX] >= self.xs, "d": y[IX] >= self.xb, "c": y[IX] >= self.xc}
        md["carriage"] = self.rest_mode(y, md)
        return y, md

    # one cycle ------------------------------------------------------------------------------
    def cycle(self, method, rtol, atol, dt_out=None):
        y, md = self.initial()
        t, t_final = 0.0, self.t_end
        atol_v = atol * self.scale
        ts, ys = [0.0], [y.copy()]
        nfev = njev = nev = 0
        t_stop = float("nan")
        grid = None
        while t < t_final:
            ev = self.events(md)
            fns = [e[0] for e in ev]
            if dt_out:
                k0 = math.floor(t / dt_out) + 1
                grid = np.arange(k0, math.floor(t_final / dt_out) + 1) * dt_out
                grid = grid[grid > t]
            t_eval = grid if (grid is not None and len(grid)) else None
            sol = solve_ivp(self.rhs, (t, t_final), y, method=method, rtol=rtol, atol=atol_v,
                            events=fns, args=(md,), t_eval=t_eval)
            if sol.status < 0:
                raise RuntimeError(f"{method} failed at t = {sol.t[-1]}: {sol.message}")
            nfev += int(sol.nfev)
            njev += int(sol.njev)
            if dt_out:
                ts.extend(sol.t.tolist())
                ys.extend(sol.y.T.tolist())
            if sol.status == 1:  # an event
                i = next(i for i, te in enumerate(sol.t_events) if len(te))
                t = float(sol.t_events[i][0])
                y = np.array(sol.y_events[i][0], dtype=float)
                self.apply(ev[i][1], y, md)
                nev += 1
                if dt_out:
                    ts.append(t)
                    ys.append(y.copy())
                if math.isnan(t_stop) and md["carriage"] == STICK and md["d"] and md["alpha"]:
                    t_stop = t
                    t_final = min(self.t_end, t + self.t_hold)
            else:
                t = float(sol.t[-1])
                y = sol.y[:, -1].copy()
        res = {"nfev": nfev, "njev": njev, "events": nev, "t_stop": t_stop, "x_stop": float(y[IX]),
               "t_end": t}
        if dt_out:
            Y = np.array(ys)
            res["trace"] = {"time": ts, "x": Y[:, IX].tolist(), "v": Y[:, IV].tolist(),
                            "p1": Y[:, IP1].tolist(), "p2": Y[:, IP2].tolist()}
        return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("config")
    ap.add_argument("--pneudrive", default="build-bench/pneudrive",
                    help="pneudrive program (for the parameter defaults)")
    ap.add_argument("--repeat", type=int, default=20, help="timed cycles per method")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=None,
                    help="absolute tolerance, fraction of each state's scale (default: rtol)")
    ap.add_argument("--method", action="append", choices=["LSODA", "Radau", "BDF"],
                    help="repeatable (default LSODA and Radau)")
    ap.add_argument("--dt-out", type=float, default=1e-4, help="trace grid of the accuracy run")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", metavar="FILE", help="write the results (with traces) as JSON")
    a = ap.parse_args()
    atol = a.atol if a.atol else a.rtol
    drive = Drive(load_params(a.pneudrive, a.config, a.set))
    runs = []
    for method in a.method or ["LSODA", "Radau"]:
        traced = drive.cycle(method, a.rtol, atol, a.dt_out)  # accuracy run (fine output grid)
        times = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            res = drive.cycle(method, a.rtol, atol)
            times.append(1e6 * (time.perf_counter() - t0))
        run = {"solver": method, "rtol": a.rtol, "atol": atol,
               "us_per_cycle_median": statistics.median(times), "us_per_cycle_min": min(times),
               "repeat": a.repeat, **{k: res[k] for k in ("nfev", "njev", "events", "t_stop",
                                                         "x_stop", "t_end")},
               "trace": traced["trace"]}
        runs.append(run)
        print(f"scipy {method:6s} rtol {a.rtol:g}: {run['us_per_cycle_median']:10.0f} us/cycle "
              f"(min {run['us_per_cycle_min']:.0f}), {res['nfev']} RHS, {res['njev']} Jacobians, "
              f"{res['events']} events, stop t = {res['t_stop']:.5f} s, x = {res['x_stop']:.6f} m",
              file=sys.stderr)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump({"config": a.config, "runs": runs}, f)


if __name__ == "__main__":
    main()
