"""st.trim: steady flight within the actuator limits (docs/model.md section 17.2).

Checks: the residual of the 13 trim equations (<= 1e-10), the trim equations recomputed
here from st.model.plant_rhs, the trimmed state held open loop for 100 s (straight and
turning flight, within 1e-6), infeasible trims reported (naming the actuator, what it needs
and the limit), the wind and bad arguments.
"""

import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack import model as sm

pytest.importorskip("scipy")

STRATO = st.AirshipParams(x_g_m=0.0)


def check_equations(tr, psidot=0.0, climb=0.0):
    """The trim equations from plant_rhs (independent of the solver's residual)."""
    xdot, ydot = sm.plant_rhs(tr.params, tr.x, tr.y, tr.u, wind=tr.wind, munk=tr.munk)
    assert np.max(np.abs(ydot)) <= 1e-10
    assert np.max(np.abs(xdot[:3] - [0.0, 0.0, psidot])) <= 1e-10
    assert abs(xdot[5] + climb) <= 1e-10
    assert abs(np.linalg.norm(tr.y[3:]) - tr.flight.airspeed_m_s) <= 1e-10
    assert abs(tr.y[4]) <= 1e-12
    assert tr.residual <= 1e-10


def test_level_flight():
    tr = st.trim(STRATO, st.LevelFlight(8.0))
    check_equations(tr)
    assert abs(tr.x[0]) <= 1e-10 and abs(tr.y[5]) <= 1e-12  # wings level, alpha = 0
    f1, f2, mu1, mu2, d_r, d_e = tr.actuators
    assert f1 == pytest.approx(f2, rel=1e-9) and abs(d_r) <= 1e-9 and mu1 == pytest.approx(mu2, abs=1e-12)
    # the thrust balances the drag Q C_x1 (alpha = beta = 0), along cos(xi) per propeller
    q = 0.5 * STRATO.rho_kg_m3 * 64.0
    assert (f1 + f2) * math.cos(mu1) * math.cos(STRATO.xi_rad) == pytest.approx(q * STRATO.c_x[0], rel=1e-9)
    assert tr.nfev < 50
    assert all(math.isinf(m) for m in tr.margins.values())


def test_turn_and_climb():
    turn = st.trim(STRATO, st.LevelTurn(8.0, -3000.0), heading_rad=0.5)
    check_equations(turn, psidot=8.0 / -3000.0)
    assert turn.x[2] == 0.5
    # the hull is symmetric about its x-z plane: a right turn is the mirror image of a left one
    right = st.trim(STRATO, st.LevelTurn(8.0, 3000.0), heading_rad=0.5)
    check_equations(right, psidot=8.0 / 3000.0)
    mirror = np.array([-1, 1, 1, 1, 1, 1])
    assert np.allclose(right.x[:2], turn.x[:2] * mirror[:2], rtol=1e-9, atol=1e-14)
    assert np.allclose(right.y, turn.y * np.array([-1, 1, -1, 1, -1, 1]), rtol=1e-9, atol=1e-14)
    a_l, a_r = turn.actuators, right.actuators
    assert np.allclose([a_r[0], a_r[1], a_r[4]], [a_l[1], a_l[0], -a_l[4]], rtol=1e-9, atol=1e-12)
    assert abs(turn.x[0]) > 1e-4 and abs(a_l[0] - a_l[1]) > 1.0  # it does bank, with differential thrust
    climb = st.trim(STRATO, st.Climb(8.0, 1.0), alpha_rad=0.05)
    check_equations(climb, climb=1.0)
    assert math.atan2(climb.y[5], climb.y[3]) == pytest.approx(0.05, abs=1e-12)


def test_mean_wind_trim_is_air_relative():
    w = st.Wind(mean_m_s=(0.0, 3.0, 0.0), shear_per_m=(0.0, 2e-3, 0.0), h_ref_m=19900.0)
    tr = st.trim(STRATO, st.LevelFlight(8.0), wind=w)
    assert tr.wind is not None and tr.wind.mean_m_s == pytest.approx((0.0, 3.2, 0.0))
    check_equations(tr)
    xdot, _ = sm.plant_rhs(tr.params, tr.x, tr.y, tr.u, wind=tr.wind)
    assert xdot[4] == pytest.approx(3.2, abs=1e-9) and xdot[3] == pytest.approx(8.0, abs=1e-9)


def hold(tr, t_final=100.0, dt=0.02):
    res = st.Simulator(tr.open_loop()).run(t_final_s=t_final, dt_s=dt, record_every=50)
    return res


def test_trim_held_open_loop_straight():
    """OpenLoop(u_trim) from the trim: attitude, velocity and altitude stay within 1e-6 of the
    trim for 100 s and the position moves at the trim's ground velocity."""
    tr = st.trim(STRATO, st.LevelFlight(8.0))
    res = hold(tr)
    assert np.max(np.abs(res.x[:, :3] - tr.x[:3])) <= 1e-6
    assert np.max(np.abs(res.y - tr.y)) <= 1e-6
    xdot, _ = sm.plant_rhs(tr.params, tr.x, tr.y, tr.u)
    assert np.max(np.abs(res.x[:, 3:] - (tr.x[3:] + np.outer(res.t, xdot[3:])))) <= 1e-6


def test_trim_held_open_loop_turning():
    """A level turn of 3 km radius held open loop: bank, pitch, body velocity, altitude and the
    heading rate stay within 1e-6 of the trim for 100 s, and the path stays on the circle."""
    tr = st.trim(STRATO, st.LevelTurn(8.0, 3000.0))
    res = hold(tr)
    psidot = 8.0 / 3000.0
    assert np.max(np.abs(res.x[:, :2] - tr.x[:2])) <= 1e-6
    assert np.max(np.abs(res.x[:, 2] - (tr.x[2] + psidot * res.t))) <= 1e-6
    assert np.max(np.abs(res.y - tr.y)) <= 1e-6
    assert np.max(np.abs(res.x[:, 5] - tr.x[5])) <= 1e-6
    # the centre of the circle: ground speed V_g at heading of the ground track, radius V_g / psidot
    xdot, _ = sm.plant_rhs(tr.params, tr.x, tr.y, tr.u)
    vg = xdot[3:5]
    radius = np.linalg.norm(vg) / psidot
    centre = tr.x[3:5] + radius * np.array([-vg[1], vg[0]]) / np.linalg.norm(vg)
    dist = np.linalg.norm(res.x[:, 3:5] - centre, axis=1)
    assert np.max(np.abs(dist - radius)) <= 1e-6 * radius


def test_infeasible_trim_names_the_actuator():
    """30 m/s needs about 13 kN per propeller: the stratosphere's 10 kN limit refuses it, and
    says so; the paper's CG offset (x_g = 5 m) needs more elevator than 20 deg."""
    scn = st.stratosphere_scenario("pid")
    with pytest.raises(st.TrimError) as e:
        st.trim(scn, st.LevelFlight(30.0))
    msg = str(e.value)
    assert "propeller 1 (F_1)" in msg and "limit actuators.thrust_max_n = 10 kN" in msg, msg
    assert e.value.param == "flight" and isinstance(e.value, st.ConfigurationError)
    names = [v[0] for v in e.value.violations]
    assert "F_1" in names and "F_2" in names
    needed = dict((v[0], v[1]) for v in e.value.violations)["F_1"]
    assert needed > 1e4 and e.value.trim is not None and e.value.trim.residual <= 1e-10
    assert e.value.trim.margins["F_1"] < 0.0
    # without the limits the same flight trims
    assert st.trim(scn, st.LevelFlight(30.0), actuators=False).actuators[0] == pytest.approx(needed)
    with pytest.raises(st.TrimError) as e2:
        st.trim(st.AirshipParams(), st.LevelFlight(8.0), actuators=scn.actuators)
    assert any(v[0] == "delta_E" for v in e2.value.violations), str(e2.value)
    assert "elevator_max_rad" in str(e2.value)


def test_margins_of_a_feasible_trim():
    scn = st.stratosphere_scenario("pid")
    tr = st.trim(scn, st.LevelFlight(8.0))
    a = scn.actuators
    assert tr.margins["F_1"] == pytest.approx(a.thrust_max_n - tr.actuators[0])
    assert tr.margins["delta_E"] == pytest.approx(a.elevator_max_rad - abs(tr.actuators[5]))
    assert math.isinf(tr.margins["mu_1"])  # the whole circle
    assert all(m > 0 for m in tr.margins.values())
    init = tr.to_initial_state()
    assert init.upsilon_m_s == pytest.approx(tuple(tr.y[3:]))


@pytest.mark.parametrize("bad,param", [
    (lambda: st.LevelFlight(0.0), "LevelFlight.airspeed_m_s"),
    (lambda: st.LevelTurn(8.0, 0.0), "LevelTurn.radius_m"),
    (lambda: st.Climb(8.0, 9.0), "Climb.climb_rate_m_s"),
    (lambda: st.trim(STRATO, "level"), "flight"),
    (lambda: st.trim(STRATO, st.LevelFlight(8.0), alpha_rad=2.0), "alpha_rad"),
    (lambda: st.trim(STRATO, st.LevelFlight(8.0), wind=3.0), "wind"),
])
def test_bad_arguments(bad, param):
    with pytest.raises(st.ConfigurationError) as e:
        bad()
    assert e.value.param == param


def test_stratosphere_turn_held_with_its_actuators_and_mean_wind():
    """The stratosphere scenario's turn (its 3 m/s mean wind with the shear at its altitude,
    its lagged, rate-limited actuators) held open loop for 100 s: within 1e-6 of the trim."""
    scn = st.stratosphere_scenario("pid")
    tr = st.trim(scn, st.LevelTurn(8.0, 3000.0))
    assert tr.wind is not None and all(m > 0 for m in tr.margins.values())
    res = st.Simulator(tr.open_loop(scn)).run(t_final_s=100.0, dt_s=0.02, record_every=50)
    psidot = 8.0 / 3000.0
    assert np.max(np.abs(res.x[:, :2] - tr.x[:2])) <= 1e-6
    assert np.max(np.abs(res.x[:, 2] - (tr.x[2] + psidot * res.t))) <= 1e-6
    assert np.max(np.abs(res.x[:, 5] - tr.x[5])) <= 1e-6
    assert np.max(np.abs(res.airspeed_m_s - 8.0)) <= 1e-6
    assert np.max(np.abs(res.actuators - tr.actuators)) <= 1e-6 * np.max(np.abs(tr.actuators))
