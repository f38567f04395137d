"""The hydrodynamic formulas of lucy_kappa.theory and stats.propagate against hand-computed
values; no LAMMPS."""

import numpy as np
import pytest

from lucy_kappa import stats, theory


def test_c_p_of_the_ideal_gas_and_of_the_mean_field_fluid():
    """2d ideal gas, P = n T: c_p = c_v + 1 = 2.  Mean field, P = n T + n^2 / 2 at n = 1,
    T = 0.5: (dP/dT)_n = 1, (dP/dn)_T = 1.5, so c_p = 1 + 0.5 / 1.5 = 4/3."""
    n, T = 0.8, 0.3
    assert theory.heat_capacity_at_constant_pressure(1.0, T, n, n, T) == pytest.approx(2.0)
    dP_dn = theory.mean_field_dP_dn(1.0, 0.5)
    assert dP_dn == pytest.approx(1.5)
    assert theory.heat_capacity_at_constant_pressure(1.0, 0.5, 1.0, 1.0, dP_dn) == \
        pytest.approx(4.0 / 3.0)


def test_mean_field_dP_dn_is_the_derivative_of_the_mean_field_pressure():
    n, T, h = np.array([0.9, 1.0, 1.1]), 0.07, 1e-6
    pressure = lambda n: n * T + n * n / 2.0  # noqa: E731
    numeric = (pressure(n + h) - pressure(n - h)) / (2.0 * h)
    assert theory.mean_field_dP_dn(n, T) == pytest.approx(numeric, rel=1e-8)


def test_diffusivities():
    assert theory.thermal_diffusivity(3.0, 0.5, 1.5) == pytest.approx(4.0)
    assert theory.kinematic_viscosity(0.6, 1.0) == pytest.approx(0.6)
    assert theory.kinematic_viscosity(1.2, 2.0, m=3.0) == pytest.approx(0.2)


def test_tail_amplitude_and_the_box_coefficient():
    """T = 0.5, c_p = 2, D_T = nu = 1: A = 0.5 * 2 / (8 pi * 2) = 1 / (16 pi), A' = 2 A;
    k_B^2 / m scales A."""
    assert theory.tail_amplitude(0.5, 2.0, 1.0, 1.0) == pytest.approx(1.0 / (16.0 * np.pi))
    assert theory.periodic_box_log_coefficient(0.5, 2.0, 1.0, 1.0) == \
        pytest.approx(1.0 / (8.0 * np.pi))
    assert theory.tail_amplitude(0.5, 2.0, 1.0, 1.0, m=2.0, k_B=3.0) == \
        pytest.approx(9.0 / (32.0 * np.pi))


def test_crossover_scales():
    """t_x = W^2 / (4 pi^2 X) is 1 for W = 2 pi, X = 1; L^2 / X of L = 144, X = 44; k_y l of
    W = 9 and l = 2.403 is 1.68 (theory.md: about 1.7 at T = 0.07)."""
    assert theory.channel_crossover_time(2.0 * np.pi, 1.0) == pytest.approx(1.0)
    assert theory.channel_crossover_time(9.0, 0.5) == pytest.approx(81.0 / (2.0 * np.pi ** 2))
    assert theory.box_time(144.0, 44.0) == pytest.approx(20736.0 / 44.0)
    assert theory.transverse_wavenumber_times_path(9.0, 2.403) == pytest.approx(1.6776, abs=1e-4)


def test_the_formulas_take_arrays():
    T = np.array([0.07, 0.54])
    A = theory.tail_amplitude(T, np.array([1.2, 1.4]), np.array([1.5, 31.0]),
                              np.array([0.56, 13.0]))
    assert A.shape == (2,)
    assert A[1] == pytest.approx(0.54 * 1.4 / (8.0 * np.pi * 44.0))


def test_propagate_a_product_and_an_input_without_error():
    value, error = stats.propagate(lambda x, y, z: x * y + z, [2.0, 3.0, 1.0], [0.1, 0.2, 0.0])
    assert value == pytest.approx(7.0)
    assert error == pytest.approx(np.hypot(3.0 * 0.1, 2.0 * 0.2), rel=1e-6)


def test_sound_speed_and_damping():
    # ideal 2d gas, n = 1, T = 0.5: c^2 = (c_p / c_v) T = 2 x 0.5; Gamma with eta_L = 1, D_T = 1
    assert theory.adiabatic_sound_speed(0.5, 2.0, 1.0) == pytest.approx(1.0)
    assert theory.sound_damping(0.6, 0.4, 1.0, 2.0, 1.0, 1.0) == pytest.approx(1.0)


def test_the_box_sum_of_the_sound_tail_grows_by_twice_its_amplitude_per_e_fold():
    c, Gamma = 1.05, 0.33
    A = theory.sound_tail_amplitude(c, Gamma)
    assert A == pytest.approx(c**2 / (16 * np.pi * Gamma))
    slope = (theory.periodic_box_sound_sum(288, c, Gamma)
             - theory.periodic_box_sound_sum(144, c, Gamma)) / np.log(2)
    assert slope == pytest.approx(2 * A, rel=0.01)
    # a square box counts k_x^2 / k^2 = 1/2 on average: its sum is the rectangle's of Ly = Lx
    assert theory.periodic_box_sound_sum(36, c, Gamma) == \
        theory.periodic_box_sound_sum(36, c, Gamma, Ly=36)
    # the running integral reaches the whole sum at long lags, and none of it at lag 0
    assert theory.periodic_box_sound_sum(24, c, Gamma, t=0.0) == 0.0
    assert theory.periodic_box_sound_sum(24, c, Gamma, t=1e6) == pytest.approx(
        theory.periodic_box_sound_sum(24, c, Gamma))
    # a long narrow box: its k_y = 0 modes alone grow like Lx / Ly (c^2 Lx / (24 Gamma Ly))
    long, longer = (theory.periodic_box_sound_sum(Lx, c, Gamma, Ly=9) for Lx in (864, 1728))
    assert longer - long == pytest.approx(c**2 * 864 / (24 * Gamma * 9), rel=0.05)
    with pytest.raises(ValueError, match="the 2d form"):
        theory.sound_tail_amplitude(c, Gamma, d=3)


# ---- the exact state and the clumping line

@pytest.mark.parametrize("dimension, second_moment", [(2, 5.0 / 28.0), (3, 0.25)])
def test_kernel_transform_has_unit_integral_and_the_kernels_second_moment(dimension,
                                                                           second_moment):
    """W(q) = 1 - q^2 <r^2> / (2 d) + ... with <r^2> / h^2 = 5/28 (2d), 1/4 (3d) from the
    polynomial (1 + 3x)(1 - x)^3 = 1 - 6x^2 + 8x^3 - 3x^4 by hand."""
    q = 1e-2
    assert theory.kernel_fourier(0.0, dimension) == pytest.approx(1.0, abs=1e-12)
    assert (1.0 - theory.kernel_fourier(q, dimension)) / q**2 == pytest.approx(
        second_moment / (2 * dimension), rel=1e-4)


@pytest.mark.parametrize("dimension", [2, 3])
def test_clumping_line_is_the_deepest_negative_transform(dimension):
    line = theory.clumping_line(dimension)
    q = np.linspace(0.5, 60.0, 3000)
    assert line.noise == pytest.approx(-theory.kernel_fourier(q, dimension).min(), rel=1e-3)
    assert theory.kernel_fourier(line.wavenumber, dimension) == pytest.approx(-line.noise)
    # below the line the random-phase structure factor 1 / (1 + W / noise) has a pole
    assert 1.0 + theory.kernel_fourier(line.wavenumber, dimension) / (0.99 * line.noise) < 0


def test_lucy_state_is_the_pair_n_h_d_and_t_h_d():
    state = theory.lucy_state(2, n=1.0, h=3.0, T=0.07)
    assert (state.density, state.temperature) == pytest.approx((9.0, 0.63))
    assert state.neighbours == pytest.approx(9.0 * np.pi)
    assert state.noise == pytest.approx(0.07)
    # h / 2 with n and T times 4: the same state
    same = theory.lucy_state(2, n=4.0, h=1.5, T=0.28)
    assert (same.density, same.temperature) == pytest.approx((state.density, state.temperature))
