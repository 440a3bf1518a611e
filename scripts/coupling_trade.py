#!/usr/bin/env python3
"""Tabulates the coupling trade runs of scripts/coupling_trade.sh (docs/coupling.md).

For each run directory under OUT: CPU time (user + system, OUT/NAME.time from /usr/bin/time,
or OUT/NAME.cpu, seconds as `ps -o times` printed them) relative to the rigid run of the same
element,
and the relative errors against the finest run (explicit, TET10) of the peak deflection
(largest nodal |u| over the 1 ms frames), the transferred momentum (|impulse from the
particles|) and the mean pressure (normal impulse / (area x duration)). Writes OUT/trade.md
and prints it. Standard library only.
"""
import json
import math
import pathlib
import sys

out = pathlib.Path(sys.argv[1])
runs = {}
for summary in sorted(out.glob("*/summary.json")):
    d = json.loads(summary.read_text())
    plate = d.get("plate") or {}
    wall = next(w for w in d["mesh_walls"] if w["name"] == "plate")
    name = summary.parent.name
    timing = out / f"{name}.time"
    cpu_file = out / f"{name}.cpu"
    if timing.exists():
        user, system, _ = timing.read_text().split()[-3:]
        cpu = float(user) + float(system)
    elif cpu_file.exists():
        cpu = float(cpu_file.read_text().split()[0])
    else:
        cpu = float("nan")
    runs[name] = {
        "status": d["status"],
        "wall": cpu,
        "deflection": plate.get("max_deflection", float("nan")),
        "momentum": math.sqrt(sum(x * x for x in plate.get("impulse_from_particles", [0, 0, 0]))),
        "pressure": wall["mean_pressure"],
        "balance": plate.get("energy_balance_error", float("nan")),
        "fem": plate.get("fem_steps_per_interval"),
    }
finest = runs.get("explicit_tet10")
if finest is None:
    sys.exit("no explicit_tet10 run: the reference is missing")


def err(run, key):
    ref = finest[key]
    return abs(run[key] - ref) / abs(ref) if ref else float("nan")


lines = [
    "| run | status | CPU [s] | × rigid | peak deflection [m] | error | momentum [N s] | error | mean pressure [Pa] | error | energy balance |",
    "|---|---|---|---|---|---|---|---|---|---|---|",
]
for name, r in runs.items():
    element = name.rsplit("_", 1)[-1]
    rigid = runs.get(f"rigid_{element}")
    ratio = r["wall"] / rigid["wall"] if rigid else float("nan")
    lines.append(
        f"| {name} | {r['status']} | {r['wall']:.1f} | {ratio:.2f} | {r['deflection']:.4e} | "
        f"{100 * err(r, 'deflection'):.2f} % | {r['momentum']:.5e} | {100 * err(r, 'momentum'):.2f} % | "
        f"{r['pressure']:.5e} | {100 * err(r, 'pressure'):.2f} % | {r['balance']:.2e} |"
    )
text = "\n".join(lines) + "\n"
(out / "trade.md").write_text(text)
print(text)
