"""studies/green_kubo/tail.py's pieces without LAMMPS: the exponential body's share of the
window averages, the Birge-scaled constant fits, the prediction against lucy_kappa.theory."""

import math

import numpy as np
import pytest
from scipy import integrate

from conftest import load_study_script

tail = load_study_script("studies/green_kubo/tail.py")


def test_exponential_remainder_is_the_window_average_of_t_C():
    kappa, tau, t1, t2 = 2.0, 20.0, 100.0, 2500.0
    C = lambda t: kappa / tau * math.exp(-t / tau)  # noqa: E731
    plain, log = tail.exponential_remainder(kappa, tau, t1, t2)
    assert plain == pytest.approx(integrate.quad(lambda t: t * C(t), t1, t2)[0] / (t2 - t1),
                                  rel=1e-8)
    assert log == pytest.approx(integrate.quad(C, t1, t2)[0] / math.log(t2 / t1), rel=1e-8)


def test_birge_scaled_widens_only_a_bad_fit():
    assert tail.birge_scaled({"value": 1.0, "error": 0.1, "chi2": 12.0, "dof": 3}) == \
        pytest.approx((1.0, 0.2))
    assert tail.birge_scaled({"value": 1.0, "error": 0.1, "chi2": 1.0, "dof": 3}) == \
        pytest.approx((1.0, 0.1))


def test_prediction_follows_the_formulas():
    """c_p = 2, kappa = 2, eta = 1 at T = 0.5, n = 1: D_T = 1, nu = 1, A = 1 / (16 pi);
    L = 144: box time 144^2 / 2; l = 9 / (2 pi): k_y l = 1."""
    fit = {"chi2": 1.0, "dof": 3}
    entry = {"fits": {"kappa": {"constant": dict(fit, value=2.0, error=0.2)},
                      "eta": {"constant": dict(fit, value=1.0, error=0.0)}},
             "heat_mean_free_path": 9.0 / (2.0 * np.pi)}
    p = tail.predict(0.5, entry, (2.0, 0.0), [144])
    assert p.D_T.value == pytest.approx(1.0) and p.nu.value == pytest.approx(1.0)
    assert p.A.value == pytest.approx(1.0 / (16.0 * np.pi))
    assert p.A_prime.value == pytest.approx(2.0 * p.A.value)
    # only kappa has an error: dA/dkappa = -T c_p / (8 pi (D_T + nu)^2 n c_p)
    assert p.A.error == pytest.approx(0.5 / (8.0 * np.pi * 4.0) * 0.2, rel=1e-5)
    assert p.box_times["144"].value == pytest.approx(144.0 ** 2 / 2.0)
    assert p.channel_time_nu.value == pytest.approx(81.0 / (4.0 * np.pi ** 2))
    assert p.k_y_l == pytest.approx(1.0)
