"""Parameters of inputs/fluid.in: a periodic Lucy fluid at density 1, at rest or sheared.

shear_rate = 0: thermostatted equilibration (fix temp/rescale), then plain NVE; the deck
records the stress and heat-flux series for Green-Kubo integrals.
shear_rate > 0: planar Couette flow by fix deform (xy erate, remap v) throughout, with
Newton's equations and fix temp/rescale on the velocities relative to the flow
(shear_dynamics newton) or with fix nvt/sllod (sllod); the mean shear stress gives
eta(shear_rate) = -<P_xy> / shear_rate.
"""

import math

from .params import (BYTES_PER_ATOM, BYTES_PER_NEIGHBOUR, MAX_MEMORY_BYTES, MAX_STEP_FRACTION,
                     MIN_PRODUCTION_BLOCKS, SKIN, ParameterError, neighbours_per_atom,
                     parse_assignments, require, require_step_intervals)

# name -> (type, default); defaults match inputs/fluid.in
DEFAULTS = {
    "T": (float, 0.07),
    "L": (int, 36),
    "h": (float, 3.0),
    "dt": (float, 0.02),
    "shear_rate": (float, 0.0),
    "shear_dynamics": (str, "newton"),
    "tdamp": (float, 2.0),
    "equil": (float, 200.0),
    "run": (float, 2000.0),
    "seed": (int, 2024),
    "sample": (int, 5),
    "block": (float, 10.0),
    "restart_every": (float, 500.0),
    "out": (str, None),
}
RESUMABLE_CHANGES = ("run",)
SHEAR_DYNAMICS = {"newton": "fix nve + fix temp/rescale on temp/deform",
                  "sllod": "fix nvt/sllod"}
# the tilt of a sheared box reaches half its length before fix deform flips it; the
# distance between the box's x faces is then L / sqrt(1.25)
MAX_TILT_STRETCH = math.sqrt(1.25)


def parse(text):
    """Parse the deck's lk_params ('name=value ...') into a validated dict."""
    p = parse_assignments(text, DEFAULTS)
    validate(p)
    return p


def validate(p):
    """Raise ParameterError naming the first parameter that is out of range."""
    require(p["T"] > 0, f"T (temperature) must be > 0, got {p['T']}")
    require(p["h"] > 0, f"h (kernel range) must be > 0, got {p['h']}")
    require(p["dt"] > 0, f"dt must be > 0, got {p['dt']}")
    require(p["shear_rate"] >= 0, f"shear_rate must be >= 0 (0 = equilibrium), got "
                                  f"{p['shear_rate']}")
    require(p["shear_dynamics"] in SHEAR_DYNAMICS,
            f"shear_dynamics must be newton ({SHEAR_DYNAMICS['newton']}) or sllod "
            f"({SHEAR_DYNAMICS['sllod']}), got '{p['shear_dynamics']}'")
    require(p["tdamp"] > 0, f"tdamp (thermostat damping time) must be > 0, got {p['tdamp']}")
    require(p["shear_dynamics"] != "sllod" or p["tdamp"] >= 10 * p["dt"],
            f"tdamp = {p['tdamp']} is {p['tdamp'] / p['dt']:.2g} timesteps: fix nvt/sllod "
            "needs at least 10 (LAMMPS recommends about 100)")
    require(p["equil"] >= 0, f"equil must be >= 0, got {p['equil']}")
    require(p["run"] > 0, f"run must be > 0, got {p['run']}")
    require(1 <= p["seed"] < 2**31, f"seed must be an integer in [1, 2^31), got {p['seed']}")
    require(p["sample"] >= 1, f"sample must be >= 1 step, got {p['sample']}")
    require(bool(p["out"]) and not any(c.isspace() for c in p["out"]),
            f"out (output folder) must be one word, got '{p['out']}'")
    # a pair must see at most one periodic image of a partner: the box (its x faces
    # under the largest tilt) at least twice the neighbour range
    reach = 2.0 * (p["h"] + SKIN) * (MAX_TILT_STRETCH if p["shear_rate"] > 0 else 1.0)
    require(p["L"] >= reach,
            f"box side L = {p['L']} is below {reach:.3g} = 2 (h + skin)"
            f"{' x sqrt(1.25) for the tilted box' if p['shear_rate'] > 0 else ''}: a particle "
            "would interact with several images of one partner")
    memory = p["L"] ** 2 * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR * neighbours_per_atom(p["h"]))
    require(memory <= MAX_MEMORY_BYTES,
            f"L = {p['L']} with h = {p['h']} would need about {memory / 2**30:.3g} GiB; the "
            f"limit is {MAX_MEMORY_BYTES / 2**30:g} GiB")
    require_step_intervals(p)
    # 5-sigma particles crossing a tenth of the kernel range in one step
    require(5.0 * math.sqrt(p["T"]) * p["dt"] < 0.1 * p["h"],
            f"T = {p['T']:.3g} with dt = {p['dt']}: a thermal particle (5 sigma) would move "
            f"{5.0 * math.sqrt(p['T']) * p['dt']:.3g} per step, more than h / 10; choose a "
            "smaller dt")


def derived(p):
    """Step counts: blocksteps, equilsteps and nsteps (whole blocks), restartsteps, volume."""
    blocksteps = int(round(p["block"] / p["dt"]))
    equil_blocks = math.ceil(p["equil"] / p["block"] - 1e-9)
    nblocks = math.ceil((p["equil"] + p["run"]) / p["block"] - 1e-9)
    return {
        "blocksteps": blocksteps,
        "equilsteps": equil_blocks * blocksteps,
        "nsteps": nblocks * blocksteps,
        "restartsteps": max(1, int(round(p["restart_every"] / p["block"]))) * blocksteps,
        "area": float(p["L"]) ** 2,
        "atoms": p["L"] ** 2,
    }


def deck_variables(d):
    """The lk_* values inputs/fluid.in reads besides ok/resume/restart/start."""
    return {name: d[name] for name in ("nsteps", "equilsteps", "blocksteps", "restartsteps")}


def warnings(p):
    """Settings that run but make the transport coefficients doubtful, as messages."""
    found = []
    blocks = math.ceil((p["equil"] + p["run"]) / p["block"] - 1e-9)
    production = blocks - math.ceil(p["equil"] / p["block"] - 1e-9)
    if production < MIN_PRODUCTION_BLOCKS:
        found.append(f"run = {p['run']:g} gives {production} production block(s) of "
                     f"{p['block']:g}: the analysis needs at least {MIN_PRODUCTION_BLOCKS}")
    step_fraction = p["dt"] * math.sqrt(p["T"]) / p["h"]
    if step_fraction > MAX_STEP_FRACTION:
        found.append(f"dt sqrt(T) / h = {step_fraction:.3g} is above {MAX_STEP_FRACTION}: "
                     "the energy drift may bias the result (the analysis reports it)")
    return found

