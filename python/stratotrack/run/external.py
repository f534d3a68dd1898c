"""A Python controller in the loop: ``Simulator(scn).run(..., controller=obj)``.

The loop steps the run (:meth:`Simulator.start`) from sample to sample of the scenario's
sample period ``Ts = scenario.sample_period_s``, in one call of the core
(``_core.Run.drive``, rust/python/drive.rs)::

    run = start(t0_s)                         the scenario's controller: External(output=obj.output)
    obj.reset(scenario, t0_s)
    for k = 0, 1, ...:  t_k = t0_s + k Ts < t_final_s
        m = run.measure()                     the Measurement at t_k (with the sensors, if any)
        c = obj.update(t_k, m)                the command, checked: shape (6,), finite
        run.advance(min(t_{k+1}, t_final_s), c)   integrated with c held (zero-order hold)
    c = obj.update(t_final_s, run.measure())  the command at t_final_s, for the last record only
    run.advance(t_final_s, c)
    return run.result()

so the core integrates between samples with the GIL released and takes it once per sample,
to call ``update``. The sample times are computed as ``t0_s + k * Ts`` (no accumulated sum).
The last call at ``t_final_s`` gives the final recorded sample its command (``u``,
``actuators_cmd``), as a built-in controller sampled at ``t_final_s`` has it; it integrates
nothing. RK4 only (``integrator=st.RK4(dt_s=...)`` sets the step).

The :class:`~stratotrack.Measurement` given to ``update`` is one object reused at every
sample (the core writes each sample into its array): it is valid until ``update`` returns;
keep ``m.copy()`` (or copies of its arrays) to remember a sample. A command that is a
contiguous float64 array of shape ``(6,)`` is read in place; anything else (a list, another
dtype) goes through :func:`check_command` (``numpy.asarray``), a little slower.

Errors: a controller whose ``reset`` or ``update`` raises stops the run with a
:class:`ControllerError` chained to it (``raise ... from``); a command that is not 6 finite
numbers is a :class:`ControllerError` naming the sample time and the field (e.g. ``u4 = F_2
sin mu_2 (N) = nan``); Ctrl-C inside a callback (or inside the core between two samples)
raises :class:`KeyboardInterrupt`. Every one of them, and a :class:`~stratotrack.SimulationError`
of the run itself (divergence, ...), carries the samples recorded so far as ``result`` (and
``partial``, as every stopped run). ``progress`` works as for the other runs (a bar, or a
callable ``f(samples_done, samples_total)`` called about 100 times).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from typing import Any, Callable, Optional

import numpy as np

from ..config.checks import invalid as _err
from ..config.scenario import Scenario
from ..errors import SimulationError
from .execute import progress_callback
from .protocol import COMMAND_FIELDS, OUTPUTS
from .stepping import MEASUREMENT_FLOATS, Measurement

__all__ = ["ControllerError", "run_controller", "check_controller", "check_command"]


class ControllerError(SimulationError):
    """A Python controller stopped the run: its ``reset``/``update`` raised (the exception is
    the ``__cause__``), or its command is not 6 finite numbers (``state`` names the field,
    ``value`` its value). ``t_s``: the sample time; ``result`` (= ``partial``): the samples
    recorded so far."""

    result: Any = None


def check_controller(controller: Any) -> str:
    """The controller's ``output``, after checking that it has ``reset`` and ``update``
    (:class:`~stratotrack.ConfigurationError` naming ``controller`` otherwise)."""
    for name in ("reset", "update"):
        if not callable(getattr(controller, name, None)):
            raise _err("controller", controller, f"must have a method {name}() (the stratotrack.Controller protocol)")
    out = getattr(controller, "output", None)
    if out not in OUTPUTS:
        raise _err("controller.output", out, f"must be one of {OUTPUTS}")
    return str(out)


def check_command(command: Any, t_s: float, output: str) -> np.ndarray:
    """``command`` as 6 finite float64, or a :class:`ControllerError` naming the sample time
    ``t_s`` and the field."""
    try:
        c = np.asarray(command, dtype=np.float64)
    except (TypeError, ValueError) as e:
        err = ControllerError(f"controller command at t = {t_s:.9g} s: {command!r} is not 6 numbers "
                              f"(output {output!r}: {', '.join(COMMAND_FIELDS[output])}): {e}")
        err.t_s, err.state, err.value = t_s, "command", repr(command)
        raise err from e
    if c.shape == (6,) and all(map(math.isfinite, c.tolist())):  # the common case, first
        return np.ascontiguousarray(c)
    if c.shape != (6,):
        err = ControllerError(f"controller command at t = {t_s:.9g} s: shape {c.shape} must be (6,) "
                              f"(output {output!r}: {', '.join(COMMAND_FIELDS[output])})")
        err.t_s, err.state, err.value = t_s, "command", f"shape {c.shape}"
        raise err
    bad = np.flatnonzero(~np.isfinite(c))
    if bad.size:
        i = int(bad[0])
        field = COMMAND_FIELDS[output][i]
        err = ControllerError(f"controller command at t = {t_s:.9g} s: {output}[{i}] ({field}) = {float(c[i])!r} "
                              "is not finite")
        err.t_s, err.state, err.value = t_s, f"{output}[{i}]", float(c[i])
        raise err
    return c


def _external_scenario(scn: Scenario, output: str) -> Scenario:
    """``scn`` with ``External(output=output)`` as its controller (or as it is, when it already
    has one with that output); it must have a sample period."""
    from ..config.controllers import External

    if getattr(scn, "sample_period_s", None) is None:
        raise _err("sample_period_s", None, "must be set for a Python controller (it is called at the sample "
                                            "instants t_k = k Ts): dataclasses.replace(scenario, sample_period_s=...)")
    if isinstance(scn.controller, External):
        if scn.controller.output != output:
            raise _err("controller.output", output, f"differs from the scenario's External(output="
                                                    f"{scn.controller.output!r})")
        return scn
    return dataclasses.replace(scn, controller=External(output=output))


def _attach(e: BaseException, run: Any) -> None:
    """Put the samples recorded so far on ``e.result`` and ``e.partial`` (never hiding ``e``)."""
    try:
        res = getattr(e, "partial", None)
        if res is None:
            res = run.result()
        e.result = res  # type: ignore[attr-defined]
        e.partial = res  # type: ignore[attr-defined]
    except Exception:
        pass


def _update_failed(e: BaseException, t_s: float) -> ControllerError:
    """The :class:`ControllerError` of an ``update`` that raised ``e`` at ``t_s``, chained."""
    err = ControllerError(f"the controller's update() raised {type(e).__name__} at t = {t_s:.9g} s: {e}")
    err.t_s = t_s
    err.__cause__ = e
    return err


class _Loop:
    """What the core's sample loop (``_core.Run.drive``, rust/python/drive.rs) calls and
    writes: ``update``, the slow path ``check(command, t_s)`` of a command that is not a
    float64 (6,) array, ``wrap(exc, t_s)`` of an exception of ``update``, ``progress``, and
    the measurement: ``buffer`` (the core writes each sample into it) and ``measurement``
    (the :class:`~stratotrack.Measurement` of read-only views of it, reused at every sample)."""

    def __init__(self, controller: Any, output: str, progress: Optional[Callable[[int, int], Any]]):
        self.update = controller.update
        self.check = functools.partial(check_command, output=output)
        self.wrap = _update_failed
        self.progress = progress
        self.buffer = np.zeros(MEASUREMENT_FLOATS)
        self.measurement = Measurement._from_core(self.buffer[:])


def run_controller(simulator: Any, controller: Any, t_final_s: float, dt_s: float, record_every: int,
                   progress: Any = False, integrator: Any = None):
    """:meth:`Simulator.run` with a Python ``controller`` (see the module documentation)."""
    output = check_controller(controller)
    scn = _external_scenario(simulator.scenario, output)
    ts = scn.sample_period_s
    assert ts is not None  # _external_scenario checked it
    t0 = float(getattr(scn, "t0_s", 0.0) or 0.0)
    if not (isinstance(t_final_s, (int, float)) and not isinstance(t_final_s, bool) and math.isfinite(t_final_s)
            and t_final_s > t0):
        raise _err("t_final_s", t_final_s, f"must be a finite number > t0_s = {t0!r}")
    if integrator is not None:
        from .integrators import RK4

        if not isinstance(integrator, RK4):
            raise _err("integrator", integrator, "must be stratotrack.RK4 (or None) with a Python controller: "
                                                 "the sampled loop is stepped with fixed-step RK4")
        dt_s = integrator.dt_s
    t_final_s = float(t_final_s)
    n = int(math.ceil((t_final_s - t0) / ts - 1e-9))
    loop = _Loop(controller, output, progress_callback(progress, scn.name))
    sim = simulator if scn is simulator.scenario else type(simulator)(scn)
    run = sim.start(t0_s=t0, dt_s=dt_s, record_every=record_every)
    start = time.perf_counter()
    try:
        try:
            controller.reset(scn, t0)
        except Exception as e:
            err = ControllerError(f"the controller's reset() raised {type(e).__name__}: {e}")
            err.t_s = t0
            raise err from e
        run._core.drive(loop, t0, float(ts), t_final_s, n)
    except BaseException as e:  # KeyboardInterrupt too: the partial result on the exception
        run._wall_s = time.perf_counter() - start
        _attach(e, run)
        raise
    run._wall_s = time.perf_counter() - start
    return run.result()
