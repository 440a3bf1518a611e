#!/usr/bin/env python3
"""LIGGGHTS 3.8 on the extremes map (docs/stability.md section 8): reads cases.csv (written by
`cargo test -p tephra-scene --test extremes_map -- --ignored --nocapture`: e, E, v, factor,
dt, the same steps tephra ran), runs in.extreme once per case and prints the table row:
realized normal restitution and |v_out|/|v_in| after separation, or what LIGGGHTS said.
Usage: python3 run_extremes.py  (LIGGGHTS=/path overrides the binary)."""
import csv, math, os, subprocess, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
LIGGGHTS = os.environ.get("LIGGGHTS", "liggghts")
R = 0.005


def run(e, E, v, dt):
    # contact time estimate (elastic Hertz) to size the run: 20 t_c after first touch
    m = 4.0 / 3.0 * math.pi * R**3 * 1000.0
    ys = E / (2.0 * (1.0 - 0.25**2))
    tc = 2.87 * (m * m / (R * ys * ys * v)) ** 0.2
    nrun = int(min(2e6, 20 * tc / dt + 10))
    with tempfile.TemporaryDirectory() as d:
        log = os.path.join(d, "log")
        p = subprocess.run([LIGGGHTS, "-in", os.path.join(HERE, "in.extreme"), "-var", "E", str(E),
                            "-var", "e", str(e), "-var", "v", str(v), "-var", "dt", repr(dt),
                            "-var", "nrun", str(nrun), "-var", "hs", "soft_particles" if E < 5e6 else "hard_particles", "-log", log, "-screen", "none"],
                           capture_output=True, text=True)
        text = open(log, errors="replace").read() if os.path.exists(log) else p.stdout + p.stderr
    err = [l for l in text.splitlines() if l.startswith("ERROR")]
    if err:
        return "refused: `" + err[0][:120] + "`"
    rows, inside = [], False
    for line in text.splitlines():
        s = line.split()
        if s[:1] == ["Step"]:
            inside = True
            continue
        if inside:
            try:
                rows.append([float(x) for x in s])
            except ValueError:
                inside = False
    if not rows:
        return "no output (exit %d)" % p.returncode
    vin = v / math.sqrt(2.0)
    touched = False
    for step, z, vx, vz in rows:
        if not all(map(math.isfinite, (z, vx, vz))):
            return "non-finite state at step %d" % step
        if z < R:
            touched = True
        elif touched:
            return "e_n = %.4f, |v_out|/|v_in| = %.4f" % (vz / vin, math.hypot(vx, vz) / v)
    z, vx, vz = rows[-1][1:]
    return "no separation in %d steps (z = %.3e m, vz = %.3e m/s)" % (len(rows), z, vz)


def main():
    print("| e | E [Pa] | v [m/s] | Δt / limit | Δt [s] | LIGGGHTS |")
    print("|---|---|---|---|---|---|")
    for c in csv.DictReader(open(os.path.join(HERE, "cases.csv"))):
        if float(c["e"]) < 0.05:  # LIGGGHTS: "0.05 < coefficientRestitution <= 1 required"
            print(f"| {c['e']} | {c['E']} | {c['v']} | {c['factor']} | {float(c['dt']):.4e} | refused (e <= 0.05) |")
            continue
        r = run(float(c["e"]), float(c["E"]), float(c["v"]), float(c["dt"]))
        print(f"| {c['e']} | {c['E']} | {c['v']} | {c['factor']} | {float(c['dt']):.4e} | {r} |", flush=True)


if __name__ == "__main__":
    main()
