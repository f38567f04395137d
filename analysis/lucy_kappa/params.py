"""Parameters of inputs/kappa.in: their type, defaults, parsing, validation and derived values.

One definition per parameter.  A parameter's name, default and meaning are its deck's line
`variable NAME index DEFAULT  # meaning`, where `lmp -in` and whoever edits the deck see
them; its type and checks are a field of the deck's frozen dataclass (KappaParams here,
fluid_params.FluidParams), which declares no default of its own.  DeckParameters gives every
field that an instance leaves out the default of its deck file (DECK), converted by the
field's type, and reading a deck checks that its `index` lines (other than FILE_VARIABLES)
and its `lk_params` line (`NAME=${NAME}` once per parameter) name exactly the fields, in
their order: a deck and a type that disagree are refused by DeckError, which names the file,
the line and the parameter, the first time a default is asked for (tests/test_params.py
reads both decks).  A deck is read when a default is needed, and again once it changed: not
when the module is imported, nor when the deck's Python parses lk_params (which gives every
value), so that a package installed without a checkout imports, reads meta.json files, and
says which deck it looked for when a default is asked of it.

Derived values are computed once, here: reservoir_temperatures and nose_hoover_tau (the
deck's lk_Tcold, lk_Thot, lk_tau_cold, lk_tau_hot, the checks and the studies use them),
MIN_PRODUCTION_BLOCKS; KappaParams.derived holds what the deck reads besides the parameters.
DeckParameters holds what both decks' types share (the deck's defaults, parsing
'name=value ...', the field names).
"""

import dataclasses
import math
import re
import typing
from dataclasses import dataclass
from functools import cached_property, lru_cache, partial
from pathlib import Path
from types import MappingProxyType
from typing import ClassVar, NamedTuple, Union

from .plugin import REPO_ROOT

THERMOSTATS = {"G": "Gaussian (fix temp/rescale)", "N": "Nose-Hoover (fix nvt, tchain 1)"}
MAX_STEPS = 2**62
# step counts the deck hands to LAMMPS commands that take a 32-bit int (fix ave/time
# Nevery/Nfreq, thermo, restart, dump, fix python/invoke)
MAX_INT = 2**31 - 1
# refuse runs whose atoms and half neighbour lists would need more memory than this
MAX_MEMORY_BYTES = 16 * 2**30
BYTES_PER_ATOM = 1000          # LAMMPS per-atom arrays, computes and fixes: generous
BYTES_PER_GHOST = 200          # coordinates, type, tag, per-atom compute slots of a ghost
BYTES_PER_NEIGHBOUR = 4        # one int per pair of the half list
SKIN = 0.3                     # neighbor skin of inputs/fluid.in runs made before skin = auto
# skin = auto: a neighbour list lasts about SKIN_LIFE_STEPS steps for the fastest atom of
# the hot reservoir, taken at FAST_SPEED sqrt(k T_hot / m) (the largest of a few hundred
# 2d Maxwell speeds).  The deck's cost is flat within +-30 % of this skin at both studied
# temperatures (docs/performance.md, section 1).
SKIN_LIFE_STEPS = 16
FAST_SPEED = 3.4
MIN_SKIN = 0.1
# sample = auto: one sample per SAMPLE_TIME time units, far below the correlation times of
# the flux (7 and 35 time units at T = 0.07 and 0.54): sampling every 0.2 time units gave
# the same kappa errors (docs/performance.md, section 1)
SAMPLE_TIME = 1.0
# production blocks the analysis needs: kappa's equilibration check takes each half of them,
# and a block-averaging error needs stats.MIN_BLOCKS = 4 values (kappa.production_blocks; the
# fluid's analysis asks as many)
MIN_PRODUCTION_BLOCKS = 8
# dt sqrt(T_hot) / h: the fraction of the kernel range a thermal particle of the hot
# reservoir crosses per step.  The drift of the conserved energy passes 1 % of the heat
# current near 0.01 at T = 0.07 and 0.54, and already near 0.005 at T = 5
# (results/stability/dt_scan.csv, hot_cases.csv); the defaults are at 0.001 and 0.003.
MAX_STEP_FRACTION = 0.005
# dt = auto (inputs/kappa.in's default, the one rule of every door): velocity Verlet at
# dt = 0.02 gives the kappa of dt = 0.0025 within its error at T = 0.07, at half the cost of
# dt = 0.01 (docs/performance.md, section 2); warmer fluids keep 0.01 (at T = 0.54 a similar
# dt sqrt(T_hot) to 0.02 at T = 0.07)
COOL_T = 0.07
COOL_DT = 0.02
WARM_DT = 0.01
# Nose-Hoover tau in timesteps: below MIN_TAU_STEPS the thermostat blew up (tau = 0.34 dt
# at T = 0.07, 0.12 dt at T = 0.54; results/stability/tau_scan.csv); below WARN_TAU_STEPS
# its oscillation (period 2 pi tau / sqrt 2) has fewer than ~9 steps
MIN_TAU_STEPS = 0.5
WARN_TAU_STEPS = 2.0
# numbers in the forms LAMMPS's utils::numeric / utils::inumeric accept, so that a value
# that passes here is never refused (or read differently) by a LAMMPS command later
INTEGER = re.compile(r"^[+-]?\d+$")
FLOAT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


# parameters that take 'auto' or a number; their values are resolved by derived()
AUTO_PARAMETERS = ("exclude", "skin", "sample")
# index variables of the decks that are no parameters: files, not physics (run_while: the file
# whose removal stops the run at the next block, inputs/deck_stopped.in; lucy-kappa run gives it)
FILE_VARIABLES = ("repo", "plugin", "run_while")
# a deck's `variable NAME index VALUE  # comment` line, and its lk_params line
INDEX_LINE = re.compile(r"^variable\s+(?P<name>\w+)\s+index\s+(?P<value>[^\s#]+)(?P<more>[^#]*)"
                        r"(#\s*(?P<help>.*?))?\s*$")
LK_PARAMS_LINE = re.compile(r'^variable\s+lk_params\s+string\s+"(?P<text>[^"]*)"\s*$')


class ParameterError(ValueError):
    """A deck parameter is missing, malformed or out of range."""


class DeckError(ParameterError):
    """A deck's parameter lines and its parameter type disagree, or the deck is missing."""


class DeckDefault(NamedTuple):
    """A parameter's default as its deck's index line gives it: value (converted by the
    field's type; None where the deck computes it from others) and help (its comment)."""

    value: object
    help: str


def _no_deck(path, error):
    return DeckError(f"no deck {path} ({error.strerror}): the decks' parameter defaults are "
                     "their `variable NAME index VALUE` lines; lucy_kappa reads the decks of the "
                     "checkout it is installed from (pip install -e .) or of $LUCY_KAPPA_REPO")


def read_deck(path):
    """(index, passed) of a deck file: index, name -> (value text, comment, line number)
    of its `variable NAME index VALUE  # comment` lines in their order; passed: the words
    of its lk_params line (None if it has none)."""
    try:
        lines = Path(path).read_text().splitlines()
    except OSError as error:
        raise _no_deck(path, error) from None
    index, passed = {}, None
    for number, line in enumerate(lines, 1):
        found = INDEX_LINE.match(line)
        if found:
            name = found["name"]
            if found["more"].strip():
                raise DeckError(f"{path}:{number}: variable {name} index has several values "
                                f"({found['value']}{found['more'].rstrip()}); a parameter's "
                                "default is one word")
            if name in index:
                raise DeckError(f"{path}:{number}: variable {name} index is declared again "
                                f"(first on line {index[name][2]})")
            index[name] = (found["value"], found["help"] or "", number)
        found = LK_PARAMS_LINE.match(line)
        if found:
            passed = found["text"].split()
    return index, passed


def _check_deck(cls, path, index, passed):
    """DeckError unless the index lines and the lk_params words of the deck at path name
    exactly cls's fields, in their order, lk_params as NAME=${NAME}."""
    names = cls.names()
    declared = [name for name in index if name not in FILE_VARIABLES]
    for name in declared:
        if name not in names:
            raise DeckError(f"{path}:{index[name][2]}: variable {name} index is no parameter of "
                            f"{cls.__name__}: add the field {name} (with its type) to "
                            f"{cls.__name__}, or remove the line")
    for name in names:
        if name not in index:
            raise DeckError(f"{cls.__name__}.{name} has no line `variable {name} index DEFAULT` "
                            f"in {path}: a parameter's default is its deck's index line")
    if declared != list(names):
        raise DeckError(f"{path} declares the parameters in the order {' '.join(declared)}, "
                        f"{cls.__name__} in the order {' '.join(names)}: keep one order")
    if passed is None:
        raise DeckError(f"{path} has no line `variable lk_params string \"NAME=${{NAME}} ...\"`")
    given = [word.partition("=")[0] for word in passed]
    for name in given:
        if name not in names:
            raise DeckError(f"{path}: lk_params passes {name}, which is no parameter of "
                            f"{cls.__name__} ({', '.join(names)})")
    for name in names:
        if name not in given:
            raise DeckError(f"{path}: lk_params does not pass {cls.__name__}.{name}: add "
                            f"{name}=${{{name}}} to it")
    expected = [f"{name}=${{{name}}}" for name in names]
    for word, wanted in zip(passed, expected):
        if word != wanted:
            raise DeckError(f"{path}: lk_params passes '{word}' where the order of "
                            f"{cls.__name__} wants '{wanted}'")
    if len(passed) != len(expected):
        raise DeckError(f"{path}: lk_params passes a parameter more than once")


@lru_cache(maxsize=32)
def _deck_defaults(cls, path, mtime_ns, size):
    """cls's DeckDefaults from the deck at path (cached while the file is unchanged)."""
    index, passed = read_deck(path)
    _check_deck(cls, path, index, passed)
    hints = typing.get_type_hints(cls)
    defaults = {}
    for name, kind in cls.kinds().items():
        text, comment, number = index[name]
        if "${" in text:  # the deck computes it from other variables (fluid.in's out)
            if type(None) not in typing.get_args(hints[name]):
                raise DeckError(f"{path}:{number}: the default of {name} ({text}) is computed by "
                                f"the deck: {cls.__name__}.{name} must be Optional (None)")
            value = None
        else:
            try:
                value = _convert(name, text, kind)
            except ParameterError as error:
                raise DeckError(f"{path}:{number}: the default of {name}: {error}") from None
        defaults[name] = DeckDefault(value, comment)
    return MappingProxyType(defaults)


def _deck_default(cls, name):
    """The default of cls's field name: its deck's index line (the field's default_factory)."""
    return cls.deck_defaults()[name].value


def _convert(name, text, kind):
    try:
        if kind is int:
            if not INTEGER.match(text):
                raise ValueError
            return int(text)
        if kind is float:
            if not FLOAT.match(text):
                raise ValueError
            value = float(text)
            if not math.isfinite(value):
                raise ValueError
            return value
        return text
    except (ValueError, OverflowError):
        what = "an integer" if kind is int else "a finite number"
        hint = " or 'auto'" if name in AUTO_PARAMETERS else ""
        raise ParameterError(f"parameter {name} must be {what}{hint}, got '{text}'") from None


def parse_assignments(text, kinds):
    """'name=value ...' into a dict converted by kinds (name -> int, float or str).

    Every name of kinds must be given once; validation is left to the caller.
    """
    items = []
    for word in text.split():
        name, sep, _ = word.partition("=")
        if sep and name in kinds:
            items.append(word)
        elif sep and name.isidentifier():
            raise ParameterError(f"unknown deck parameter {name} (in '{word}'); the "
                                 f"parameters are {', '.join(kinds)}")
        elif items:  # a value with whitespace in it: "out=a b" arrives as two words
            raise ParameterError(f"parameter {items[-1].partition('=')[0]} must be one word, "
                                 f"got '{items[-1].partition('=')[2]} {word}' (a value with "
                                 "whitespace in it, or several values for one -var)")
        else:
            raise ParameterError(f"unknown deck parameter '{word}'")
    params = {}
    for item in items:
        name, _, value = item.partition("=")
        if name in params:
            raise ParameterError(f"parameter {name} is given twice")
        params[name] = _convert(name, value, kinds[name])
    missing = [n for n in kinds if n not in params]
    if missing:
        raise ParameterError(f"missing deck parameters: {', '.join(missing)}")
    return params


def automatic_timestep(T):
    """The timestep of dt = auto at mean temperature T: COOL_DT up to COOL_T, else WARM_DT."""
    return COOL_DT if T <= COOL_T + 1e-12 else WARM_DT


def timestep(dt, T):
    """dt as a number (time units): 'auto' gives automatic_timestep(T), text is read as a
    number (ParameterError if it is none)."""
    if dt == "auto":
        return automatic_timestep(T)
    if isinstance(dt, str):
        if not FLOAT.match(dt) or not math.isfinite(float(dt)):
            raise ParameterError(f"parameter dt must be a finite number or 'auto', got '{dt}'")
        return float(dt)
    return float(dt)


def default_folder(p):
    """out = auto: the output folder that inputs/kappa.in names after p's parameters."""
    return f"out/kappa_T{p.T:g}_{p.thermostat}_N{p.N}_M{p.M}_dt{p.dt:g}"


def require(condition, message):
    if not condition:
        raise ParameterError(message)


def require_step_intervals(p, sample, label=None):
    """Check block, sample, restart_every, equil and run against dt and LAMMPS's int limits.

    Shared by the decks' validators; p has dt, block, restart_every, equil, run;
    sample: steps between records, which must divide a block; label: how the
    error message names them (default "sample (<sample>)").
    """
    blocksteps = p.block / p.dt
    require(p.block > 0 and abs(blocksteps - round(blocksteps)) < 1e-6 * blocksteps,
            f"block ({p.block}) must be a positive whole number of timesteps dt = {p.dt}")
    require(round(blocksteps) <= MAX_INT,
            f"block / dt = {blocksteps:.3g} steps is more than LAMMPS's largest step "
            f"interval {MAX_INT}")
    require(round(blocksteps) % sample == 0,
            f"{label or f'sample ({sample})'} must divide the {round(blocksteps)} steps "
            "of a block")
    require(p.restart_every >= p.block,
            f"restart_every ({p.restart_every}) must be at least one block ({p.block})")
    require((p.equil + p.run) / p.dt < MAX_STEPS, "equil + run is too many steps")
    require(round(p.restart_every / p.block) * round(blocksteps) <= MAX_INT,
            f"restart_every / dt = {p.restart_every / p.dt:.3g} steps is more than "
            f"LAMMPS's largest step interval {MAX_INT}")


def require_thermal_step(p):
    """Refuse a dt at which a 5-sigma thermal particle at p.T would cross more than a tenth
    of the kernel range p.h in one step (the decks of the periodic fluid)."""
    require(5.0 * math.sqrt(p.T) * p.dt < 0.1 * p.h,
            f"T = {p.T:.3g} with dt = {p.dt}: a thermal particle (5 sigma) would move "
            f"{5.0 * math.sqrt(p.T) * p.dt:.3g} per step, more than h / 10; choose a "
            "smaller dt")


def run_warnings(p, step_bias="the energy drift may bias the result (the analysis reports it)"):
    """The warnings of the periodic fluid's decks on p's run: fewer production blocks than
    the analysis needs, or a dt sqrt(T) / h above MAX_STEP_FRACTION (step_bias: what that
    does to the deck's result)."""
    found = []
    production = p.total_blocks() - p.equilibration_blocks()
    if production < MIN_PRODUCTION_BLOCKS:
        found.append(f"run = {p.run:g} gives {production} production block(s) of "
                     f"{p.block:g}: the analysis needs at least {MIN_PRODUCTION_BLOCKS}")
    step_fraction = p.dt * math.sqrt(p.T) / p.h
    if step_fraction > MAX_STEP_FRACTION:
        found.append(f"dt sqrt(T) / h = {step_fraction:.3g} is above {MAX_STEP_FRACTION}: "
                     f"{step_bias}")
    return found


def sample_steps(p):
    """Steps between samples inside a block.

    p's sample, or for sample = auto the largest divisor of the block's steps
    that spans at most SAMPLE_TIME time units (at least 1 step).
    """
    if p.sample != "auto":
        return int(p.sample)
    blocksteps = round(p.block / p.dt)
    if not 1 <= blocksteps <= MAX_INT:
        return 1  # require_step_intervals refuses such a block
    limit = max(1, int(SAMPLE_TIME / p.dt + 1e-9))
    divisors = set()
    for d in range(1, math.isqrt(blocksteps) + 1):
        if blocksteps % d == 0:
            divisors.update((d, blocksteps // d))
    return max(d for d in divisors if d <= limit)


def reservoir_temperatures(T, ratio):
    """(T_cold, T_hot) of inputs/kappa.in's reservoirs: mean T, T_hot / T_cold = ratio (the
    deck's lk_Tcold, lk_Thot)."""
    cold = 2.0 * T / (1.0 + ratio)
    return cold, ratio * cold


def nose_hoover_tau(tau_scale, atoms, temperature):
    """Nose-Hoover time of a reservoir of `atoms` particles at `temperature`: K_eq tau^2 =
    tau_scale^2 with K_eq = n k T in 2d (the paper's tau_scale = 1; lk_tau_cold, lk_tau_hot)."""
    return tau_scale / math.sqrt(atoms * temperature)


def neighbour_skin(p, fastest_speed=None):
    """Neighbour skin, length units: p's skin, or for skin = auto the distance that the
    fastest atom covers in 2 SKIN_LIFE_STEPS steps (one list then serves about
    SKIN_LIFE_STEPS steps), within [MIN_SKIN, h].  fastest_speed: default FAST_SPEED
    sqrt(k T_hot / m), the hot reservoir's fastest atom in inputs/kappa.in."""
    if p.skin != "auto":
        return float(p.skin)
    if fastest_speed is None:
        fastest_speed = FAST_SPEED * math.sqrt(reservoir_temperatures(p.T, p.ratio)[1])
    skin = 2.0 * SKIN_LIFE_STEPS * fastest_speed * p.dt
    return round(min(max(skin, MIN_SKIN), p.h), 2)


def fit_bins(N, binwidth, exclude):
    """Profile bins of a strip of length N lying wholly inside [exclude, N - exclude]."""
    tol = 1e-9 * max(1.0, N)
    return math.floor((N - exclude + tol) / binwidth) - math.ceil((exclude - tol) / binwidth)


def neighbours_per_atom(h, skin=SKIN, n=1.0, dimension=2):
    """Neighbours per atom in a half list (range h + skin) at number density n in 2d or 3d."""
    reach = h + skin
    ball = math.pi * reach**2 if dimension == 2 else 4.0 * math.pi * reach**3 / 3.0
    return 0.5 * n * ball


def ghost_atoms(p, skin=SKIN):
    """Ghost atoms of one rank owning the whole 4N x M box: all images within h + skin."""
    c = p.h + skin
    lx, ly = 4.0 * p.N, float(p.M)
    return (lx + 2 * c) * (ly + 2 * c) - lx * ly


def estimated_memory(p):
    """Rough memory of a run in bytes: atoms, ghost atoms and the half neighbour list."""
    atoms = 4.0 * p.N * p.M
    skin = neighbour_skin(p)
    return (atoms * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR * neighbours_per_atom(p.h, skin))
            + BYTES_PER_GHOST * ghost_atoms(p, skin))


class MetaRecord:
    """A dataclass that meta.json records: as_dict() gives its fields by name."""

    def as_dict(self):
        """name -> value, for meta.json."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class DeckParameters(MetaRecord):
    """What the decks' parameter types share: their fields are the deck's variables.

    A subclass declares its fields with their types and no defaults, and DECK, its deck
    file: a field left out when an instance is made takes the default of the deck's
    index line (deck_defaults).  An instance is validated when it is made
    (ParameterError names the first parameter out of range); parse() reads the deck's
    lk_params text.
    """

    DECK: ClassVar[Path]
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for name, hint in cls.__dict__.get("__annotations__", {}).items():
            if typing.get_origin(hint) is ClassVar:
                continue
            if name in cls.__dict__:
                raise TypeError(f"{cls.__name__}.{name} has a default of its own: a parameter's "
                                "default is its deck's index line")
            setattr(cls, name, dataclasses.field(default_factory=partial(_deck_default, cls, name)))

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        raise NotImplementedError

    @classmethod
    def names(cls):
        """The parameters' names, in the order of the deck."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def deck_defaults(cls, deck=None):
        """name -> DeckDefault (value, help) of every parameter, from the `variable NAME index
        VALUE  # help` lines of deck (default cls.DECK), checked against the fields (DeckError)."""
        path = Path(deck or cls.DECK)
        try:
            stat = path.stat()
        except OSError as error:
            raise _no_deck(path, error) from None
        return _deck_defaults(cls, str(path), stat.st_mtime_ns, stat.st_size)

    @classmethod
    def defaults(cls):
        """name -> default value, as in the deck's `index` lines (out: None where the deck
        names its folder itself)."""
        return {name: default.value for name, default in cls.deck_defaults().items()}

    @classmethod
    def help(cls):
        """name -> what the parameter is: the comment of its deck's index line."""
        return {name: default.help for name, default in cls.deck_defaults().items()}

    @classmethod
    def kinds(cls):
        """name -> int, float or str: how parse() converts each parameter's text."""
        hints = typing.get_type_hints(cls)
        return {name: next(a for a in typing.get_args(hints[name]) or (hints[name],)
                           if a is not type(None)) for name in cls.names()}

    @classmethod
    def parse(cls, text):
        """Parse 'name=value name=value ...' (the deck's lk_params; every name once)."""
        return cls(**parse_assignments(text, cls.kinds()))

    def total_blocks(self):
        """Blocks of equil + run: the deck runs a whole number of them."""
        return math.ceil((self.equil + self.run) / self.block - 1e-9)

    def equilibration_blocks(self):
        """Blocks that equil covers (the analysis discards them)."""
        return math.ceil(self.equil / self.block - 1e-9)

    # parameters added to a deck after runs were made with it: name -> the value those
    # runs used (as the parameter's type), for a meta.json that lacks the name
    ADDED_PARAMETERS: ClassVar[dict[str, object]] = {}

    @classmethod
    def completed(cls, values):
        """values (e.g. meta.json's 'params') with the ADDED_PARAMETERS it lacks."""
        return {**cls.ADDED_PARAMETERS, **values}

    @classmethod
    def from_mapping(cls, values):
        """The parameters of a dict such as meta.json's 'params', checked as parse() does."""
        values = cls.completed(values)
        return cls.parse(" ".join(f"{name}={values[name]}" for name in cls.names()))


@dataclass(frozen=True)
class KappaDerived(MetaRecord):
    """Values that follow from KappaParams (KappaParams.derived).

    blocksteps: steps per block; sample: steps between samples; nrepeat:
    samples per block; skin: neighbour skin (length); nsteps: total steps, a
    whole number of blocks; restartsteps: steps between restart files, whole
    blocks; T_cold, T_hot: reservoir temperatures (reservoir_temperatures);
    tau_cold, tau_hot: Nose-Hoover times of the N*M-particle reservoirs
    (nose_hoover_tau); atoms: 4 N M (density 1).
    """

    blocksteps: int
    sample: int
    nrepeat: int
    skin: float
    nsteps: int
    restartsteps: int
    T_cold: float
    T_hot: float
    tau_cold: float
    tau_hot: float
    atoms: int

    def deck_variables(self):
        """The lk_* values inputs/kappa.in reads besides ok/resume/restart/start."""
        return {"nsteps": self.nsteps, "blocksteps": self.blocksteps, "sample": self.sample,
                "nrepeat": self.nrepeat, "skin": repr(self.skin),
                "restartsteps": self.restartsteps, "Tcold": repr(self.T_cold),
                "Thot": repr(self.T_hot), "tau_cold": repr(self.tau_cold),
                "tau_hot": repr(self.tau_hot)}


@dataclass(frozen=True)
class KappaParams(DeckParameters):
    """The parameters of inputs/kappa.in (reduced units: m = k = 1, density 1).

    The fields are the deck's parameters in its order, with the types the code reads them
    as; their defaults and meanings are the deck's index lines (defaults(), help()).  dt =
    auto is automatic_timestep(T) and out = auto default_folder(), both resolved when the
    parameters are made; exclude, sample and skin = auto are resolved by the analysis
    (exclude: h), sample_steps and neighbour_skin (derived).
    """

    DECK: ClassVar[Path] = REPO_ROOT / "inputs" / "kappa.in"
    # parameters that may change when a run is resumed: they do not alter the trajectory
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ("run", "dump_every")

    N: int
    M: int
    thermostat: str
    T: float
    ratio: float
    h: float
    dt: Union[str, float]
    equil: float
    run: float
    seed: int
    block: float
    sample: str
    binwidth: float
    exclude: str
    tau_scale: float
    skin: str
    restart_every: float
    dump_every: int
    out: str

    def __post_init__(self):
        # dt and out = auto resolved here: meta.json, the analysis and every door see the
        # numbers and the folder the run has
        object.__setattr__(self, "dt", timestep(self.dt, self.T))
        if self.out == "auto":
            object.__setattr__(self, "out", default_folder(self))
        super().__post_init__()

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        require(self.N >= 1, f"N (strip length) must be >= 1, got {self.N}")
        require(self.M >= 1, f"M (strip height) must be >= 1, got {self.M}")
        require(self.N * self.M >= 2,
                 f"N x M = {self.N} x {self.M} puts one particle in each strip: velocity create "
                 "removes a strip's momentum, which leaves a single particle at rest and the "
                 "reservoir without a temperature; use N M >= 2")
        require(self.thermostat in THERMOSTATS,
                 f"thermostat must be G (Gaussian) or N (Nose-Hoover), got '{self.thermostat}'")
        require(self.T > 0, f"T (mean temperature) must be > 0, got {self.T}")
        require(self.ratio > 0, f"ratio (T_hot/T_cold) must be > 0, got {self.ratio}")
        require(self.h > 0, f"h (kernel range) must be > 0, got {self.h}")
        require(self.dt > 0, f"dt must be > 0, got {self.dt}")
        require(self.equil >= 0, f"equil must be >= 0, got {self.equil}")
        require(self.run > 0, f"run must be > 0, got {self.run}")
        require(1 <= self.seed < 2**31, f"seed must be an integer in [1, 2^31), got {self.seed}")
        require(self.tau_scale > 0, f"tau_scale must be > 0, got {self.tau_scale}")
        require(self.dump_every >= 0, f"dump_every must be >= 0, got {self.dump_every}")
        if self.sample != "auto":
            sample = _convert("sample", self.sample, int)
            require(sample >= 1, f"sample must be >= 1 step, got {sample}")
        if self.skin != "auto":
            skin = _convert("skin", self.skin, float)
            require(skin > 0, f"skin must be 'auto' or > 0, got {self.skin}")
        require(0 < self.binwidth <= 1, f"binwidth must be in (0, 1], got {self.binwidth}")
        bins_per_strip = self.N / self.binwidth
        require(abs(bins_per_strip - round(bins_per_strip)) < 1e-9,
                 f"binwidth {self.binwidth} must divide the strip length N = {self.N}")
        if self.exclude != "auto":
            exclude = _convert("exclude", self.exclude, float)
            require(exclude >= 0, f"exclude must be 'auto' or >= 0, got {self.exclude}")
            left = fit_bins(self.N, self.binwidth, exclude)
            require(left >= 2,
                     f"exclude {self.exclude} leaves {max(left, 0)} bin(s) of width "
                     f"{self.binwidth} in a strip of length N = {self.N}; the straight-line fit "
                     "needs at least 2")
        require(bool(self.out), "out (output folder) must not be empty")
        require_step_intervals(self, sample_steps(self))
        require(self.dump_every <= MAX_INT,
                 f"dump_every must be at most {MAX_INT} steps, got {self.dump_every}")
        require(not any(c.isspace() for c in self.out),
                 f"out (output folder) must not contain whitespace, got '{self.out}'")
        # fix reflect/internal stops a run in which an atom crosses its whole strip in one
        # step; refuse runs in which a 5-sigma atom of the hot reservoir would
        t_hot = reservoir_temperatures(self.T, self.ratio)[1]
        require(5.0 * math.sqrt(t_hot) * self.dt < self.N,
                 f"T_hot = {t_hot:.3g} with dt = {self.dt}: a thermal atom (5 sigma) would move "
                 f"{5.0 * math.sqrt(t_hot) * self.dt:.3g} per step, more than the strip length "
                 f"N = {self.N}; choose a smaller dt")
        if self.thermostat == "N":
            tau = nose_hoover_tau(self.tau_scale, self.N * self.M, t_hot)
            require(tau >= MIN_TAU_STEPS * self.dt,
                     f"Nose-Hoover tau of the hot reservoir = tau_scale / sqrt(K_eq) = {tau:.3g} "
                     f"is {tau / self.dt:.2g} timesteps: below {MIN_TAU_STEPS} steps the "
                     "thermostat is unstable; raise tau_scale or lower dt")
        memory = estimated_memory(self)
        require(memory <= MAX_MEMORY_BYTES,
                 f"4(N x M) = 4({self.N} x {self.M}) with h = {self.h} would need about "
                 f"{memory / 2**30:.3g} GiB ({4 * self.N * self.M:.3g} atoms and "
                 f"{ghost_atoms(self, neighbour_skin(self)):.3g} ghost atoms within h + skin of the "
                 f"box, about {neighbours_per_atom(self.h, neighbour_skin(self)):.3g} neighbours "
                 "each); the limit is "
                 f"{MAX_MEMORY_BYTES / 2**30:g} GiB")

    def warnings(self):
        """Settings that run but make kappa doubtful, as messages (docs/stability.md).

        The deck prints them when a segment starts and kappa.json lists them.
        """
        found = []
        production = self.total_blocks() - self.equilibration_blocks()
        if production < MIN_PRODUCTION_BLOCKS:
            found.append(f"run = {self.run:g} gives {production} production block(s) of "
                         f"{self.block:g}: kappa needs at least {MIN_PRODUCTION_BLOCKS} "
                         f"(run >= {MIN_PRODUCTION_BLOCKS * self.block:g}); no kappa at the end")
        if self.N < 2 * self.h:
            found.append(f"strip length N = {self.N} is shorter than 2h = {2 * self.h:g}: "
                         "particles in the middle of a strip interact across both its walls, the "
                         "profile inside a strip is not linear and kappa is not the fluid's bulk "
                         "conductivity")
        if self.M < 2 * self.h:
            found.append(f"strip height M = {self.M} is less than 2h = {2 * self.h:g}: every "
                         "particle interacts with its own periodic images in y")
        t_hot = reservoir_temperatures(self.T, self.ratio)[1]
        step_fraction = self.dt * math.sqrt(t_hot) / self.h
        if step_fraction > MAX_STEP_FRACTION:
            found.append(f"dt sqrt(T_hot) / h = {step_fraction:.3g} is above {MAX_STEP_FRACTION}: "
                         "the energy drift of the integration may bias kappa (kappa.json reports "
                         "the measured drift); a smaller dt is safer")
        if self.thermostat == "N":
            tau = nose_hoover_tau(self.tau_scale, self.N * self.M, t_hot)
            if tau < WARN_TAU_STEPS * self.dt:
                found.append(f"Nose-Hoover tau of the hot reservoir = {tau:.3g} is only "
                             f"{tau / self.dt:.2g} timesteps: the thermostat's oscillation is "
                             "poorly resolved; a larger tau_scale or a smaller dt is safer")
        if self.ratio == 1:
            found.append("ratio = 1: both reservoirs at the same temperature, no gradient; "
                         "kappa is 0/0 (an equilibrium run)")
        return found

    @cached_property
    def derived(self):
        """The KappaDerived of these parameters."""
        blocksteps = int(round(self.block / self.dt))
        sample = sample_steps(self)
        restart_blocks = max(1, int(round(self.restart_every / self.block)))
        t_cold, t_hot = reservoir_temperatures(self.T, self.ratio)
        n_reservoir = self.N * self.M
        return KappaDerived(
            blocksteps=blocksteps, sample=sample, nrepeat=blocksteps // sample,
            skin=neighbour_skin(self), nsteps=self.total_blocks() * blocksteps,
            restartsteps=restart_blocks * blocksteps, T_cold=t_cold, T_hot=t_hot,
            tau_cold=nose_hoover_tau(self.tau_scale, n_reservoir, t_cold),
            tau_hot=nose_hoover_tau(self.tau_scale, n_reservoir, t_hot),
            atoms=4 * n_reservoir)
