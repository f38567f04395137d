# results/shock/demo_T0.07_up0.5_Lx600_extra.json: the demonstration run's cost and its shock in
# time windows (run from the repository root with .venv/bin/python, the run folder in runs/shock/)
import json, platform, re, warnings
from pathlib import Path
import numpy as np
from lucy_kappa import shock
warnings.simplefilter("ignore")
folder = Path("runs/shock/demo_T0.07_up0.5_Lx600")
meta = json.loads((folder / "meta.json").read_text())
log = (folder / "log.lammps").read_text()
profiles, energy, p, _ = shock.load_folder(folder)
d = p.derived
cpu = sum(s["cpu_seconds"] for s in meta["segments"])
loop = re.findall(r"^Loop time of (\S+) on 1 procs for (\d+) steps", log, re.M)[-1]
sections = dict(re.findall(r"^(Pair|Modify)\s*\|.*\|\s*(\S+)\s*$", log, re.M)[-2:])
windows = []
for low, high in ((0, 50), (50, 100), (100, 150), (150, 200)):
    keep = (profiles.steps <= d.equilsteps) | (
        (profiles.steps > d.equilsteps + low * d.blocksteps)
        & (profiles.steps <= d.equilsteps + high * d.blocksteps))
    part = shock.Profiles(steps=profiles.steps[keep], x=profiles.x,
                          moments={k: v[keep] for k, v in profiles.moments.items()})
    r = shock.analyse(part, None, p)
    windows.append({"t_from": low, "t_to": high, "U_s": r.U_s.to_json(),
                    "ten_ninety": r.widths.ten_ninety.to_json(),
                    "max_gradient": r.widths.max_gradient.to_json(),
                    "tanh": r.widths.tanh.to_json(), "T_xx_behind": r.downstream.T_xx.to_json(),
                    "T_yy_behind": r.downstream.T_yy.to_json(), "front_wander": r.front_wander})
extra = {
    "cpu_model": re.search(r"^model name\s*:\s*(.*)$", Path("/proc/cpuinfo").read_text(), re.M)[1],
    "linux": platform.release(),
    "kernel_line": re.findall(r"^pair lucy: .*kernel \S+", log, re.M)[-1],
    "atoms": d.atoms, "steps": d.nsteps, "time_units": p.equil + p.run,
    "cpu_seconds": cpu, "wall_seconds": meta["wall_seconds"],
    "cpu_ns_per_atom_step": round(cpu / (d.atoms * d.nsteps) * 1e9, 1),
    "cpu_seconds_per_time_unit": round(cpu / (p.equil + p.run), 4),
    "cpu_microseconds_per_atom_and_time_unit": round(cpu / (p.equil + p.run) / d.atoms * 1e6, 2),
    "production_loop_seconds": float(loop[0]), "production_loop_steps": int(loop[1]),
    "production_pair_percent": float(sections["Pair"]),
    "production_modify_percent": float(sections["Modify"]),
    "windows": windows,
}
# what a run of the whole usable time costs at that rate: CPU seconds for equil = 50 and run =
# the usable time (shock_params), at T0 = 0.07, u_p = 0.5, by Lx and Ly
rate = cpu / (p.equil + p.run) / d.atoms
extra["projection_cpu_seconds"] = [
    {"Lx": Lx, "Ly": Ly, "run": round(q.usable_time(), 1),
     "cpu_seconds": round(rate * Lx * Ly * (q.equil + q.usable_time()))}
    for Lx, Ly in ((600, 30), (1200, 30), (2400, 30), (1200, 120))
    for q in [shock.ShockParams(out="x", Lx=Lx, Ly=Ly, run=1, equil=50)]]
# measured by hand on the same machine: lucy-kappa run --deck shock Lx=300 Ly=30 equil=10
# run=60 with the skin or sample given (meta.json's cpu_seconds; 9000 atoms, 3500 steps)
extra["benchmark_Lx300"] = {"atoms": 9000, "steps": 3500, "cpu_seconds": {
    "skin auto (1.12), sample 5": 6.074, "skin 0.6": 6.109, "skin 0.4": 6.56,
    "skin auto, sample 10": 5.031}}
Path("results/shock/demo_T0.07_up0.5_Lx600_extra.json").write_text(json.dumps(extra, indent=1) + "\n")
print(json.dumps(extra, indent=1))
