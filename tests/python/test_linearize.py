"""st.model.jacobian, st.linearize and st.linearize_closed_loop (docs/model.md section 17).

Oracles: central finite differences of st.model.plant_rhs (the hot loop's plant; the
complex-step oracle is the Rust test rust/linearize/tests.rs), the nonlinear simulator's
small-perturbation response (for to_python_control), and the plant Jacobian itself for the
closed loop of an open-loop scenario.
"""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack import model as sm

control = pytest.importorskip("control")
pytest.importorskip("scipy")

STRATO = st.AirshipParams(x_g_m=0.0)
WIND = st.Wind(mean_m_s=(1.0, 3.0, -0.2), shear_per_m=(1e-3, 2e-3, 0.0), turbulence=st.Dryden(v_ref_m_s=8.0))
#: typical sizes of the 12 states and 6 inputs (finite-difference steps)
SCALE = np.array([1, 1, 1, 1e4, 1e4, 1e4, 0.05, 0.05, 0.05, 10, 10, 10, 1e3, 1e3, 1e3, 1e3, 0.3, 0.3])


def random_points(rng, n):
    x = np.column_stack([0.5 * rng.uniform(-1, 1, n), 0.6 * rng.uniform(-1, 1, n), 3 * rng.uniform(-1, 1, n),
                         1e3 * rng.uniform(-1, 1, (n, 2)), -2e4 + 1e3 * rng.uniform(-1, 1, n)])
    y = np.column_stack([0.05 * rng.uniform(-1, 1, (n, 3)), 11 + 8 * rng.uniform(-1, 1, n), 2 * rng.uniform(-1, 1, (n, 2))])
    u = np.column_stack([5e3 * rng.uniform(-1, 1, (n, 4)), 0.3 * rng.uniform(-1, 1, (n, 2))])
    return x, y, u


def f_of(p, z, wind, t, munk):
    x, y = sm.plant_rhs(p, z[:, :6], z[:, 6:12], z[:, 12:], wind=wind, t=t, munk=munk)
    return np.concatenate([x, y], axis=1)


@pytest.mark.parametrize("wind", [None, WIND], ids=["still", "wind"])
@pytest.mark.parametrize("p,munk", [(st.AirshipParams(), False), (st.AirshipParams(), True), (STRATO, False)],
                         ids=["paper", "munk", "strato"])
def test_jacobian_equals_central_differences(p, munk, wind):
    """A and B equal central differences of plant_rhs to 1e-6 relative per column and row
    block (xdot, ydot; the max norm of the block's column), at 30 random points; f equals
    plant_rhs to 1e-14."""
    rng = np.random.default_rng(4)
    x, y, u = random_points(rng, 30)
    t = 17.0
    jac = sm.jacobian(p, x, y, u, wind=wind, t=t, munk=munk)
    f = f_of(p, np.concatenate([x, y, u], axis=1), wind, t, munk)
    for blk in (slice(0, 6), slice(6, 12)):
        assert np.max(np.abs(jac.f[:, blk] - f[:, blk])) <= 1e-14 * np.max(np.abs(f[:, blk]))
    full = np.concatenate([jac.A, jac.B], axis=2)
    z0 = np.concatenate([x, y, u], axis=1)
    for j in range(18):
        h = 1e-5 * SCALE[j]
        zp, zm = z0.copy(), z0.copy()
        zp[:, j] += h
        zm[:, j] -= h
        fd = (f_of(p, zp, wind, t, munk) - f_of(p, zm, wind, t, munk)) / (zp[:, j] - zm[:, j])[:, None]
        for i in range(30):
            for blk in (slice(0, 6), slice(6, 12)):
                want, got = fd[i, blk], full[i, blk, j]
                scale = np.max(np.abs(want))
                err = np.max(np.abs(got - want))
                # + 1e-15: an identically zero column (e.g. ydot on z_d without vertical shear) is
                # round-off on both sides (1e-18 here, in rad/s^2 or m/s^2 per unit of the state)
                assert err <= 1e-6 * scale + 1e-15, (j, i, blk, got, want)


def test_jacobian_batches_equal_single_calls_and_shapes():
    rng = np.random.default_rng(5)
    x, y, u = random_points(rng, 4)
    jb = sm.jacobian(STRATO, x, y, u[0], wind=WIND, t=3.0)
    assert jb.f.shape == (4, 12) and jb.A.shape == (4, 12, 12) and jb.B.shape == (4, 12, 6)
    for i in range(4):
        ji = sm.jacobian(STRATO, x[i], y[i], u[0], wind=WIND, t=3.0)
        assert ji.A.shape == (12, 12)
        assert np.array_equal(ji.A, jb.A[i]) and np.array_equal(ji.B, jb.B[i]) and np.array_equal(ji.f, jb.f[i])
    with pytest.raises(st.ConfigurationError) as e:
        sm.jacobian(STRATO, x[:2], y[:3], u[0])
    assert e.value.param == "y"
    with pytest.raises(st.ConfigurationError) as e:
        sm.jacobian(STRATO, np.zeros(5), y[0], u[0])
    assert e.value.param == "x"


def test_jacobian_structure_is_the_model():
    """Known entries: B's ydot rows are M^-1 B(Q) (docs/model.md section 3.6), the xdot rows
    do not depend on u, and the horizontal position does not enter anything."""
    x = np.array([0.02, 0.05, 0.4, 10.0, -5.0, -2e4])
    y = np.array([0.001, -0.002, 0.003, 8.0, 0.3, 0.2])
    u = np.array([2e3, 3e3, 100.0, -50.0, 0.05, 0.1])
    j = sm.jacobian(STRATO, x, y, u)
    q = sm.aero(STRATO, y).Q
    want = np.linalg.solve(sm.mass_matrix(STRATO), sm.input_matrix(STRATO, q))
    assert np.max(np.abs(j.B[6:] - want)) <= 1e-14 * np.max(np.abs(want))
    assert np.all(j.B[:6] == 0.0)
    assert np.all(j.A[:, 3:5] == 0.0)


def test_linearize_names_units_outputs_and_eigenvalues():
    tr = st.trim(STRATO, st.LevelFlight(8.0))
    lm = st.linearize(STRATO, at=tr)
    assert lm.A.shape == (12, 12) and lm.B.shape == (12, 6) and np.array_equal(lm.C, np.eye(12))
    assert lm.D.shape == (12, 6) and not lm.D.any()
    assert lm.state_names[:3] == ("phi", "theta", "psi") and lm.state_units[9] == "m/s"
    assert lm.input_units == ("N", "N", "N", "N", "rad", "rad")
    # f0 at a trim: only the position moves
    assert np.max(np.abs(lm.f0[[0, 1, 2, 5, 6, 7, 8, 9, 10, 11]])) <= 1e-10
    assert lm.f0[3] == pytest.approx(8.0, rel=1e-12)
    ev = lm.eigenvalues()
    assert np.allclose(np.sort_complex(ev), np.sort_complex(np.linalg.eigvals(lm.A)))
    sel = st.linearize(STRATO, at=tr, outputs=["psi", "u"])
    assert sel.output_names == ("psi", "u") and sel.output_units == ("rad", "m/s")
    assert np.array_equal(sel.C @ np.arange(12.0), [2.0, 9.0])
    # a state and an input instead of a trim
    other = st.linearize(STRATO, at=tr.state, u=tr.u)
    assert np.array_equal(other.A, lm.A) and np.array_equal(other.B, lm.B)
    with pytest.raises(st.ConfigurationError) as e:
        st.linearize(STRATO, at=np.zeros(11))
    assert e.value.param == "at"
    with pytest.raises(st.ConfigurationError) as e:
        st.linearize(STRATO, at=tr, outputs=["speed"])
    assert e.value.param == "outputs"
    with pytest.raises(st.ConfigurationError):
        st.linearize("airship", at=tr)


def test_linearize_scenario_uses_its_wind_and_munk():
    scn = st.stratosphere_scenario("pid")
    tr = st.trim(scn, st.LevelFlight(8.0))
    lm = st.linearize(scn, at=tr)
    assert lm.wind is not None and lm.wind.turbulence is None
    still = st.linearize(scn, at=tr, wind=False)
    assert still.wind is None and not np.array_equal(still.A, lm.A)


def test_to_python_control_round_trip():
    """control.forced_response of the linear model matches the nonlinear run's response to a
    small input step to first order: the error of the linear prediction shrinks 4x when the
    step halves (second order), and is below 1 % of the response at the smaller step."""
    tr = st.trim(STRATO, st.LevelFlight(8.0))
    lm = st.linearize(STRATO, at=tr)
    sys = lm.to_python_control()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.state_labels) == list(st.plant.STATE_NAMES)
    assert list(sys.input_labels) == list(st.plant.INPUT_NAMES) and list(sys.output_labels) == list(st.plant.STATE_NAMES)
    t_final, dt, every = 40.0, 0.01, 100
    t = np.arange(0.0, t_final + 1e-9, dt * every)
    base = st.Simulator(tr.open_loop()).run(t_final_s=t_final, dt_s=dt, record_every=every)
    direction = np.array([200.0, -150.0, 50.0, 80.0, 0.02, -0.03])
    errors, sizes = [], []
    for eps in (0.1, 0.05):
        du = eps * direction
        pert = dataclasses.replace(tr.open_loop(), controller=st.OpenLoop(u_trim=tuple(tr.u + du)))
        res = st.Simulator(pert).run(t_final_s=t_final, dt_s=dt, record_every=every)
        d_nl = np.concatenate([res.x - base.x, res.y - base.y], axis=1)
        lin = control.forced_response(sys, T=t, U=np.repeat(du[:, None], t.size, axis=1), X0=np.zeros(12))
        d_lin = np.asarray(lin.outputs).T
        sizes.append(np.max(np.abs(d_nl), axis=0))
        errors.append(np.max(np.abs(d_lin - d_nl), axis=0))
    active = sizes[1] > 1e-6 * np.max(sizes[1])
    ratio = errors[0][active] / errors[1][active]
    assert np.all(ratio > 3.0) and np.all(ratio < 5.0), ratio
    assert np.all(errors[1][active] <= 1e-2 * sizes[1][active]), errors[1] / sizes[1]


def test_closed_loop_of_the_open_loop_is_the_plant():
    """The closed loop of an open-loop scenario (ideal actuators, still air) is the plant: its
    central-difference A equals the exact plant A to 1e-6 relative."""
    tr = st.trim(STRATO, st.LevelTurn(8.0, 3000.0))
    cl = st.linearize_closed_loop(tr.open_loop())
    lm = st.linearize(STRATO, at=tr)
    assert cl.A.shape == (12, 12)
    assert np.max(np.abs(cl.A - lm.A)) <= 1e-6 * np.max(np.abs(lm.A))
    assert np.max(np.abs(cl.f0 - lm.f0)) <= 1e-12 * np.max(np.abs(lm.f0))
    assert cl.eigenvalues().shape == (12,)


def test_closed_loop_adaptive_keeps_the_fixed_zeros():
    """The adaptive loop's structurally zero Yf entries are not perturbed (their rows and
    columns are zero); the step rule is the documented one; halving the step changes A little."""
    scn = st.stratosphere_scenario("ii", wind=False, actuators=False)
    cl = st.linearize_closed_loop(scn)
    n = st.Simulator(scn).n_states
    assert cl.A.shape == (n, n)
    fixed = cl.steps == 0.0
    assert fixed.sum() == 12 and not cl.A[:, fixed].any() and not cl.A[fixed].any()
    assert np.allclose(cl.steps[~fixed], 6e-6 * np.maximum(np.abs(cl.state[~fixed]), 1.0))
    half = st.linearize_closed_loop(scn, rel_step=3e-6)
    assert np.max(np.abs(half.A - cl.A)) <= 1e-4 * np.max(np.abs(cl.A))
    ev = cl.eigenvalues()
    assert np.all(np.diff(ev.real) >= 0)
    with pytest.raises(st.ConfigurationError) as e:
        st.linearize_closed_loop(scn, t_s=5.0)
    assert e.value.param == "state"
    assert math.isfinite(float(np.max(np.abs(ev))))


def test_results_are_frozen():
    tr = st.trim(STRATO, st.LevelFlight(8.0))
    lm = st.linearize(STRATO, at=tr)
    for arr in (tr.x, tr.u, lm.A, lm.B):
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        lm.A = np.zeros((12, 12))  # type: ignore[misc]
