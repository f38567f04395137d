"""Parameters of inputs/equilibrium.in: the periodic Lucy fluid in the canonical ensemble.

An L x L square lattice of spacing n^(-1/2) (L^2 particles at number density n, box side
L n^(-1/2)) under fix langevin (damping time tdamp) with fix nve, for the equation of state,
the energy and the heat capacity (lucy_kappa.equilibrium).  The deck records the kinetic and
potential energy and the virial pressure every `sample` steps (series.<start>.dat) and the
energies once per block (energy.<start>.dat); the analysis discards the samples before equil.
"""

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import ClassVar, Optional

from .params import (BYTES_PER_ATOM, BYTES_PER_NEIGHBOUR, MAX_MEMORY_BYTES, DeckParameters,
                     MetaRecord, neighbours_per_atom, require, require_step_intervals,
                     require_thermal_step, run_warnings)
from .plugin import REPO_ROOT

# time units of the Langevin damping the equilibration should cover at least, in tdamp
MIN_EQUIL_TDAMP = 10.0


@dataclass(frozen=True)
class EquilibriumDerived(MetaRecord):
    """Values that follow from EquilibriumParams (EquilibriumParams.derived).

    blocksteps: steps per energy record (and restart alignment); recordsteps: steps per
    record of the series (sample); equilsteps, nsteps: equilibration and total steps, whole
    blocks; restartsteps: steps between restart files; atoms: L^2; side: the box side
    L n^(-1/2) (length units); area: L^2 / n; skin: neighbour skin (length units).
    """

    blocksteps: int
    recordsteps: int
    equilsteps: int
    nsteps: int
    restartsteps: int
    atoms: int
    side: float
    area: float
    skin: float

    def deck_variables(self):
        """The lk_* values inputs/equilibrium.in reads besides ok/resume/restart/start."""
        return {"nsteps": self.nsteps, "equilsteps": self.equilsteps,
                "blocksteps": self.blocksteps, "recordsteps": self.recordsteps,
                "restartsteps": self.restartsteps, "skin": repr(self.skin)}


@dataclass(frozen=True)
class EquilibriumParams(DeckParameters):
    """The parameters of inputs/equilibrium.in (reduced units: m = k = 1).

    The fields are the deck's parameters in its order; their defaults and meanings are the
    deck's index lines (defaults(), help()); out's default is None, the deck names the
    folder after the parameters.
    """

    DECK: ClassVar[Path] = REPO_ROOT / "inputs" / "equilibrium.in"
    RESUMABLE_CHANGES: ClassVar[tuple[str, ...]] = ("run",)

    T: float
    L: int
    n: float
    h: float
    dt: float
    tdamp: float
    equil: float
    run: float
    sample: int
    block: float
    seed: int
    restart_every: float
    skin: float
    out: Optional[str]

    def validate(self):
        """Raise ParameterError naming the first parameter that is out of range."""
        require(self.T > 0, f"T (temperature) must be > 0, got {self.T}")
        require(self.L >= 1, f"L (box side in lattice spacings) must be >= 1, got {self.L}")
        require(self.n > 0, f"n (number density) must be > 0, got {self.n}")
        require(self.h > 0, f"h (kernel range) must be > 0, got {self.h}")
        require(self.dt > 0, f"dt must be > 0, got {self.dt}")
        require(self.tdamp > 0, f"tdamp (Langevin damping time) must be > 0, got {self.tdamp}")
        require(self.tdamp >= self.dt, f"tdamp ({self.tdamp}) must be at least one timestep "
                                       f"(dt = {self.dt})")
        require(self.equil >= 0, f"equil must be >= 0, got {self.equil}")
        require(self.run > 0, f"run must be > 0, got {self.run}")
        require(self.sample >= 1, f"sample must be >= 1 step, got {self.sample}")
        require(1 <= self.seed < 2**31 - 2**30,
                f"seed must be an integer in [1, 2^30), got {self.seed} (the Langevin noise "
                "takes seed + 1 + the start step)")
        require(self.skin > 0, f"skin must be > 0, got {self.skin}")
        require(bool(self.out) and not any(c.isspace() for c in self.out),
                f"out (output folder) must be one word, got '{self.out}'")
        reach = 2.0 * (self.h + self.skin)
        side = self.side()
        require(side >= reach,
                f"box side L n^(-1/2) = {self.L} x {self.n:g}^(-1/2) = {side:.4g} must be at "
                f"least {reach:.3g} = 2 (h + skin), or a particle would interact with several "
                "images of one partner: choose a larger L")
        memory = self.L**2 * (BYTES_PER_ATOM + BYTES_PER_NEIGHBOUR * self.n
                              * neighbours_per_atom(self.h, self.skin))
        require(memory <= MAX_MEMORY_BYTES,
                f"a box of {self.L}^2 atoms at n = {self.n:g} with h = {self.h} would need "
                f"about {memory / 2**30:.3g} GiB; the limit is {MAX_MEMORY_BYTES / 2**30:g} GiB")
        require_step_intervals(self, self.sample)
        require_thermal_step(self)

    def warnings(self):
        """Settings that run but make the averages doubtful, as messages."""
        found = run_warnings(self, "the configurational averages may carry a timestep bias")
        if self.equil < MIN_EQUIL_TDAMP * self.tdamp:
            found.append(f"equil = {self.equil:g} is shorter than {MIN_EQUIL_TDAMP:g} Langevin "
                         f"damping times ({MIN_EQUIL_TDAMP * self.tdamp:g}): the production may "
                         "start before the fluid has forgotten its lattice")
        return found

    def side(self):
        """The box side L n^(-1/2), length units."""
        return self.L / math.sqrt(self.n)

    @cached_property
    def derived(self):
        """The EquilibriumDerived of these parameters."""
        blocksteps = int(round(self.block / self.dt))
        side = self.side()
        return EquilibriumDerived(
            blocksteps=blocksteps, recordsteps=self.sample,
            equilsteps=self.equilibration_blocks() * blocksteps,
            nsteps=self.total_blocks() * blocksteps,
            restartsteps=max(1, int(round(self.restart_every / self.block))) * blocksteps,
            atoms=self.L**2, side=side, area=self.L**2 / self.n, skin=self.skin)
