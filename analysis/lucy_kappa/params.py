"""Parameters of inputs/kappa.in: parsing, validation and derived step counts."""

import math

# name -> (type, default); defaults match inputs/kappa.in
DEFAULTS = {
    "N": (int, 18),
    "M": (int, 18),
    "thermostat": (str, "G"),
    "T": (float, 0.07),
    "ratio": (float, 3.0),
    "h": (float, 3.0),
    "dt": (float, 0.01),
    "equil": (float, 200.0),
    "run": (float, 1000.0),
    "seed": (int, 2024),
    "block": (float, 10.0),
    "sample": (int, 10),
    "binwidth": (float, 0.5),
    "exclude": (str, "auto"),
    "tau_scale": (float, 1.0),
    "restart_every": (float, 100.0),
    "dump_every": (int, 0),
    "out": (str, None),
}
THERMOSTATS = {"G": "Gaussian (fix temp/rescale)", "N": "Nose-Hoover (fix nvt, tchain 1)"}
# parameters that may change when a run is resumed: they do not alter the trajectory
RESUMABLE_CHANGES = ("run", "dump_every")
MAX_STEPS = 2**62


class ParameterError(ValueError):
    """A deck parameter is missing, malformed or out of range."""


def _convert(name, text, kind):
    try:
        if kind is int:
            value = float(text)
            if not value.is_integer():
                raise ValueError
            return int(value)
        if kind is float:
            value = float(text)
            if not math.isfinite(value):
                raise ValueError
            return value
        return text
    except (ValueError, OverflowError):
        what = "an integer" if kind is int else "a finite number"
        raise ParameterError(f"parameter {name} must be {what}, got '{text}'") from None


def parse(text):
    """Parse 'name=value name=value ...' (the deck's lk_params) into a validated dict."""
    params = {}
    for item in text.split():
        name, sep, value = item.partition("=")
        if not sep or name not in DEFAULTS:
            raise ParameterError(f"unknown deck parameter '{item}'")
        params[name] = _convert(name, value, DEFAULTS[name][0])
    missing = [n for n in DEFAULTS if n not in params]
    if missing:
        raise ParameterError(f"missing deck parameters: {', '.join(missing)}")
    validate(params)
    return params


def _require(condition, message):
    if not condition:
        raise ParameterError(message)


def validate(p):
    """Raise ParameterError naming the first parameter that is out of range."""
    _require(p["N"] >= 1, f"N (strip length) must be >= 1, got {p['N']}")
    _require(p["M"] >= 1, f"M (strip height) must be >= 1, got {p['M']}")
    _require(p["thermostat"] in THERMOSTATS,
             f"thermostat must be G (Gaussian) or N (Nose-Hoover), got '{p['thermostat']}'")
    _require(p["T"] > 0, f"T (mean temperature) must be > 0, got {p['T']}")
    _require(p["ratio"] > 0, f"ratio (T_hot/T_cold) must be > 0, got {p['ratio']}")
    _require(p["h"] > 0, f"h (kernel range) must be > 0, got {p['h']}")
    _require(p["dt"] > 0, f"dt must be > 0, got {p['dt']}")
    _require(p["equil"] >= 0, f"equil must be >= 0, got {p['equil']}")
    _require(p["run"] > 0, f"run must be > 0, got {p['run']}")
    _require(1 <= p["seed"] < 2**31, f"seed must be an integer in [1, 2^31), got {p['seed']}")
    _require(p["tau_scale"] > 0, f"tau_scale must be > 0, got {p['tau_scale']}")
    _require(p["dump_every"] >= 0, f"dump_every must be >= 0, got {p['dump_every']}")
    _require(p["sample"] >= 1, f"sample must be >= 1 step, got {p['sample']}")
    _require(0 < p["binwidth"] <= 1, f"binwidth must be in (0, 1], got {p['binwidth']}")
    bins_per_strip = p["N"] / p["binwidth"]
    _require(abs(bins_per_strip - round(bins_per_strip)) < 1e-9,
             f"binwidth {p['binwidth']} must divide the strip length N = {p['N']}")
    if p["exclude"] != "auto":
        exclude = _convert("exclude", p["exclude"], float)
        _require(0 <= exclude < p["N"] / 2,
                 f"exclude must be 'auto' or in [0, N/2), got {p['exclude']}")
    _require(bool(p["out"]), "out (output folder) must not be empty")
    blocksteps = p["block"] / p["dt"]
    _require(p["block"] > 0 and abs(blocksteps - round(blocksteps)) < 1e-6 * blocksteps,
             f"block ({p['block']}) must be a positive whole number of timesteps dt = {p['dt']}")
    _require(round(blocksteps) % p["sample"] == 0,
             f"sample ({p['sample']}) must divide the {round(blocksteps)} steps of a block")
    _require(p["restart_every"] >= p["block"],
             f"restart_every ({p['restart_every']}) must be at least one block ({p['block']})")
    _require((p["equil"] + p["run"]) / p["dt"] < MAX_STEPS, "equil + run is too many steps")


def derived(p):
    """Step counts and reservoir settings that follow from the parameters.

    Returns a dict: blocksteps, nrepeat (samples per block), nsteps (total
    steps, a whole number of blocks), restartsteps (a whole number of blocks),
    T_cold, T_hot, tau_cold, tau_hot (Nose-Hoover, K_eq tau^2 = tau_scale^2
    with K_eq = n k T of an N*M-particle reservoir in 2d), exclude (the
    fitted-out band next to each wall, auto = h).
    """
    blocksteps = int(round(p["block"] / p["dt"]))
    nblocks = math.ceil((p["equil"] + p["run"]) / p["block"] - 1e-9)
    restart_blocks = max(1, int(round(p["restart_every"] / p["block"])))
    t_cold = 2.0 * p["T"] / (1.0 + p["ratio"])
    t_hot = p["ratio"] * t_cold
    n_reservoir = p["N"] * p["M"]
    return {
        "blocksteps": blocksteps,
        "nrepeat": blocksteps // p["sample"],
        "nsteps": nblocks * blocksteps,
        "restartsteps": restart_blocks * blocksteps,
        "T_cold": t_cold,
        "T_hot": t_hot,
        "tau_cold": p["tau_scale"] / math.sqrt(n_reservoir * t_cold),
        "tau_hot": p["tau_scale"] / math.sqrt(n_reservoir * t_hot),
        "exclude": p["h"] if p["exclude"] == "auto" else float(p["exclude"]),
    }
