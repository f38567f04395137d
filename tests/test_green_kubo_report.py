"""studies/green_kubo/report.py: the per-temperature summary of the Green-Kubo boxes; no LAMMPS."""

import pytest

from conftest import load_study_script


@pytest.fixture(scope="module")
def report():
    return load_study_script("studies/green_kubo/report.py")


def row(T, L, kappa, finished="yes"):
    return {"T": T, "L": L, "kappa": kappa, "kappa_err": 0.1 * kappa, "eta": 1.0,
            "eta_err": 0.05, "heat_flux_correlation_time": 10.0 + L / 10, "T_mean": T,
            "finished": finished, "stacie_version": "1.3.0", "production_time": 1000.0,
            "core_seconds": 60.0, "kappa_corrtime_exp": 12.0, "eta_plateau_rule": 0.9,
            "eta_plateau_rule_err": 0.05, "kappa_plateau_rule": 0.9 * kappa,
            "kappa_plateau_rule_err": 0.1 * kappa}


def test_fits_and_mean_free_path_come_from_finished_runs_only(report):
    rows = [row(0.54, 24, 40.0), row(0.54, 72, 47.0), row(0.54, 144, 20.0, finished="no")]
    entry = report.summary(rows)["temperatures"]["0.54"]
    assert entry["fits"]["kappa"]["constant"]["dof"] == 1
    assert entry["mean_free_path_from_L"] == 72
    assert entry["heat_mean_free_path"] == pytest.approx(report.mean_free_path(rows[1]))
    assert set(entry["kappa_by_L"]) == {"24", "72", "144"}, "unfinished runs are still listed"


def test_a_temperature_with_no_finished_run_is_reported_without_fits(report, tmp_path):
    rows = [row(0.07, 24, 1.9), row(0.54, 144, 20.0, finished="no")]
    data = report.summary(rows)
    hot = data["temperatures"]["0.54"]
    assert hot["fits"] == {} and hot["heat_mean_free_path"] is None
    report.write_markdown(rows, data, tmp_path / "green_kubo.md")
    assert "T = 0.54: no finished run yet" in (tmp_path / "green_kubo.md").read_text()


def test_kappa_of_T_is_a_power_law_with_its_error_at_any_interior_temperature(report):
    # kappa = 40 (T / 0.54)^2 exactly, 5 % errors: the fit returns it, and the error at
    # T follows from the covariance (smallest near the middle of the measured temperatures)
    # set temperatures 1 % above the measured ones: the fit is in the measured T_mean
    rows = [dict(row(1.01 * T, 24, 40.0 * (T / 0.54) ** 2), T_mean=T,
                 kappa_err=2.0 * (T / 0.54) ** 2) for T in (0.44, 0.49, 0.54, 0.59)]
    fit = report.summary(rows)["kappa_of_T"]["T0.54_L24"]
    assert fit["alpha"] == pytest.approx(2.0) and fit["chi2"] == pytest.approx(0.0, abs=1e-9)
    value, error = report.kappa_at_temperature(fit, 0.48)
    assert value == pytest.approx(40.0 * (0.48 / 0.54) ** 2)
    assert 0 < error < 0.05 * value
    assert report.kappa_at_temperature(fit, 0.80)[1] > report.kappa_at_temperature(fit, 0.51)[1]


def test_a_channel_is_listed_apart_from_the_square_boxes(report, tmp_path):
    channel = dict(row(0.07, 44, 2.5), Lx=216.0, Ly=9.0, kappa_xx=2.5, kappa_xx_err=0.2,
                   kappa_yy=1.0, kappa_yy_err=0.3)
    rows = [row(0.07, 24, 1.9), row(0.07, 44, 1.8), channel]
    data = report.summary(rows)
    assert data["temperatures"]["0.07"]["kappa_by_L"]["44"]["kappa"] == 1.8
    assert data["channels"] == [dict(T=0.07, Lx=216, Ly=9, atoms=1944, production_time=1000.0,
                                     finished="yes", kappa_xx=2.5, kappa_xx_err=0.2,
                                     kappa_yy=1.0, kappa_yy_err=0.3, eta=1.0, eta_err=0.05)]
    report.write_markdown(rows, data, tmp_path / "green_kubo.md")
    assert "| 0.07 | 216 x 9 | 1944 |" in (tmp_path / "green_kubo.md").read_text()
