"""Parameters of inputs/nemd.in: wall-free nonequilibrium kappa of the periodic Lucy fluid.

A periodic Lx x Ly box at density 1; fix ehex adds F per time unit to the slab [0, slab)
and removes it from [Lx/2, Lx/2 + slab), so J = F / (2 Ly) crosses each of the two halves
between the slabs.  F = auto aims at the temperature difference dT x T between the slabs'
centres with kappa0 (auto: the rough kappa(T) of KAPPA_GUESS); the analysis measures the
difference the run got.
"""

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import ClassVar, Optional

from .params import (BYTES_PER_ATOM, BYTES_PER_NEIGHBOUR, FAST_SPEED, MAX_MEMORY_BYTES,
                     DeckParameters, MetaRecord, _convert, neighbour_skin, neighbours_per_atom,
                     require, require_step_intervals, require_thermal_step, run_warnings)
from .plugin import REPO_ROOT

# kappa(T) to aim F at (F = auto): the Green-Kubo boxes at density 1, h = 3 give about 2.2
# at T = 0.07 and 37 at T = 0.49 (results/green_kubo), kappa ~ T^1.5 between them.  Only the
# temperature difference a run gets depends on it, not the kappa it measures.
KAPPA_GUESS = (0.07, 2.2, 1.5)     # (T, kappa at T, exponent)
# the largest temperature difference between the slabs, in units of T, for which the
# measured kappa is the fluid's at the mean temperature (kappa(T) curves the profile)
MAX_DT = 0.5
# bins whose centres the gradient fit needs in each half
MIN_FIT_BINS = 4


def kappa_guess(T):
    """The rough kappa(T) that F = auto aims with (KAPPA_GUESS), kappa's units."""
    T0, kappa0, exponent = KAPPA_GUESS
    return kappa0 * (T / T0) ** exponent


@dataclass(frozen=True)
class NemdDerived(MetaRecord):
    """Values that follow from NemdParams (NemdParams.derived).

    blocksteps: steps per record; nrepeat: samples per record; meltsteps, equilsteps,
    nsteps: melt, equilibration and total steps, whole blocks; restartsteps: steps between
    restart files; F: the energy per time unit into the hot slab; flux: J = F / (2 Ly),
    energy per time unit and length crossing each half; gradient: the |dT/dx| that F keeps
    with the guessed kappa (the deck's initial profile); atoms: Lx Ly; skin: neighbour skin.
    """

    blocksteps: int
    nrepeat: int
    meltsteps: int
    equilsteps: int
    nsteps: int
    restartsteps: int
    F: float
    flux: float
    gradient: float
    atoms: int
    skin: float

    def deck_variables(self):
        """The lk_* values inputs/nemd.in reads besides ok/resume/restart/start."""
        return {"nsteps": self.nsteps, "meltsteps": self.meltsteps,
                "equilsteps": self.equilsteps, "blocksteps": self.blocksteps,
                "nrepeat": self.nrepeat, "restartsteps": self.restartsteps,
                "F": repr(self.F), "gradient": repr(self.gradient), "skin": repr(self.skin)}


@dataclass(frozen=True)
class NemdParams(DeckParameters):
    """The parameters of inputs/nemd.in (reduced units: m = k = 1, density 1).

    The fields are the deck's parameters in its order; their defaults and meanings are the
    deck's index lines (defaults(), help()); out's default is None, the deck names the
    folder after the parameters.
    """

    DECK: ClassVar[Path] = REPO_ROOT / "inputs" / "nemd.in"
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ("run",)

    T: float
    Lx: int
    Ly: int
    h: float
    dt: float
    F: str
    dT: float
    kappa0: str
    slab: float
    melt: float
    equil: float
    run: float
    seed: int
    sample: int
    block: float
    binwidth: float
    exclude: float
    restart_every: float
    skin: str
    out: Optional[str]

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        require(self.T > 0, f"T (temperature) must be > 0, got {self.T}")
        require(self.h > 0, f"h (kernel range) must be > 0, got {self.h}")
        require(self.dt > 0, f"dt must be > 0, got {self.dt}")
        require(0 < self.dT <= MAX_DT, f"dT (temperature difference / T) must be in (0, "
                                       f"{MAX_DT}], got {self.dT}")
        if self.kappa0 != "auto":
            require(_convert("kappa0", self.kappa0, float) > 0,
                    f"kappa0 (the kappa F = auto aims with) must be 'auto' or > 0, got "
                    f"{self.kappa0}")
        if self.F != "auto":
            require(_convert("F", self.F, float) > 0,
                    f"F (energy per time unit into the hot slab) must be 'auto' or > 0, "
                    f"got {self.F}")
        require(self.melt >= 0, f"melt must be >= 0, got {self.melt}")
        require(self.equil >= self.melt, f"equil ({self.equil}) must include melt "
                                         f"({self.melt})")
        require(self.run > 0, f"run must be > 0, got {self.run}")
        require(1 <= self.seed < 2**31, f"seed must be an integer in [1, 2^31), got {self.seed}")
        require(self.sample >= 1, f"sample must be >= 1 step, got {self.sample}")
        require(bool(self.out) and not any(c.isspace() for c in self.out),
                f"out (output folder) must be one word, got '{self.out}'")
        if self.skin != "auto":
            require(_convert("skin", self.skin, float) > 0,
                    f"skin must be 'auto' or > 0, got {self.skin}")
        reach = 2.0 * (self.h + self.neighbour_skin())
        require(self.Ly >= reach and self.Lx >= reach,
                f"box {self.Lx} x {self.Ly}: each side must be at least {reach:.3g} = 2 (h + "
                "skin), or a particle would interact with several images of one partner")
        require(self.binwidth > 0, f"binwidth must be > 0, got {self.binwidth}")
        for name, length in (("slab", self.slab), ("Lx / 2", self.Lx / 2)):
            bins = length / self.binwidth
            require(abs(bins - round(bins)) < 1e-9 * max(1.0, bins) and round(bins) >= 1,
                    f"binwidth = {self.binwidth} must divide {name} = {length:g}, so that the "
                    "profile's bins end where the slabs end")
        require(self.slab >= self.binwidth and self.slab < self.Lx / 2,
                f"slab = {self.slab} must be at least one bin ({self.binwidth}) and shorter "
                f"than Lx / 2 = {self.Lx / 2:g}")
        require(self.exclude >= 0, f"exclude must be >= 0, got {self.exclude}")
        require(self.fit_bins() >= MIN_FIT_BINS,
                f"Lx = {self.Lx}, slab = {self.slab}, exclude = {self.exclude} and binwidth = "
                f"{self.binwidth} leave {self.fit_bins()} bins between the slabs for the "
                f"gradient fit in each half; it needs at least {MIN_FIT_BINS}")
        memory = self.Lx * self.Ly * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR
                                      * neighbours_per_atom(self.h, self.neighbour_skin()))
        require(memory <= MAX_MEMORY_BYTES,
                f"a {self.Lx} x {self.Ly} box with h = {self.h} would need about "
                f"{memory / 2**30:.3g} GiB; the limit is {MAX_MEMORY_BYTES / 2**30:g} GiB")
        require_step_intervals(self, self.sample)
        require(abs(self.melt / self.block - round(self.melt / self.block)) < 1e-9,
                f"melt ({self.melt}) must be a whole number of blocks ({self.block})")
        # eHEX takes F dt from the cold slab each step: refuse an F that would take a
        # tenth of the slab's kinetic energy in one time unit (ehex would stop on it)
        slab_energy = self.slab * self.Ly * self.T
        require(self.heat_rate() < 0.1 * slab_energy,
                f"F = {self.heat_rate():.3g} would take more than a tenth of the cold slab's "
                f"kinetic energy ({slab_energy:.3g}) every time unit; choose a smaller F or dT")
        require_thermal_step(self)

    def warnings(self):
        """Settings that run but make kappa doubtful, as messages."""
        found = run_warnings(self)
        relaxation = self.relaxation_time()
        if self.equil - self.melt < relaxation:
            found.append(f"equil - melt = {self.equil - self.melt:g} is shorter than the "
                         f"slowest relaxation time of the profile, about {relaxation:.3g} "
                         "(Lx^2 / (4 pi^2 D_T) with the guessed kappa): the production may "
                         "start before the steady state")
        return found

    def heat_rate(self):
        """F, energy per time unit into the hot slab (F = auto: what aims at dT)."""
        if self.F != "auto":
            return float(self.F)
        return 2.0 * self.Ly * self.kappa_aimed() * self.aimed_gradient()

    def kappa_aimed(self):
        """kappa0, or for kappa0 = auto the rough kappa_guess(T): what F = auto and the
        deck's initial profile aim with."""
        return kappa_guess(self.T) if self.kappa0 == "auto" else float(self.kappa0)

    def aimed_gradient(self):
        """The |dT/dx| of a temperature difference dT x T between the slabs' centres."""
        return self.dT * self.T / (self.Lx / 2.0)

    def relaxation_time(self):
        """The slowest decay time of the temperature profile, Lx^2 / (4 pi^2 D_T), with
        D_T = kappa / c_p and c_p about 2 per particle: time units."""
        return self.Lx**2 / (4.0 * math.pi**2 * self.kappa_aimed() / 2.0)

    def fit_bins(self):
        """Bins wholly between the slabs and outside the excluded bands, in one half."""
        inner = self.Lx / 2.0 - self.slab - 2.0 * self.exclude
        return max(0, math.floor(inner / self.binwidth + 1e-9))

    def neighbour_skin(self):
        """The skin (params.neighbour_skin), for skin = auto from the hot slab's fastest
        thermal atom."""
        return neighbour_skin(self, FAST_SPEED * math.sqrt(self.T * (1.0 + self.dT)))

    @cached_property
    def derived(self):
        """The NemdDerived of these parameters."""
        blocksteps = int(round(self.block / self.dt))
        F = self.heat_rate()
        flux = F / (2.0 * self.Ly)
        return NemdDerived(
            blocksteps=blocksteps, nrepeat=blocksteps // self.sample,
            meltsteps=int(round(self.melt / self.block)) * blocksteps,
            equilsteps=self.equilibration_blocks() * blocksteps,
            nsteps=self.total_blocks() * blocksteps,
            restartsteps=max(1, int(round(self.restart_every / self.block))) * blocksteps,
            F=F, flux=flux, gradient=flux / self.kappa_aimed(), atoms=self.Lx * self.Ly,
            skin=self.neighbour_skin())
