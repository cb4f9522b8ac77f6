"""CFDL-MFAC: PPD estimation, the reset rule (Eq. 34) and the sign of the law (Eq. 35)."""

import numpy as np
import pytest

from controllers import PPDEstimator
from controllers.mfac import MFACFields, MFACLaw


@pytest.mark.parametrize("g", [0.3, 2.5])
def test_ppd_estimate_converges_to_the_plant_gain(g: float) -> None:
    """y(k+1) = y(k) + g du(k) under a persistently exciting random input."""
    rng = np.random.default_rng(7)
    estimator = PPDEstimator(eta=0.5, mu=0.1, eps=1e-5, phi1=1.0)
    for _ in range(200):
        du = rng.uniform(0.1, 1.0) * rng.choice([-1.0, 1.0])
        estimator.update(g * du, du)
    assert estimator.phi == pytest.approx(g, rel=1e-6)


def _estimator_at(phi: float) -> PPDEstimator:
    estimator = PPDEstimator(eta=1.0, mu=1e-9, eps=1e-5, phi1=1.0)
    estimator.phi = phi
    return estimator


def test_ordinary_step_is_not_reset() -> None:
    # eta = 1, mu ~ 0: one step lands on dy / du
    assert _estimator_at(1.0).update(0.4, 1.0) == pytest.approx(0.4)


def test_reset_when_phi_becomes_small() -> None:
    estimator = _estimator_at(1.0)
    assert estimator.update(1e-7, 1.0) == 1.0  # would be 1e-7 <= eps


def test_reset_when_the_input_change_is_small() -> None:
    estimator = _estimator_at(0.4)
    assert estimator.update(0.0, 1e-6) == 1.0  # |du| <= eps: back to phi(1), not 0.4


def test_reset_when_the_sign_flips() -> None:
    estimator = _estimator_at(0.4)
    assert estimator.update(-0.5, 1.0) == 1.0  # would be -0.5, sign(phi) != sign(phi(1))


def test_law_moves_the_input_towards_the_reference_with_the_plus_sign() -> None:
    law = MFACLaw(MFACFields(rho=0.5, lambda_=1.0, phi1=1.0))
    # u(k) = u(k-1) + rho phi / (lambda + phi^2) (y* - y) = 0.1 + 0.5 * 1 / 2 * 0.4
    assert law.update(y=0.0, y_ref_next=0.4, u_previous=0.1, rho=0.5) == pytest.approx(0.2)


def test_law_uses_applied_input_changes_for_the_estimate() -> None:
    law = MFACLaw(MFACFields(eta=1.0, mu=1e-9, phi1=1.0))
    law.update(y=0.0, y_ref_next=0.0, u_previous=0.0, rho=0.5)
    law.update(y=0.6, y_ref_next=0.6, u_previous=0.2, rho=0.5)  # dy = 0.6 after du = 0.2
    assert law.estimator.phi == pytest.approx(3.0)


def test_mfac_closed_loop_tracks_a_first_order_data_model() -> None:
    """The whole law on y(k+1) = y(k) + g du(k): y reaches y* without a model of g."""
    law = MFACLaw(MFACFields(eta=0.5, mu=1.0, rho=0.6, lambda_=0.1, phi1=1.0))
    g, y, u = 0.4, 0.0, 0.0
    for _ in range(100):
        u_new = law.update(y, 1.0, u, 0.6)
        y += g * (u_new - u)
        u = u_new
    assert y == pytest.approx(1.0, abs=1e-6)


def test_reset_when_the_input_did_not_move_but_the_output_did() -> None:
    # du = 0 leaves the update at 0.4; Eq. 34 still resets (|du| <= eps), whatever dy is
    assert _estimator_at(0.4).update(0.3, 0.0) == 1.0
