"""The protocol of a Python controller in the loop (:class:`Controller`), and the names of
the fields of its command.

A Python controller is any object with an ``output`` attribute and two methods::

    class MyLaw:
        output = "tau"                        # "tau" | "u" | "actuators"

        def reset(self, scenario, t0_s):      # before the first sample: clear the law's state
            self.integral = np.zeros(6)

        def update(self, t_s, measurement):   # at every sample t_k = t0 + k Ts
            return np.zeros(6)                # the command, held until t_{k+1}

    res = st.Simulator(dataclasses.replace(scn, sample_period_s=0.1)).run(t_final_s=100.0, controller=MyLaw())

The loop (:mod:`stratotrack.run.external`) calls ``update`` only at the sample instants
``t_k = t0_s + k * scenario.sample_period_s``, with the :class:`~stratotrack.Measurement` at
``t_k`` (with the scenario's sensors, if any, the measured channels carry their noise, bias and
delay; the desired state never does), and holds the command it returns (zero-order hold) until
``t_{k+1}``. The controller's own state lives in the object; ``reset`` is called once per run.

The command is a 6-vector (anything ``numpy.asarray`` turns into shape ``(6,)`` of finite
floats), by ``output`` (docs/model.md):

* ``"tau"``: the body wrench ``N3 + B u = [L, M, N, X, Y, Z]`` (N m, N; section 5: the
  built-in laws' ``R^T tau``), realised through the model's ``B`` and ``N3`` (section 3.6);
* ``"u"``: the input vector ``u`` (section 3.6: ``[F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1,
  F_2 sin mu_2, delta_R, delta_E]``, N and rad);
* ``"actuators"``: the set-points ``[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (N, rad).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, Protocol, Tuple, runtime_checkable

if TYPE_CHECKING:
    from ..config.scenario import Scenario

__all__ = ["Controller", "OUTPUTS", "COMMAND_FIELDS"]

#: The command kinds a Python controller can return.
OUTPUTS: Tuple[str, ...] = ("tau", "u", "actuators")

#: The name (with its unit) of each entry of a command, by ``output``: errors name them.
COMMAND_FIELDS: Dict[str, Tuple[str, ...]] = {
    "tau": ("L (N m)", "M (N m)", "N (N m)", "X (N)", "Y (N)", "Z (N)"),
    "u": ("u1 = F_1 cos mu_1 (N)", "u2 = F_2 cos mu_2 (N)", "u3 = F_1 sin mu_1 (N)", "u4 = F_2 sin mu_2 (N)",
          "u5 = delta_R (rad)", "u6 = delta_E (rad)"),
    "actuators": ("F_1 (N)", "F_2 (N)", "mu_1 (rad)", "mu_2 (rad)", "delta_R (rad)", "delta_E (rad)"),
}


@runtime_checkable
class Controller(Protocol):
    """A Python controller: ``output`` says what its command is (``"tau"``, ``"u"`` or
    ``"actuators"``, see the module documentation), ``reset(scenario, t0_s)`` starts a run
    and ``update(t_s, measurement)`` returns the command at a sample instant (shape ``(6,)``,
    held until the next sample)."""

    output: str

    def reset(self, scenario: "Scenario", t0_s: float) -> None:
        """Called once before the first sample of a run (``t0_s``, s): clear the state."""
        ...

    def update(self, t_s: float, measurement: Any) -> Any:
        """The command at the sample instant ``t_s`` (s) from ``measurement``
        (:class:`~stratotrack.Measurement`)."""
        ...
