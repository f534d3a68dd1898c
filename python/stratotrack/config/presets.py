"""The preset scenarios: the paper's helix (:func:`paper_scenario`, docs/model.md section 8) and
the "stratosphere" scenario (:func:`stratosphere_scenario`, docs/model.md section 14).

The stratosphere scenario is a task a real airship could fly:

Table 1 with ``x_g = 0`` (trimmed: with 5 m the centre-of-gravity couple alone needs 2.7e6 N m
of pitch moment at level attitude), a level circle of 3 km radius at 20 km altitude flown at
8 m/s, actuators with limits, lags and rates (10 kN per propeller, lag 2 s, 2 kN/s; vectoring
over the whole circle at 0.5 rad/s; rudder and elevator +-20 deg, lag 0.5 s, 10 deg/s), a 3 m/s
wind from the west with 2 m/s per km of shear and Dryden turbulence (sigma 0.9 m/s, L = 533 m),
the hull along the air-relative path (attitude mode ``"air"``), starting 100 m outside the path,
heading 20 deg away from the centre, at 6 m/s airspeed. The initial estimate is the paper's
``thetahat(0)`` except ``thetahat_7(0) = m x_g = 0``, the trimmed airship's
(:data:`STRATOSPHERE_THETA_HAT0`).

The same scenario is ``Scenario::stratosphere`` in the Rust core (benchmarks, tests).
"""

from __future__ import annotations

import math
from typing import Dict

from .checks import flag, invalid, warn_renamed
from .controllers import AdaptiveGains, CEGains, ControllerGains, PidGains
from .realism import Actuators, Dryden, Wind
from .scenario import PAPER_THETA_HAT0, AirshipParams, InitialState, Scenario
from .trajectories import Helix

__all__ = ["paper_scenario", "PAPER_II_GAINS", "stratosphere_scenario", "STRATOSPHERE_GAINS", "STRATOSPHERE_THETA_HAT0"]


#: The paper's gain sets of the I&I controller (docs/model.md section 8).
PAPER_II_GAINS: Dict[str, AdaptiveGains] = {
    "A": AdaptiveGains(3.0, 3.0, 10.0, 100.0),  # Figs. 2-7
    "B": AdaptiveGains(1.0, 1.0, 3.0, 10.0),  # Figs. 8-9
}


def paper_scenario(controller: str = "ii", pid_mode: str = "acceleration", gains: str = "A") -> Scenario:
    """The paper's helix scenario (docs/model.md section 8) with the controller of kind
    ``controller``:

    * ``"ii"``: the I&I adaptive controller with the paper's gain set ``gains``, ``"A"``
      (k_p = 3, k_d = 3, k_z = 10, delta = 100; Figs. 2-7) or ``"B"`` (k_p = 1, k_d = 1, k_z = 3,
      delta = 10; Figs. 8-9); the scenario is named ``"ii-A"`` / ``"ii-B"``;
    * ``"pid"`` (Figs. 10-11) with ``pid_mode`` one of ``"actuator"``, ``"force"``,
      ``"acceleration"`` (default); named ``"pid-<mode>"``;
    * ``"ce"``: the certainty-equivalence baseline of docs/model.md section 13 with the tuned
      :class:`CEGains`; named ``"ce"``.

    ``paper_scenario("ii", gains="B")``; ``paper_scenario("pid", "force")``. The former spellings
    ``paper_scenario("A")`` / ``("B")`` (the I&I controller with that gain set) still work for one
    release, with a DeprecationWarning.
    """
    key = str(controller)
    if key.upper() in PAPER_II_GAINS:
        warn_renamed(f"paper_scenario({controller!r})", f"paper_scenario(\"ii\", gains={key.upper()!r})")
        key, gains = "ii", key.upper()
    presets = {
        "ii": lambda: (PAPER_II_GAINS.get(gains) if isinstance(gains, str) else None, f"ii-{gains}"),
        "pid": lambda: (PidGains(mode=pid_mode), f"pid-{pid_mode}"),
        "ce": lambda: (CEGains(), "ce"),
    }
    preset = presets.get(key.lower())
    if preset is None:
        raise invalid("controller", controller, 'must be "ii", "pid" or "ce"')
    ctrl, name = preset()
    if ctrl is None:
        raise invalid("gains", gains, f"must be one of {sorted(PAPER_II_GAINS)} (the paper's gain sets)")
    return Scenario(controller=ctrl, name=name)


RADIUS_M = 3000.0
SPEED_M_S = 8.0
ALTITUDE_M = 20000.0

#: The stratosphere scenario's initial estimate ``thetahat(0)`` (docs/model.md section 14): the
#: paper's :data:`PAPER_THETA_HAT0` except ``thetahat_7(0) = m x_g = 0``, the trimmed airship's
#: (with the paper's 3e5 kg m the controllers fight a CG couple of 2.9e6 N m that is not there,
#: and no adaptive law removes it on a level circle). The Monte-Carlo spread supplies the
#: uncertainty. The former preset's value: ``dataclasses.replace(scn, theta_hat0=PAPER_THETA_HAT0)``.
STRATOSPHERE_THETA_HAT0 = PAPER_THETA_HAT0[:6] + (0.0,) + PAPER_THETA_HAT0[7:]

#: Gains per controller for this scenario (``"ii"``: the I&I adaptive controller; ``"ce"``:
#: certainty equivalence; ``"pid"``: PID in acceleration mode), chosen by the batch sweep of
#: ``benches/stratosphere_tuning.py`` (docs/realism.md, "Gains for the stratosphere scenario"):
#: the smallest mean RMS position error over 600-1800 s across a 20-run Monte-Carlo (plant and
#: turbulence seed) among the five best grid points of the nominal run, none diverging. The
#: paper's gains (and the CE gains tuned on the paper scenario) saturate and drift off the path
#: here. PID: per block ``K_p = wn^2``, ``K_d = 2 zeta wn``, ``K_i = 0.1 wn^3`` with
#: ``zeta = 1``, ``wn = 0.03`` rad/s (attitude) and ``0.05`` rad/s (position).
STRATOSPHERE_GAINS: Dict[str, ControllerGains] = {
    "ii": AdaptiveGains(k_p=0.02, k_d=0.8, k_z=1.0, delta=10.0),
    "ce": CEGains(lambda_per_s=0.2, k_s_per_s=0.05, gamma_per_j=1e-14, damping="inertial"),
    "pid": PidGains(k_p=(9e-4,) * 3 + (2.5e-3,) * 3, k_i=(2.7e-6,) * 3 + (1.25e-5,) * 3,
                    k_d=(0.06,) * 3 + (0.1,) * 3, mode="acceleration"),
}


def stratosphere_scenario(controller: str = "ii", seed: int = 0, wind: bool = True, actuators: bool = True) -> Scenario:
    """The "stratosphere" scenario with the controller ``"ii"``, ``"ce"`` or ``"pid"`` (gains from
    :data:`STRATOSPHERE_GAINS`) and the turbulence seed ``seed``. ``wind=False`` / ``actuators=False``
    give still air / ideal actuators on the same path (for comparisons). The initial estimate is
    :data:`STRATOSPHERE_THETA_HAT0` (``thetahat_7(0) = 0``); the former preset started from the
    paper's: ``dataclasses.replace(stratosphere_scenario(), theta_hat0=st.PAPER_THETA_HAT0)``."""
    if controller not in STRATOSPHERE_GAINS:
        raise invalid("controller", controller, f"must be one of {tuple(STRATOSPHERE_GAINS)}")
    wind, actuators = flag("wind", wind), flag("actuators", actuators)
    plant = AirshipParams(x_g_m=0.0)
    mean = (0.0, 3.0, 0.0)
    surface = dict(lag_s=0.5, rate=math.radians(10.0))
    act = Actuators(
        thrust_max_n=1.0e4, thrust_lag_s=2.0, thrust_rate_n_s=2.0e3,
        vectoring_lag_s=2.0, vectoring_rate_rad_s=0.5,
        rudder_max_rad=math.radians(20.0), rudder_lag_s=surface["lag_s"], rudder_rate_rad_s=surface["rate"],
        elevator_max_rad=math.radians(20.0), elevator_lag_s=surface["lag_s"], elevator_rate_rad_s=surface["rate"],
    )
    w = Wind(mean_m_s=mean, shear_per_m=(0.0, 2.0e-3, 0.0), h_ref_m=ALTITUDE_M,
             turbulence=Dryden(sigma_m_s=0.9, length_m=533.0, v_ref_m_s=SPEED_M_S, seed=seed))
    center = (0.0, 0.0, -ALTITUDE_M)
    # The circle starts east of the centre heading north: 100 m further east, yawed 20 deg
    # towards the east (away from the centre).
    return Scenario(
        plant=plant,
        trajectory=Helix(radius_m=RADIUS_M, rate_rad_s=SPEED_M_S / RADIUS_M, climb_m_s=0.0, center_m=center),
        attitude_mode="air",
        controller=STRATOSPHERE_GAINS[controller],
        initial=InitialState(gamma_rad=(0.0, 0.0, math.radians(20.0)), zeta_m=(0.0, RADIUS_M + 100.0, -ALTITUDE_M),
                             upsilon_m_s=(6.0, 0.0, 0.0)),
        theta_hat0=STRATOSPHERE_THETA_HAT0,
        actuators=act if actuators else None,
        wind=w if wind else None,
        name=f"stratosphere-{controller}",
    )
