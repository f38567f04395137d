"""Parameters of inputs/fluid.in: a periodic Lucy fluid in 2d or 3d, at rest or sheared.

The box holds L^dimension particles (2d: Lx Ly when both are given) on a square or simple
cubic lattice of spacing n^(-1/dimension), n the number density.

shear_rate = 0: thermostatted equilibration (fix temp/rescale), then plain NVE; the deck
records the stress and heat-flux series for Green-Kubo integrals, and with modes = n > 0 the
Fourier modes of the density and currents for the wave vectors 0 < |n| <= n (compute
fourier/modes, modes.<start>.dat every `sample` steps: lucy_kappa.sound).
shear_rate > 0: planar Couette flow by fix deform (xy erate, remap v) throughout, with
Newton's equations and fix temp/rescale on the velocities relative to the flow
(shear_dynamics newton) or with fix nvt/sllod (sllod); the mean shear stress gives
eta(shear_rate) = -<P_xy> / shear_rate.
"""

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import ClassVar, Optional

from .params import (BYTES_PER_ATOM, BYTES_PER_NEIGHBOUR, FAST_SPEED, MAX_MEMORY_BYTES, SKIN,
                     DeckParameters, MetaRecord, _convert, neighbour_skin,
                     neighbours_per_atom, require, require_step_intervals,
                     require_thermal_step, run_warnings)
from .plugin import REPO_ROOT

SHEAR_DYNAMICS = {"newton": "fix nve + fix temp/rescale on temp/deform",
                  "sllod": "fix nvt/sllod"}
# the tilt of a sheared box reaches half its length before fix deform flips it; the
# distance between the box's x faces is then L / sqrt(1.25)
MAX_TILT_STRETCH = math.sqrt(1.25)


@dataclass(frozen=True)
class FluidDerived(MetaRecord):
    """Values that follow from FluidParams (FluidParams.derived).

    blocksteps: steps per energy record; recordsteps: steps per record of the stress
    and flux series (sample x average); equilsteps, nsteps: equilibration and
    total steps, whole blocks; restartsteps: steps between restart files;
    dimension: 2 or 3; Lx, Ly, Lz: the box's sides in lattice spacings (FluidParams.sites);
    spacing: the lattice spacing n^(-1/dimension) (length); atoms:
    Lx Ly Lz; skin: neighbour skin (length).
    """

    blocksteps: int
    recordsteps: int
    equilsteps: int
    nsteps: int
    restartsteps: int
    dimension: int
    Lx: int
    Ly: int
    Lz: int
    spacing: float
    atoms: int
    skin: float

    @property
    def volume(self):
        """The box's area (2d) or volume (3d), length^dimension."""
        return float(self.atoms) * self.spacing ** self.dimension

    @property
    def square(self):
        """Whether the box is square (cubic), so that the flux components along its axes are
        the same quantity."""
        return self.Lx == self.Ly

    def deck_variables(self):
        """The lk_* values inputs/fluid.in reads besides ok/resume/restart/start."""
        return {"nsteps": self.nsteps, "equilsteps": self.equilsteps,
                "blocksteps": self.blocksteps, "recordsteps": self.recordsteps,
                "restartsteps": self.restartsteps, "Lx": self.Lx, "Ly": self.Ly,
                "Lz": self.Lz, "spacing": repr(self.spacing), "skin": repr(self.skin)}


@dataclass(frozen=True)
class FluidParams(DeckParameters):
    """The parameters of inputs/fluid.in (lj units: m = k = 1, pair scale 1).

    The fields are the deck's parameters in its order, with the types the code reads them
    as; their defaults and meanings are the deck's index lines (defaults(), help()); out's
    default is None, the deck names the folder after the parameters.  Lx = Ly = 0 is the
    square L x L (sides()); skin = auto: a list lasts ~SKIN_LIFE_STEPS steps for the
    fastest atom, thermal plus the flow's largest speed shear_rate L / 2 (neighbour_skin).
    """

    DECK: ClassVar[Path] = REPO_ROOT / "inputs" / "fluid.in"
    # runs made before skin = auto ran at the fixed skin SKIN, runs made before average
    # recorded every sample, runs made before modes recorded no Fourier modes, runs made
    # before dimension and n were the 2d fluid at density 1
    ADDED_PARAMETERS: ClassVar[dict[str, object]] = {"skin": repr(SKIN), "average": 1,
                                                     "Lx": 0, "Ly": 0, "modes": 0,
                                                     "dimension": 2, "n": 1.0}

    # parameters that may change when a run is resumed: they do not alter the trajectory
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ("run",)

    T: float
    dimension: int
    n: float
    L: int
    Lx: int
    Ly: int
    h: float
    dt: float
    shear_rate: float
    shear_dynamics: str
    tdamp: float
    equil: float
    run: float
    seed: int
    sample: int
    average: int
    modes: int
    block: float
    restart_every: float
    skin: str
    out: Optional[str]

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        require(self.T > 0, f"T (temperature) must be > 0, got {self.T}")
        require(self.dimension in (2, 3), f"dimension must be 2 or 3, got {self.dimension}")
        require(self.n > 0, f"n (number density) must be > 0, got {self.n}")
        require(self.L >= 1, f"L (box side in lattice spacings) must be >= 1, got {self.L}")
        require(self.h > 0, f"h (kernel range) must be > 0, got {self.h}")
        require(self.dt > 0, f"dt must be > 0, got {self.dt}")
        require(self.shear_rate >= 0, f"shear_rate must be >= 0 (0 = equilibrium), got "
                                      f"{self.shear_rate}")
        require(self.shear_dynamics in SHEAR_DYNAMICS,
                f"shear_dynamics must be newton ({SHEAR_DYNAMICS['newton']}) or sllod "
                f"({SHEAR_DYNAMICS['sllod']}), got '{self.shear_dynamics}'")
        require(self.tdamp > 0, f"tdamp (thermostat damping time) must be > 0, got {self.tdamp}")
        require(self.shear_dynamics != "sllod" or self.tdamp >= 10 * self.dt,
                f"tdamp = {self.tdamp} is {self.tdamp / self.dt:.2g} timesteps: fix nvt/sllod "
                "needs at least 10 (LAMMPS recommends about 100)")
        require(self.equil >= 0, f"equil must be >= 0, got {self.equil}")
        require(self.run > 0, f"run must be > 0, got {self.run}")
        require(1 <= self.seed < 2**31, f"seed must be an integer in [1, 2^31), got {self.seed}")
        require(self.sample >= 1, f"sample must be >= 1 step, got {self.sample}")
        require(self.average >= 1, f"average must be >= 1 sample, got {self.average}")
        require(self.modes >= 0, f"modes (nmax of the recorded Fourier modes; 0 = none) must be "
                                 f">= 0, got {self.modes}")
        require(self.modes == 0 or self.dimension == 2,
                f"modes = {self.modes} needs dimension = 2: lucy_kappa.sound analyses the "
                "modes of a 2d box")
        require(self.modes == 0 or self.shear_rate == 0,
                f"modes = {self.modes} needs shear_rate = 0: compute fourier/modes takes the "
                "wave vectors of an orthogonal box, and the sheared box is triclinic")
        require(bool(self.out) and not any(c.isspace() for c in self.out),
                f"out (output folder) must be one word, got '{self.out}'")
        if self.skin != "auto":
            require(_convert("skin", self.skin, float) > 0,
                    f"skin must be 'auto' or > 0, got {self.skin}")
        require(self.dimension == 2 or self.Lx == self.Ly == 0,
                f"Lx = {self.Lx} and Ly = {self.Ly}: a 3d box is the cube L x L x L (give L)")
        require((self.Lx == 0) == (self.Ly == 0),
                f"Lx = {self.Lx} and Ly = {self.Ly}: give both sides of a rectangular box, or "
                "neither (the square box of side L)")
        require(self.Lx >= 0 and self.Ly >= 0,
                f"Lx and Ly must be > 0 (or both 0 for the square L x L), got {self.Lx}, "
                f"{self.Ly}")
        require(self.shear_rate == 0 or self.Lx == self.Ly,
                f"a sheared box is square (L): Lx = {self.Lx}, Ly = {self.Ly} need "
                "shear_rate = 0")
        # a pair must see at most one periodic image of a partner: each side (the x faces
        # under the largest tilt) at least twice the neighbour range
        reach = 2.0 * (self.h + self.neighbour_skin()) * (
            MAX_TILT_STRETCH if self.shear_rate > 0 else 1.0)
        Lx, Ly = self.sides()
        side = "L" if not self.Lx else ("Lx" if Lx <= Ly else "Ly")
        shortest = min(Lx, Ly) * self.spacing()
        require(shortest >= reach,
                f"box side {side} = {min(Lx, Ly)}"
                f"{'' if self.n == 1 else f' lattice spacings ({shortest:.4g} at n = {self.n:g})'}"
                f" is below {reach:.3g} = 2 (h + skin)"
                f"{' x sqrt(1.25) for the tilted box' if self.shear_rate > 0 else ''}: a particle "
                "would interact with several images of one partner")
        atoms = math.prod(self.sites())
        memory = atoms * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR * neighbours_per_atom(
            self.h, self.neighbour_skin(), self.n, self.dimension))
        require(memory <= MAX_MEMORY_BYTES,
                f"{atoms} atoms with h = {self.h} at n = {self.n:g} in {self.dimension}d would "
                f"need about {memory / 2**30:.3g} GiB; the limit is "
                f"{MAX_MEMORY_BYTES / 2**30:g} GiB")
        records = self.sample * self.average
        require_step_intervals(self, records, f"sample x average ({self.sample} x "
                                              f"{self.average} = {records} steps)")
        require_thermal_step(self)

    def warnings(self):
        """Settings that run but make the transport coefficients doubtful, as messages."""
        return run_warnings(self)

    def mode_vectors(self):
        """The number of wave vectors of compute fourier/modes at nmax = modes in 2d: integer
        (nx, ny) with 0 < nx^2 + ny^2 <= modes^2, one of each +-pair (0 if modes = 0)."""
        n = self.modes
        return sum(1 for nx in range(-n, n + 1) for ny in range(-n, n + 1)
                   if 0 < nx * nx + ny * ny <= n * n) // 2

    def sides(self):
        """(Lx, Ly) of the box in lattice spacings: the given sides, or L, L."""
        return (self.Lx, self.Ly) if self.Lx else (self.L, self.L)

    def sites(self):
        """(Lx, Ly, Lz) of the box in lattice spacings: sides(), and L along z in 3d (1 in
        2d); their product is the number of atoms."""
        return (*self.sides(), self.L if self.dimension == 3 else 1)

    def spacing(self):
        """The lattice spacing n^(-1/dimension), length units."""
        return self.n ** (-1.0 / self.dimension)

    def neighbour_skin(self):
        """The skin (params.neighbour_skin), for skin = auto from the fastest thermal atom
        plus the largest flow speed of a sheared box."""
        return neighbour_skin(self, FAST_SPEED * math.sqrt(self.T)
                              + self.shear_rate * self.sides()[1] * self.spacing() / 2.0)

    @cached_property
    def derived(self):
        """The FluidDerived of these parameters."""
        blocksteps = int(round(self.block / self.dt))
        Lx, Ly, Lz = self.sites()
        return FluidDerived(
            blocksteps=blocksteps, recordsteps=self.sample * self.average,
            equilsteps=self.equilibration_blocks() * blocksteps,
            nsteps=self.total_blocks() * blocksteps,
            restartsteps=max(1, int(round(self.restart_every / self.block))) * blocksteps,
            dimension=self.dimension, Lx=Lx, Ly=Ly, Lz=Lz, spacing=self.spacing(),
            atoms=Lx * Ly * Lz,
            skin=self.neighbour_skin())
