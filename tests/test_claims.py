"""The claims ledger (docs/claims.md) and its verdict rule; no LAMMPS."""

import numpy as np
import pytest

from conftest import REPO_ROOT, load_study_script
from lucy_kappa.claims import (Claim, Interval, Measurement, Status, around,
                               at_least, between, rounded, verdict)


def load_ledger():
    return load_study_script("studies/claims/ledger.py")


def claim(asserted, value=None, error=0.0):
    measured = None if value is None else Measurement(value, error, "test")
    return Claim("t", "words", "p", asserted, measured, why_untestable="no data")


def test_ledger_is_up_to_date():
    """Regenerating docs/claims.md from the committed results changes nothing."""
    ledger = load_ledger()
    assert (REPO_ROOT / "docs/claims.md").read_text() == ledger.render(ledger.load_results()), \
        "docs/claims.md is stale: run .venv/bin/python studies/claims/ledger.py"


def test_ledger_covers_the_issue():
    """At least the 20 statements of issue 14 plus Table I's 14 rows, each with a verdict."""
    ledger = load_ledger()
    claims = ledger.build_claims(ledger.load_results())
    assert len(claims) >= 34
    assert sum(c.topic.startswith("Table I") for c in claims) == 14
    assert all(verdict(c).reason for c in claims)


@pytest.mark.parametrize("value, error, status", [
    (1.00, 0.01, Status.HOLDS),            # inside the interval
    (1.15, 0.03, Status.HOLDS),            # outside, but within 2 sigma of it
    (1.25, 0.05, Status.DOES_NOT_HOLD),    # 3 sigma above the upper end
    (0.70, 0.05, Status.DOES_NOT_HOLD),    # 4 sigma below the lower end
    (1.50, 0.60, Status.NOT_TESTABLE),     # consistent only because it is 40 % uncertain
    (5.00, 1.50, Status.DOES_NOT_HOLD),    # 30 % uncertain, but far away
])
def test_verdict_two_sigma_rule(value, error, status):
    assert verdict(claim(around(1.0), value, error)).status is status


def test_uncertain_but_inside_a_bound_holds():
    """A 40 % error does not matter when the whole 2-sigma interval satisfies the bound."""
    assert verdict(claim(at_least(1.0, "bound"), 10.0, 4.0)).status is Status.HOLDS
    assert verdict(claim(at_least(1.0, "bound"), 10.0, 6.0)).status is Status.NOT_TESTABLE


def test_no_measurement_is_not_testable_with_reason():
    v = verdict(claim(between(0.0, 1.0, "range")))
    assert v.status is Status.NOT_TESTABLE and v.reason == "no data"


def test_exact_computation_against_rounded_number():
    assert verdict(claim(rounded("0.177"), 5 / (9 * np.pi))).status is Status.HOLDS
    assert verdict(claim(rounded("0.176"), 5 / (9 * np.pi))).status is Status.DOES_NOT_HOLD


@pytest.mark.parametrize("text, low, high", [("0.177", 0.1765, 0.1775), ("6", 5.5, 6.5),
                                             ("23", 22.5, 23.5), ("0.25", 0.245, 0.255)])
def test_rounded_interval(text, low, high):
    interval = rounded(text)
    assert (interval.low, interval.high) == pytest.approx((low, high))


def test_exact_relation_needs_overlap():
    exact = Interval(4.0, 4.0, "exact")
    assert verdict(claim(exact, 3.9, 0.1)).status is Status.HOLDS
    assert verdict(claim(exact, 3.5, 0.2)).status is Status.DOES_NOT_HOLD
