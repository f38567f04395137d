"""Parameters of inputs/shock.in: a plane shock driven by the Lucy fluid streaming against a wall.

Reduced units (m = k = 1); the fluid starts at number density rho0 = 1 (the square lattice of
spacing 1) and temperature T0.

Mean-field equation of state (the sizes and refusals here; the analysis measures the real one)
---------------------------------------------------------------------------------------------
Lucy's kernel, the pair potential, has unit integral over the plane.  With the pairs
uncorrelated the potential energy per particle is rho/2 (each particle sees rho d^2r partners
at phi(r), half of each pair's energy its own), so per particle (= per unit mass)

    e = T + rho / 2                     (kinetic T in 2d, potential rho / 2)
    P = rho T + rho^2 / 2 = rho e       (virial: rho^2/2, the same integral)

P = (gamma - 1) rho e with gamma = 2: the mean-field Lucy fluid is a gamma = 2 polytrope.  Along
an isentrope (de = P drho / rho^2) T is proportional to rho, so

    c^2 = (dP/drho)_s = 2 T + rho       c0 = sqrt(2 T0 + rho0)    (1.068 at T0 = 0.07)

The Rankine-Hugoniot conditions (docs/shock.md) with this equation of state are those of an
ideal gas of gamma = 2; a piston (here the wall) driving the fluid at u_p gives the shock speed

    U_s = (gamma + 1) u_p / 4 + sqrt(((gamma + 1) u_p / 4)^2 + c0^2)
        = 3 u_p / 4 + sqrt(9 u_p^2 / 16 + c0^2)

and rho1 = rho0 U_s / (U_s - u_p), P1 = P0 + rho0 U_s u_p, e1 = e0 + (P0 + P1)(1/rho0 - 1/rho1)/2,
T1 = e1 - rho1 / 2 (mean_field_hugoniot).  The real fluid at rho = 1, T = 0.07 has U/N = 0.428
and a virial pressure 0.485 against the mean field's 0.5 (results/equilibrium): these are
estimates to some 10 %, used with a margin.

Kinematics of the usable time (lab frame, the frame of the wall)
----------------------------------------------------------------
At t = 0 (the start of production) the fluid fills 0 < x < Lx and moves at -u_p; the wall at
x = 0 is at rest.  The shock leaves the wall at the lab speed U_s - u_p (the shocked fluid
behind it is at rest): x_s(t) = (U_s - u_p) t.  The far end x = Lx is left by the stream (the
deck keeps a reflecting wall there, which the fluid moves away from): a rarefaction fan starts
there, whose head moves into the undisturbed stream at the sound speed c0 relative to it, that
is at the lab velocity -(u_p + c0): x_r(t) = Lx - (u_p + c0) t.  Ahead of x_r the stream is
undisturbed; the two meet when (U_s - u_p) t + (u_p + c0) t = Lx, at

    t_meet = Lx / (U_s + c0)

(u_p drops out: the stream carries both towards each other).  A run is refused unless the head
is still MARGIN_H h ahead of the front when it ends (the front has a width and a precursor):

    run <= (Lx - MARGIN_H h) / (U_s + c0)      i.e.  Lx >= run (U_s + c0) + MARGIN_H h

with the mean-field c0 and U_s above.  The shocked column grows by U_s - u_p per time unit, so
the shock travels (U_s - u_p) run before the run ends.
"""

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import ClassVar, NamedTuple, Optional

from .params import (BYTES_PER_ATOM, BYTES_PER_NEIGHBOUR, FAST_SPEED, MAX_MEMORY_BYTES,
                     MAX_STEP_FRACTION, DeckParameters, MetaRecord, _convert, neighbour_skin,
                     neighbours_per_atom, require, require_step_intervals)
from .plugin import REPO_ROOT

RHO0 = 1.0          # number density of the square lattice of spacing 1
GAMMA = 2.0         # the mean-field Lucy fluid is a gamma = 2 polytrope
# the rarefaction's head must still be this many kernel ranges ahead of the front at the end
MARGIN_H = 5.0
# a shock that travels less than this many kernel ranges gives few blocks to fit and average
MIN_TRAVEL_H = 10.0


def mean_field_energy(rho, T):
    """Internal energy per particle of the mean-field Lucy fluid: T + rho / 2."""
    return T + rho / 2.0


def mean_field_pressure(rho, T):
    """Pressure of the mean-field Lucy fluid: rho T + rho^2 / 2 (= rho e)."""
    return rho * T + rho**2 / 2.0


def mean_field_sound_speed(rho, T):
    """Adiabatic sound speed of the mean-field Lucy fluid: sqrt(2 T + rho)."""
    return math.sqrt(2.0 * T + rho)


class Hugoniot(NamedTuple):
    """The mean-field shocked state for piston speed u_p into (rho0, T0): shock speed U_s,
    sound speed c0 ahead, rho1, P1, e1 (per particle), T1 behind."""

    U_s: float
    c0: float
    rho1: float
    P1: float
    e1: float
    T1: float


def mean_field_hugoniot(rho0, T0, u_p):
    """The Hugoniot state of the mean-field (gamma = 2) Lucy fluid (module docstring)."""
    c0 = mean_field_sound_speed(rho0, T0)
    a = (GAMMA + 1.0) * u_p / 4.0
    U_s = a + math.sqrt(a * a + c0 * c0)
    rho1 = rho0 * U_s / (U_s - u_p)
    P0, e0 = mean_field_pressure(rho0, T0), mean_field_energy(rho0, T0)
    P1 = P0 + rho0 * U_s * u_p
    e1 = e0 + 0.5 * (P0 + P1) * (1.0 / rho0 - 1.0 / rho1)
    return Hugoniot(U_s=U_s, c0=c0, rho1=rho1, P1=P1, e1=e1, T1=e1 - rho1 / 2.0)


@dataclass(frozen=True)
class ShockDerived(MetaRecord):
    """Values that follow from ShockParams (ShockParams.derived).

    blocksteps: steps per profile and energy record; nrepeat: samples per block;
    equilsteps, nsteps: equilibration and total steps, whole blocks; restartsteps: steps
    between restart files; dumpsteps: steps between atom dumps (0: none); Lx, Ly: the box's sides (length); atoms: Lx Ly (density 1);
    skin: neighbour skin (length); u_p: the piston speed.  Mean-field estimates (module docstring): c0 (sound speed
    ahead), U_s (shock speed into the fluid at rest), rho1 and T1 (shocked state),
    meeting_time = Lx / (U_s + c0) and usable_time = (Lx - MARGIN_H h) / (U_s + c0) (time
    units after the stream starts).
    """

    blocksteps: int
    nrepeat: int
    equilsteps: int
    nsteps: int
    restartsteps: int
    dumpsteps: int
    Lx: int
    Ly: int
    atoms: int
    skin: float
    u_p: float
    c0: float
    U_s: float
    rho1: float
    T1: float
    meeting_time: float
    usable_time: float

    def deck_variables(self):
        """The lk_* values inputs/shock.in reads besides ok/resume/restart/start."""
        return {"nsteps": self.nsteps, "equilsteps": self.equilsteps,
                "blocksteps": self.blocksteps, "nrepeat": self.nrepeat,
                "restartsteps": self.restartsteps, "dumpsteps": self.dumpsteps,
                "front_speed": repr(self.U_s - self.u_p), "Lx": self.Lx, "Ly": self.Ly,
                "skin": repr(self.skin)}


@dataclass(frozen=True)
class ShockParams(DeckParameters):
    """The parameters of inputs/shock.in (reduced units: m = k = 1, density 1).

    The fields are the deck's parameters in its order, with the types the code reads them
    as; their defaults and meanings are the deck's index lines (defaults(), help()); out's
    default is None, the deck names the folder after the parameters.  skin = auto: a list
    lasts ~SKIN_LIFE_STEPS steps for the fastest atom, the stream's u_p plus a fast thermal
    atom of the shocked fluid (mean-field T1).
    """

    DECK: ClassVar[Path] = REPO_ROOT / "inputs" / "shock.in"
    # parameters that may change when a run is resumed: they do not alter the trajectory
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ("run", "dump_every")
    # runs made before dump_every dumped no atoms
    ADDED_PARAMETERS: ClassVar[dict[str, object]] = {"dump_every": 0}

    T0: float
    u_p: float
    Lx: int
    Ly: int
    h: float
    dt: float
    equil: float
    run: float
    seed: int
    binwidth: float
    sample: int
    block: float
    restart_every: float
    dump_every: int
    skin: str
    out: Optional[str]

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        require(self.T0 > 0, f"T0 (temperature ahead of the shock) must be > 0, got {self.T0}")
        require(self.u_p > 0, f"u_p (piston speed) must be > 0, got {self.u_p}: the fluid "
                              "streams at -u_p against the wall at xlo")
        require(self.h > 0, f"h (kernel range) must be > 0, got {self.h}")
        require(self.dt > 0, f"dt must be > 0, got {self.dt}")
        require(self.equil >= 0, f"equil must be >= 0, got {self.equil}")
        require(self.run > 0, f"run must be > 0, got {self.run}")
        require(1 <= self.seed < 2**31, f"seed must be an integer in [1, 2^31), got {self.seed}")
        require(self.sample >= 1, f"sample must be >= 1 step, got {self.sample}")
        require(bool(self.out) and not any(c.isspace() for c in self.out),
                f"out (output folder) must be one word, got '{self.out}'")
        if self.skin != "auto":
            require(_convert("skin", self.skin, float) > 0,
                    f"skin must be 'auto' or > 0, got {self.skin}")
        require(self.Lx > 0 and self.Ly > 0,
                f"Lx and Ly (box sides) must be > 0, got {self.Lx}, {self.Ly}")
        require(0 < self.binwidth <= self.Lx / 4,
                f"binwidth = {self.binwidth} must be in (0, Lx / 4 = {self.Lx / 4:g}]: a bin "
                f"wider than a quarter of the box (Lx = {self.Lx}) cannot resolve the shock")
        bins = self.Lx / self.binwidth
        require(abs(bins - round(bins)) < 1e-9 * bins,
                f"binwidth {self.binwidth} must divide the box length Lx = {self.Lx}")
        reach = 2.0 * (self.h + self.neighbour_skin())
        require(self.Ly >= reach,
                f"box side Ly = {self.Ly} is below {reach:.3g} = 2 (h + skin): a particle "
                "would interact with several images of one partner")
        memory = self.Lx * self.Ly * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR
                                      * neighbours_per_atom(self.h, self.neighbour_skin()))
        require(memory <= MAX_MEMORY_BYTES,
                f"a {self.Lx} x {self.Ly} box with h = {self.h} would need about "
                f"{memory / 2**30:.3g} GiB; the limit is {MAX_MEMORY_BYTES / 2**30:g} GiB")
        require_step_intervals(self, self.sample)
        require(self.dump_every >= 0, f"dump_every (steps between dumps of the atoms near the "
                                      f"front; 0 = none) must be >= 0, got {self.dump_every}")
        hugoniot = self.hugoniot()
        fastest = self.u_p + 5.0 * math.sqrt(max(hugoniot.T1, self.T0))
        require(fastest * self.dt < 0.1 * self.h,
                f"u_p = {self.u_p:g} with dt = {self.dt}: the stream plus a 5-sigma particle of "
                f"the shocked fluid (mean-field T1 = {hugoniot.T1:.3g}) would move "
                f"{fastest * self.dt:.3g} per step, more than h / 10; choose a smaller dt")
        usable = self.usable_time()
        if self.run > usable:
            speed = hugoniot.U_s + hugoniot.c0
            require(False,
                    f"box too short: Lx = {self.Lx} with run = {self.run:g}: the rarefaction "
                    f"from xhi (head at lab speed -(u_p + c0) = {-(self.u_p + hugoniot.c0):.3g}) "
                    f"comes within {MARGIN_H:g} h of the shock (lab speed U_s - u_p = "
                    f"{hugoniot.U_s - self.u_p:.3g}) after (Lx - {MARGIN_H:g} h) / (U_s + c0) = "
                    f"{max(usable, 0.0):.3g} time units (mean-field c0 = {hugoniot.c0:.3g}, "
                    f"U_s = {hugoniot.U_s:.3g}); give Lx >= "
                    f"{math.ceil(self.run * speed + MARGIN_H * self.h)} or run <= "
                    f"{max(usable, 0.0):.3g}")

    def warnings(self):
        """Settings that run but make the shock's analysis doubtful, as messages."""
        found = []
        hugoniot = self.hugoniot()
        travel = (hugoniot.U_s - self.u_p) * self.run
        if travel < MIN_TRAVEL_H * self.h:
            found.append(f"the shock travels about {travel:.3g} (mean field) in run = "
                         f"{self.run:g}, less than {MIN_TRAVEL_H:g} h: few blocks for its "
                         "speed and profiles")
        step_fraction = self.dt * math.sqrt(hugoniot.T1) / self.h
        if step_fraction > MAX_STEP_FRACTION:
            found.append(f"dt sqrt(T1) / h = {step_fraction:.3g} (mean-field shocked T1 = "
                         f"{hugoniot.T1:.3g}) is above {MAX_STEP_FRACTION}: the energy drift may "
                         "bias the profiles (the analysis reports it)")
        if self.u_p >= 2.0 * hugoniot.c0:
            found.append(f"u_p = {self.u_p:g} >= 2 c0 = {2 * hugoniot.c0:.3g}: the stream "
                         "tears away from the wall at xhi (a void opens there); the usable "
                         "time is unchanged")
        return found

    def hugoniot(self):
        """The mean-field Hugoniot state of these parameters (mean_field_hugoniot)."""
        return mean_field_hugoniot(RHO0, self.T0, self.u_p)

    def usable_time(self):
        """(Lx - MARGIN_H h) / (U_s + c0): time units after the stream starts until the
        rarefaction's head comes within MARGIN_H h of the front (mean field)."""
        hugoniot = self.hugoniot()
        return (self.Lx - MARGIN_H * self.h) / (hugoniot.U_s + hugoniot.c0)

    def neighbour_skin(self):
        """The skin (params.neighbour_skin), for skin = auto from the stream's speed plus the
        fastest thermal atom of the shocked fluid."""
        return neighbour_skin(self, self.u_p + FAST_SPEED * math.sqrt(
            max(self.hugoniot().T1, self.T0)))

    @cached_property
    def derived(self):
        """The ShockDerived of these parameters."""
        blocksteps = int(round(self.block / self.dt))
        hugoniot = self.hugoniot()
        return ShockDerived(
            blocksteps=blocksteps, nrepeat=blocksteps // self.sample,
            equilsteps=self.equilibration_blocks() * blocksteps,
            nsteps=self.total_blocks() * blocksteps,
            restartsteps=max(1, int(round(self.restart_every / self.block))) * blocksteps,
            dumpsteps=self.dump_every,
            Lx=self.Lx, Ly=self.Ly, atoms=self.Lx * self.Ly, skin=self.neighbour_skin(),
            u_p=self.u_p, c0=hugoniot.c0, U_s=hugoniot.U_s, rho1=hugoniot.rho1, T1=hugoniot.T1,
            meeting_time=self.Lx / (hugoniot.U_s + hugoniot.c0),
            usable_time=self.usable_time())
