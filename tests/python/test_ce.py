"""The certainty-equivalence (Slotine-Li) baseline of docs/model.md section 13 from Python: parity with
the numpy yardstick, the gains dataclass and its errors, results (theta_est, sliding), batch
and Monte-Carlo runs."""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st


@pytest.mark.parametrize("gains", ["tuned", "diagonal"])
def test_parity_with_numpy_yardstick(gains):
    """The Rust CE loop (factored W, wrench shortcut) and the yardstick's (W column by column
    from dense H, Hdot, C1, C2; u solved, then N3 + B u) agree to round-off on a short run
    (observed ~1e-15 relative; the estimate's change from thetahat(0), up to 11 % of theta by
    0.3 s, is compared on its own scale: observed 1.2e-15)."""
    ny = pytest.importorskip("numpy_yardstick")
    ref = ny.simulate_ce(gains=gains, t_final_s=0.3, dt_s=1e-3, record_every=50)
    g = ny.CE_GAINS[gains]
    scn = dataclasses.replace(st.paper_scenario("ce"), controller=st.CEGains(**g))
    res = st.Simulator(scn).run(t_final_s=0.3, dt_s=1e-3, record_every=50)
    for name in ("x", "y", "z1", "z2", "u", "tau", "sliding"):
        a, b = getattr(res, name), ref["s" if name == "sliding" else name]
        scale = np.abs(b).max(axis=0) + 1e-300
        err = (np.abs(a - b) / scale).max()
        assert err < 1e-12, f"{name}: relative deviation {err:e}"
    th0 = np.asarray(st.PAPER_THETA_HAT0)
    da, db = res.theta_est - th0, ref["theta_est"] - th0
    assert np.abs(db[-1]).min() > 0  # every parameter has moved
    err = (np.abs(da - db) / np.abs(db).max(axis=0)).max()
    assert err < 1e-12, f"estimate change: relative deviation {err:e}"


def test_gains_dataclass_and_preset():
    g = st.CEGains()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.lambda_per_s = 2.0  # type: ignore[misc]
    assert g.to_config() == {"kind": "ce", "lambda_per_s": 1.5, "k_s_per_s": 2.0, "gamma_per_j": 1e-12,
                             "damping": "inertial"}
    scn = st.paper_scenario("ce")
    assert isinstance(scn.controller, st.CEGains) and scn.controller_kind == "ce" and scn.name == "ce"
    assert st.Simulator(scn).n_states == 20


@pytest.mark.parametrize("kw, param", [
    (dict(lambda_per_s=0.0), "controller.lambda_per_s"),
    (dict(lambda_per_s=-1.0), "controller.lambda_per_s"),
    (dict(k_s_per_s=0.0), "controller.k_s_per_s"),
    (dict(k_s_per_s=math.nan), "controller.k_s_per_s"),
    (dict(gamma_per_j=-1e-12), "controller.gamma_per_j"),
    (dict(gamma_per_j=math.nan), "controller.gamma_per_j"),
    (dict(lambda_per_s="fast"), "controller.lambda_per_s"),
    (dict(damping="critical"), "controller.damping"),
])
def test_bad_gains_name_the_gain(kw, param):
    with pytest.raises(st.ConfigurationError) as info:
        st.Scenario(controller=st.CEGains(**kw))
    assert info.value.param == param and param in str(info.value)


def test_theta_hat0_that_makes_k_singular_is_a_configuration_error():
    with pytest.raises(st.ConfigurationError) as info:
        st.Scenario(controller=st.CEGains(), theta_hat0=(5e7, 3e8, 3e8, -6e4, -6.5e4, 1.1e5, 3e5, 9e5))
    assert info.value.param == "theta_hat0[4]"
    # positive diagonal but indefinite M(theta_hat0): the inertial damping needs it definite
    indefinite = (5e7, 3e8, 3e8, -6e4, 6.5e4, 1.1e5, 1e7, 9e5)
    with pytest.raises(st.ConfigurationError, match="positive definite") as info:
        st.Scenario(controller=st.CEGains(), theta_hat0=indefinite)
    assert info.value.param == "theta_hat0"
    st.Scenario(controller=st.CEGains(damping="diagonal"), theta_hat0=indefinite)


def test_result_carries_estimate_and_sliding_variable():
    res = st.Simulator(st.paper_scenario("ce")).run(t_final_s=20.0, record_every=100)
    s = res.sliding
    assert s is not None and s.shape == (res.n, 6)
    np.testing.assert_array_equal(s, res.z2 + 1.5 * res.z1)
    # s starts at ~ lambda |z1(0)| and converges; thetahat moves from thetahat(0).
    assert np.linalg.norm(s[0, 3:]) > 900.0 and np.linalg.norm(s[-1]) < 1e-2
    np.testing.assert_array_equal(res.theta_est[0], st.PAPER_THETA_HAT0)
    assert np.all(res.theta_est[-1] != res.theta_est[0])
    assert st.Simulator(st.paper_scenario("ii")).run(t_final_s=0.1).sliding is None


def test_batch_and_monte_carlo():
    scns = st.monte_carlo(st.paper_scenario("ce"), n=4, seed=7)
    batch = st.run_batch(scns, t_final_s=5.0, record_every=100, threads=2)
    for scn, r in zip(scns, batch):
        single = st.Simulator(scn).run(t_final_s=5.0, record_every=100)
        assert r.success
        for name in ("x", "z1", "theta_est", "u", "tau"):
            assert getattr(r, name).tobytes() == getattr(single, name).tobytes(), name
    # different plants, same controller: different runs
    assert not np.array_equal(batch[0].x, batch[1].x)
