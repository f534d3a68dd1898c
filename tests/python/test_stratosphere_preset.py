"""The stratosphere preset's initial estimate (docs/model.md section 14, amended):
``thetahat_7(0) = m x_g = 0``, the trimmed airship's; the former value (the paper's) stays
reachable explicitly."""

import dataclasses

import numpy as np
import pytest

import stratotrack as st


@pytest.mark.parametrize("controller", ["ii", "ce", "pid"])
def test_preset_starts_from_the_trimmed_estimate(controller):
    s = st.stratosphere_scenario(controller)
    assert s.theta_hat0 == st.STRATOSPHERE_THETA_HAT0
    assert s.theta_hat0[6] == 0.0 and s.plant.theta()[6] == 0.0  # m x_g of the trimmed plant
    assert s.theta_hat0[:6] + s.theta_hat0[7:] == st.PAPER_THETA_HAT0[:6] + st.PAPER_THETA_HAT0[7:]
    old = dataclasses.replace(s, theta_hat0=st.PAPER_THETA_HAT0)
    assert old.theta_hat0[6] == 3e5


def _ideal(controller, theta_hat0=None):
    s = st.stratosphere_scenario(controller, wind=False, actuators=False)
    if theta_hat0 is not None:
        s = dataclasses.replace(s, theta_hat0=theta_hat0)
    return st.Simulator(s).run(t_final_s=300.0, dt_s=0.02, record_every=50)


def test_ideal_ii_no_longer_fights_a_phantom_couple():
    """With the paper's thetahat_7(0) = 3e5 kg m the ideal I&I run settles with a 0.5 rad pitch
    offset (the CG couple it believes in, 2.9e6 N m); from the trimmed estimate it tracks."""
    new = _ideal("ii")
    assert np.max(np.abs(new.x[:, 1])) < 0.01
    assert np.linalg.norm(new.z1[-1, 3:]) < 0.5
    old = _ideal("ii", st.PAPER_THETA_HAT0)
    assert abs(old.x[-1, 1]) > 0.4


def test_ideal_pid_runs_from_the_trimmed_estimate():
    """The PID's computed torque uses thetahat(0): from the paper's it pitches into the Euler
    guard; from the trimmed estimate it stays level."""
    new = _ideal("pid")
    assert np.max(np.abs(new.x[:, 1])) < 0.05
    with pytest.raises(st.SingularityError):
        _ideal("pid", st.PAPER_THETA_HAT0)
