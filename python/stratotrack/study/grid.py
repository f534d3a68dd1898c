"""A study grid of named controllers x a sweep x Monte-Carlo variants (docs/scaling.md, "study
files"): the plan of a study file that combines ``[controllers]``, ``[sweep]`` and
``[monte_carlo]`` (any two or all three).

The dimensions, slowest first: ``controller`` (the labels of the named controllers), the swept
paths in their order, ``variant`` (the Monte-Carlo draws). Every grid point of every controller
and sweep value flies the same variants (common random numbers): variant ``i`` has the plant of
the ``i``-th draw of :func:`stratotrack.monte_carlo` on the base scenario and, with
``turbulence_seed_start``, the turbulence seed ``turbulence_seed_start + i``. A point is built in
that order (controller, then the variant's plant and seed, then the swept values, which win) when
the runner asks for it, like :class:`~stratotrack.SweepPoints`; an invalid combination is a run
with status ``ConfigurationError``, not an error of the study. The variants' sampled plant
parameters (and turbulence seeds) are coordinates on ``variant``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import operator
from collections.abc import Sequence as SequenceABC
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

from ..config.paths import set_paths
from ..config.scenario import Scenario
from ..errors import ConfigurationError

__all__ = ["GridPoints", "Variant", "turbulence_seed", "with_turbulence_seed"]

#: One Monte-Carlo variant: the drawn plant and the turbulence seed (``None``: the base's).
Variant = Tuple[Any, Optional[int]]


def turbulence_seed(scn: Scenario) -> Optional[int]:
    """The seed of ``scn``'s turbulence (``None``: no seeded turbulence)."""
    seed = getattr(getattr(scn.wind, "turbulence", None), "seed", None)
    return seed if isinstance(seed, int) and not isinstance(seed, bool) else None


def with_turbulence_seed(scn: Scenario, seed: Optional[int]) -> Scenario:
    """``scn`` with its turbulence's ``seed`` replaced (unchanged for ``seed=None``; the study
    checks that the scenario has a seeded turbulence)."""
    if seed is None:
        return scn
    wind: Any = scn.wind
    turb = dataclasses.replace(wind.turbulence, seed=seed)
    return dataclasses.replace(scn, wind=dataclasses.replace(wind, turbulence=turb))


class GridPoints(SequenceABC):
    """The points of a controllers x sweep x variants grid in C order, built when asked for
    (``points[i]``, iteration) and never stored; ``dims`` are the dimensions' values."""

    def __init__(self, base: Scenario, controllers: Optional[Dict[str, Any]], leaves: List[Any],
                 sweep_dims: Dict[str, List[Any]], variants: Optional[Sequence[Variant]]):
        self._base = base
        self._controllers = None if controllers is None else dict(controllers)
        self._leaves = list(leaves)
        self._sweep = dict(sweep_dims)
        self._variants = None if variants is None else list(variants)
        self.dims: Dict[str, List[Any]] = {}
        if self._controllers is not None:
            self.dims["controller"] = list(self._controllers)
        self.dims.update(self._sweep)
        if self._variants is not None:
            self.dims["variant"] = list(range(len(self._variants)))
        self._shape = tuple(len(v) for v in self.dims.values())
        self._n = math.prod(self._shape)

    def __len__(self) -> int:
        return self._n

    def _build(self, point: Tuple[Any, ...]) -> Union[Scenario, ConfigurationError]:
        values = dict(zip(self.dims, point))
        label = ", ".join(f"{d}={v!r}" for d, v in values.items())
        try:
            scn = self._base
            if self._controllers is not None:
                scn = dataclasses.replace(scn, controller=self._controllers[values["controller"]])
            if self._variants is not None:
                plant, seed = self._variants[values["variant"]]
                scn = with_turbulence_seed(dataclasses.replace(scn, plant=plant), seed)
            changes = [(leaf, values[p]) for leaf, p in zip(self._leaves, self._sweep)]
            return set_paths(scn, changes + [(["name"], f"{self._base.name}[{label}]")])
        except ConfigurationError as e:
            return e

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._n))]
        k = operator.index(i)
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(f"grid point {i} out of range ({self._n} points)")
        point = []
        for size, values in zip(reversed(self._shape), reversed(list(self.dims.values()))):
            k, r = divmod(k, size)
            point.append(values[r])
        return self._build(tuple(reversed(point)))

    def __iter__(self) -> Iterator[Union[Scenario, ConfigurationError]]:
        for point in itertools.product(*self.dims.values()):
            yield self._build(point)

    def __eq__(self, other) -> bool:
        if not isinstance(other, GridPoints):
            return NotImplemented
        return (self._base, self._controllers, self._leaves, self._sweep, self._variants) == (
            other._base, other._controllers, other._leaves, other._sweep, other._variants)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        shape = " x ".join(f"{d} ({n})" for d, n in zip(self.dims, self._shape))
        return f"GridPoints({self._n} points of {self._base.name!r} on {shape}, built when asked for)"
