#!/usr/bin/env python3
"""The thesis sweep's table (issue 23 item 3) from tephra run directories and LIGGGHTS outputs.

usage: thesis_table.py TEPHRA_SWEEP_DIR LIGGGHTS_DIR [--density 2700,...] [--window 0.2]

TEPHRA_SWEEP_DIR holds one directory per run of `tephra sweep` (named by its --set values, e.g.
`pairs_0_.restitution=0.1_pairs_0_.friction=0.3`); LIGGGHTS_DIR holds `e<E>_mu<MU>/force.txt`
from bench/liggghts/sand_impact/run_liggghts.sh. For each tephra run at its last frame t_end:
the largest particle speed, and the vertical balance over [t_end - window, t_end]:
(sum over walls of the vertical impulse they gave the particles) / window against
weight + (P_z(t_end) - P_z(t_end - window)) / window, relative to the weight. The particle
masses come from the frames' radius and material (densities by material index, --density;
the materials are numbered in the order of their names).
LIGGGHTS' largest speed is the last row of its force.txt (column Vmax).
"""
import base64
import csv
import math
import re
import struct
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

TYPES = {"Float64": "d", "Float32": "f", "Int32": "i", "Int64": "q", "UInt32": "I", "UInt64": "Q"}


def data_arrays(vtp):
    """The point-data arrays of a VTK XML PolyData file by name, as flat lists."""
    root = ET.parse(vtp).getroot()
    header = TYPES[root.get("header_type", "UInt32")]
    if root.get("compressor"):
        sys.exit(f"{vtp}: compressed VTK data is not read here")
    out = {}
    for a in root.iter("DataArray"):
        kind, fmt, text = TYPES[a.get("type")], a.get("format", "ascii"), (a.text or "").strip()
        if fmt == "ascii":
            values = [float(v) for v in text.split()]
        elif fmt == "binary":
            raw = base64.b64decode(text)
            size = struct.calcsize("<" + header)
            (nbytes,) = struct.unpack("<" + header, raw[:size])
            count = nbytes // struct.calcsize(kind)
            values = list(struct.unpack(f"<{count}{kind}", raw[size:size + nbytes]))
        else:
            sys.exit(f"{vtp}: DataArray format {fmt} is not read here")
        out[a.get("Name")] = values
    return out


def frame_state(vtp, density):
    """(total mass [kg], vertical momentum [kg m/s], largest speed [m/s]) of one frame."""
    d = data_arrays(vtp)
    v, r, mat = d["velocity"], d["radius"], d["material"]
    mass = [density[int(m)] * 4.0 / 3.0 * math.pi * rr**3 for rr, m in zip(r, mat)]
    pz = sum(m * v[3 * k + 2] for k, m in enumerate(mass))
    vmax = max(math.sqrt(v[3 * k] ** 2 + v[3 * k + 1] ** 2 + v[3 * k + 2] ** 2) for k in range(len(r)))
    return sum(mass), pz, vmax


def frames(run):
    """(time, file) of the particle frames listed in particles.pvd."""
    text = (run / "particles.pvd").read_text()
    return [(float(t), run / f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def wall_impulse_z(run, t):
    """The sum over the walls of the vertical impulse on the walls up to time t [N s] (walls.csv)."""
    with open(run / "walls.csv") as f:
        rows = list(csv.DictReader(f))
    row = min(rows, key=lambda r: abs(float(r["time"]) - t))
    if abs(float(row["time"]) - t) > 1e-9:
        sys.exit(f"{run}: walls.csv has no row at t = {t}")
    return sum(float(v) for k, v in row.items() if k.endswith("_jz"))


def tephra_case(run, density, window, g=9.81):
    fr = frames(run)
    t_end = fr[-1][0]
    t0, f0 = min(fr, key=lambda x: abs(x[0] - (t_end - window)))
    mass, p1, vmax = frame_state(fr[-1][1], density)
    _, p0, _ = frame_state(f0, density)
    dt = t_end - t0
    # the walls' impulse on the particles is minus the impulse on the walls
    wall_rate = -(wall_impulse_z(run, t_end) - wall_impulse_z(run, t0)) / dt
    weight = mass * g
    residual = (wall_rate - (weight + (p1 - p0) / dt)) / weight
    return t_end, vmax, wall_rate, weight, residual


def liggghts_vmax(force_txt):
    rows = [l.split() for l in Path(force_txt).read_text().splitlines() if l and l[0].isdigit()]
    return float(rows[-1][0]), float(rows[-1][9])


def main():
    args = sys.argv[1:]
    density = [2700.0, 2700.0]  # aluminium, sand: materials are numbered by name
    window = 0.2
    if "--density" in args:
        k = args.index("--density")
        density = [float(x) for x in args[k + 1].split(",")]
        del args[k:k + 2]
    if "--window" in args:
        k = args.index("--window")
        window = float(args[k + 1])
        del args[k:k + 2]
    sweep, lig = Path(args[0]), Path(args[1]) if len(args) > 1 else None
    print("| e | μ | tephra t [s] | tephra max speed [m/s] | LIGGGHTS max speed [m/s] | to rest | "
          "wall impulse rate [N] | weight [N] | balance residual / weight |")
    print("|---|---|---|---|---|---|---|---|---|")
    for run in sorted(p for p in sweep.iterdir() if (p / "particles.pvd").exists()):
        e = re.search(r"restitution=([0-9.]+)", run.name)
        mu = re.search(r"friction=([0-9.]+)", run.name)
        e, mu = (e.group(1) if e else "-"), (mu.group(1) if mu else "-")
        try:
            t_end, vmax, rate, weight, res = tephra_case(run, density, window)
        except (KeyError, ValueError, IndexError, FileNotFoundError) as err:
            print(f"| {e} | {mu} | failed: {err} | | | | | | |")
            continue
        lv, rest = "not run", ""
        f = lig / f"e{e}_mu{mu}" / "force.txt" if lig else None
        if f and f.exists():
            lt, l = liggghts_vmax(f)
            lv = f"{l:.4f} (t = {lt:g})"
            rest = "yes" if vmax <= l else "**no**"
        print(f"| {e} | {mu} | {t_end:g} | {vmax:.4f} | {lv} | {rest} | {rate:.2f} | {weight:.2f} | {res:.2e} |")


if __name__ == "__main__":
    main()
