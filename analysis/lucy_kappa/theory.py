"""Theory for the Lucy fluid: kinetic-theory (Enskog) predictions (m = k = 1, density 1),
the kernel, and the hydrodynamic formulas of the theory notes (theory.md: heat capacities,
diffusivities, the 2d long-time tail and its crossover scales)."""

from dataclasses import dataclass

import numpy as np


def eta_kinetic(T, h):
    """Enskog shear viscosity (0.24 sqrt(T) / h) (1 + 4 (T h^2)^2)."""
    return 0.24 * np.sqrt(T) / h * (1.0 + 4.0 * (T * h * h) ** 2)


def kappa_enskog(T, h):
    """Enskog heat conductivity, about 4 eta: (sqrt(T) / h) (1 + 4 (T h^2)^2).

    0.23 at T = 0.07 and 23 at T = 0.54 for h = 3 (method.md).
    """
    return float(np.sqrt(T) / h * (1.0 + 4.0 * (T * h * h) ** 2))


# the kernels' normalisations C_d h^-d: 5 / pi (2d), 105 / (16 pi) (3d), as pair_lucy.cpp
KERNEL_NORM = {2: 5.0 / np.pi, 3: 105.0 / (16.0 * np.pi)}


def lucy_potential(r, h, dimension=2):
    """Lucy's kernel of unit integral in 2d or 3d, C_d h^-d (1 + 3 r/h) (1 - r/h)^3 for r < h
    (KERNEL_NORM); the pair potential of pair_style lucy at scale 1.

    Its maximum, at r = 0, is C_d h^-d: 5 / (9 pi) = 0.177 for h = 3 in 2d.
    """
    x = np.asarray(r, dtype=float) / h
    return np.where(x < 1.0, KERNEL_NORM[dimension] / h**dimension * (1.0 + 3.0 * x)
                    * (1.0 - x) ** 3, 0.0)


def kernel_fourier(q, dimension):
    """The Fourier transform of Lucy's kernel of unit integral at wave number q = k h
    (dimensionless; 1 at q = 0), by quadrature over r / h in [0, 1]."""
    from scipy import integrate, special

    def integrand(x, q):
        shell = 2.0 * np.pi * x if dimension == 2 else 4.0 * np.pi * x * x
        wave = special.j0(q * x) if dimension == 2 else np.sinc(q * x / np.pi)
        return shell * float(lucy_potential(x, 1.0, dimension)) * wave
    return np.vectorize(lambda q: integrate.quad(integrand, 0.0, 1.0, args=(q,),
                                                 limit=200)[0])(q)


@dataclass(frozen=True)
class ClumpingLine:
    """The mean-field stability limit of the uniform Lucy fluid (clumping_line): below noise
    T / (s n) the structure factor 1 / (1 + n s W(k) / T) of the random-phase approximation
    diverges at k h = wavenumber, where the kernel's transform W is most negative.  Bounded
    pair potentials whose transform has negative parts form cluster crystals there (Likos et
    al., Phys. Rev. E 63, 031206 (2001)); the SPH "pairing instability" in these variables."""

    dimension: int
    noise: float
    wavenumber: float


def clumping_line(dimension):
    """The ClumpingLine of Lucy's kernel in 2d or 3d: -min_q W(q) and its q = k h (the first
    negative lobe, which holds the minimum: the lobes shrink with q)."""
    from scipy import optimize
    q = np.linspace(1.0, 40.0, 800)
    lowest = q[np.argmin(kernel_fourier(q, dimension))]
    found = optimize.minimize_scalar(lambda x: float(kernel_fourier(x, dimension)),
                                     bounds=(lowest - 0.1, lowest + 0.1), method="bounded",
                                     options={"xatol": 1e-8})
    return ClumpingLine(dimension, float(-found.fun), float(found.x))


# ---------------------------------------------------------------- the fluid's exact state
# phi(r) = s W_d(r; h), W_d Lucy's kernel of unit integral in d dimensions, has one length h
# and one energy s / h^d: a Lucy fluid of mass m at number density n and temperature T is
# fixed by d, n h^d and T h^d / s, and its coefficients in the units below are functions of
# those alone.

def ball_volume(d):
    """The volume of the unit ball in d = 2 or 3 dimensions (pi, 4 pi / 3)."""
    return np.pi if d == 2 else 4.0 * np.pi / 3.0


@dataclass(frozen=True)
class LucyState:
    """The exact state of a Lucy fluid: dimension d, density n h^d, temperature T h^d / s.

    neighbours: particles within h of one, pi n h^2 (2d) or 4 pi n h^3 / 3 (3d); noise:
    T / (s n), the temperature over the mean-field energy scale of a particle."""

    dimension: int
    density: float
    temperature: float

    @property
    def neighbours(self):
        return float(ball_volume(self.dimension) * self.density)

    @property
    def noise(self):
        return self.temperature / self.density


@dataclass(frozen=True)
class LucyUnits:
    """The units in which a Lucy fluid's state and coefficients depend on LucyState alone:
    length h, energy s / h^d, time h sqrt(m h^d / s), mass m (k_B = 1)."""

    dimension: int
    length: float
    energy: float
    time: float
    mass: float

    def viscosity(self):
        """The unit of a shear or bulk viscosity (energy time / length^d)."""
        return self.energy * self.time / self.length ** self.dimension

    def conductivity(self):
        """The unit of a heat conductivity (k_B / (time length^(d-2)))."""
        return 1.0 / (self.time * self.length ** (self.dimension - 2))

    def diffusivity(self):
        """The unit of a diffusivity (length^2 / time)."""
        return self.length**2 / self.time


def lucy_state(dimension, n, h, T, s=1.0):
    """The LucyState of a fluid at number density n, kernel range h, temperature T (energy
    units) and pair energy scale s (pair_coeff's scale; the decks use 1)."""
    return LucyState(dimension, float(n * h**dimension), float(T * h**dimension / s))


def lucy_units(dimension, h, s=1.0, m=1.0):
    """The LucyUnits of kernel range h, pair energy scale s and particle mass m."""
    energy = s / h**dimension
    return LucyUnits(dimension, float(h), float(energy), float(h * np.sqrt(m / energy)),
                     float(m))


# ---------------------------------------------------------------- hydrodynamics (theory.md)
# Units: m = k_B = 1 unless given; n number density (particles per area), c_p and c_v per
# particle (units of k_B), kappa in k_B / time (2d: energy / (time temperature)), eta in
# mass / time, diffusivities in area / time, times in time units, lengths in length units.
# The functions take numbers or numpy arrays and return the same.

def mean_field_dP_dn(n, T):
    """(dP/dn)_T = T + n (pressure / density) of P = n T + n^2 / 2, the pressure of uncorrelated
    pairs of a kernel of unit integral (k_B = 1)."""
    return np.asarray(T, dtype=float) + np.asarray(n, dtype=float)


def heat_capacity_at_constant_pressure(c_v, T, n, dP_dT, dP_dn):
    """c_p = c_v + T (dP/dT)_n^2 / (n^2 (dP/dn)_T), per particle (units of k_B).

    dP_dT: (dP/dT)_n (pressure / temperature); dP_dn: (dP/dn)_T (pressure / density).
    """
    return (np.asarray(c_v, dtype=float)
            + np.asarray(T, dtype=float) * np.asarray(dP_dT, dtype=float) ** 2
            / (np.asarray(n, dtype=float) ** 2 * np.asarray(dP_dn, dtype=float)))


def thermal_diffusivity(kappa, n, c_p):
    """D_T = kappa / (n c_p) (area / time), c_p per particle in units of k_B."""
    return np.asarray(kappa, dtype=float) / (np.asarray(n, dtype=float)
                                             * np.asarray(c_p, dtype=float))


def kinematic_viscosity(eta, n, m=1.0):
    """nu = eta / (m n) (area / time)."""
    return np.asarray(eta, dtype=float) / (m * np.asarray(n, dtype=float))


def tail_amplitude(T, c_p, D_T, nu, m=1.0, k_B=1.0):
    """A of the 2d heat-current tail <J_x(0) J_x(t)> / (k_B T^2 V) -> A / t, per component:
    A = k_B^2 T c_p / (8 pi m (D_T + nu)) (units of kappa: k_B / time; Ernst, Hauge and
    van Leeuwen 1971).  c_p per particle in units of k_B."""
    return (k_B * k_B * np.asarray(T, dtype=float) * np.asarray(c_p, dtype=float)
            / (8.0 * np.pi * m * (np.asarray(D_T, dtype=float) + np.asarray(nu, dtype=float))))


def periodic_box_log_coefficient(T, c_p, D_T, nu, m=1.0, k_B=1.0):
    """A' = 2 A, the coefficient of ln L in kappa(L) = kappa_0 + A' ln L of a periodic L x L
    box (the box cuts the tail A / t near t = L^2 / (D_T + nu)); units of kappa."""
    return 2.0 * tail_amplitude(T, c_p, D_T, nu, m=m, k_B=k_B)


def channel_crossover_time(W, diffusivity):
    """t_x = W^2 / (4 pi^2 X) (time units): when the first transverse mode k_y = 2 pi / W of a
    channel of width W has decayed; X the mode's diffusivity (nu, or D_T + nu)."""
    return np.asarray(W, dtype=float) ** 2 / (4.0 * np.pi ** 2 * np.asarray(diffusivity,
                                                                           dtype=float))


def box_time(L, diffusivity):
    """L^2 / X (time units): where a periodic box of side L cuts the tail, X = D_T + nu."""
    return np.asarray(L, dtype=float) ** 2 / np.asarray(diffusivity, dtype=float)


def transverse_wavenumber_times_path(W, mean_free_path):
    """k_y l = 2 pi l / W of the first transverse mode of a channel of width W (dimensionless):
    the mode is hydrodynamic only where it is << 1."""
    return 2.0 * np.pi * np.asarray(mean_free_path, dtype=float) / np.asarray(W, dtype=float)


# ---------------------------------------------------------------- sound in the heat current

def adiabatic_sound_speed(dP_dn, c_p, c_v, m=1.0):
    """c = sqrt((c_p / c_v) (dP/dn)_T / m) (length / time): the adiabatic sound speed from
    the isothermal compressibility and the heat capacities per particle."""
    return np.sqrt(np.asarray(c_p, dtype=float) / np.asarray(c_v, dtype=float)
                   * np.asarray(dP_dn, dtype=float) / m)


def sound_damping(eta, zeta, D_T, c_p, c_v, n, m=1.0):
    """Hydrodynamic sound damping Gamma = [eta_L / (m n) + D_T (c_p / c_v - 1)] / 2 (area /
    time), eta_L = eta + zeta in 2d: a sound mode of wavenumber k decays as
    exp(-Gamma k^2 t).  Where omega tau is not small (a viscoelastic fluid) the measured
    Gamma(k) falls below it."""
    eta_L = np.asarray(eta, dtype=float) + np.asarray(zeta, dtype=float)
    return 0.5 * (eta_L / (m * np.asarray(n, dtype=float))
                  + np.asarray(D_T, dtype=float) * (np.asarray(c_p, dtype=float)
                                                    / np.asarray(c_v, dtype=float) - 1.0))


def sound_tail_amplitude(c, Gamma, d=2, k_B=1.0):
    """A_s of the sound-sound part of the heat-current tail, <J_x(0) J_x(t)> / (k_B T^2 V)
    -> A_s / t in 2d (units of kappa: k_B / time).

    The heat current's part quadratic in the sound modes is the acoustic (Umov) energy flux
    delta P u = m c^2 delta n u (local equilibrium: J_q = (n T delta s + delta P) u to second
    order, and a sound mode has delta s = 0; Landau and Lifshitz, Fluid Mechanics, section
    65).  Two sound waves of one k travelling apart give it a non-oscillating part whose
    correlation decays as exp(-2 Gamma k^2 t); with Gaussian amplitudes and equipartition,
    C(t) = k_B c^2 integral d^dk / (2 pi)^d (1/d) exp(-2 Gamma k^2 t)
         = (k_B c^2 / d) (8 pi Gamma t)^(-d/2),
    so A_s = k_B c^2 / (16 pi Gamma) in 2d.  Derived here from that vertex alone: the full
    mode-coupling result (Ernst, Hauge and van Leeuwen, J. Stat. Phys. 15, 7 (1976)) may
    carry thermodynamic factors this estimate lacks; it is an order of magnitude.
    """
    if d != 2:
        raise ValueError("sound_tail_amplitude: A / t is the 2d form; in d dimensions the "
                         "tail is (k_B c^2 / d) (8 pi Gamma t)^(-d/2)")
    return k_B * np.asarray(c, dtype=float) ** 2 / (16.0 * np.pi * np.asarray(Gamma, dtype=float))


def periodic_box_sound_sum(Lx, c, Gamma, Ly=None, t=np.inf, k_max=np.pi, k_B=1.0):
    """The sound-sound share of kappa_xx in a periodic Lx x Ly box (Ly None: square), its
    running integral to lag t: (k_B c^2 / (2 Gamma Lx Ly)) sum over k = 2 pi (n_x / Lx,
    n_y / Ly), 0 < |k| <= k_max, of (k_x / k)^2 (1 - exp(-2 Gamma k^2 t)) / k^2 (units of
    kappa).  The box's discrete modes cut the 2d tail (sound_tail_amplitude) where
    2 Gamma k_min^2 t ~ 1; in a box with Lx >> Ly the modes of k_y = 0 alone give a share
    that grows like Lx / Ly (one-dimensional sound).  Gamma may be a function of k (a
    callable), for the measured Gamma(k).  k_max: the largest k counted (default pi:
    wavelengths above two lattice spacings)."""
    Ly = Lx if Ly is None else Ly
    nx_max = int(np.floor(k_max * Lx / (2.0 * np.pi)))
    ny_max = int(np.floor(k_max * Ly / (2.0 * np.pi)))
    nx, ny = np.meshgrid(np.arange(-nx_max, nx_max + 1), np.arange(-ny_max, ny_max + 1))
    kx, ky = 2.0 * np.pi * nx / Lx, 2.0 * np.pi * ny / Ly
    k = np.hypot(kx, ky)
    keep = (k > 0) & (k <= k_max)
    k, kx = k[keep], kx[keep]
    rate = 2.0 * (Gamma(k) if callable(Gamma) else Gamma) * k**2
    grown = 1.0 - np.exp(-rate * t) if np.isfinite(t) else 1.0
    return float(k_B * c**2 / (Lx * Ly) * np.sum((kx / k) ** 2 * grown / rate))
