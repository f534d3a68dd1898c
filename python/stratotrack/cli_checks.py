"""Checks the command line runs before simulating anything: the output folder and every file
that will be written in it, and the run options (with values derived from them computed only
after the options themselves are checked). Each check returns ``None`` or a one-line problem
naming the option, which the subcommand prints before exiting with status 2."""

from __future__ import annotations

import os
import tempfile
from typing import Iterable, Optional

__all__ = ["check_out_dir", "check_destinations", "check_run_options", "MAX_LOCAL_WORKERS", "short_status"]

#: Most worker processes ``stratotrack study --workers N`` starts on this machine (each is a
#: Python process of about 100 MB); a larger cluster is started apart and given by --scheduler.
MAX_LOCAL_WORKERS = max(4, 4 * (os.cpu_count() or 1))


def check_out_dir(out: str, option: str = "--out") -> Optional[str]:
    """Create ``out`` if needed and check that files can be written in it."""
    if not out.strip():
        return f"invalid {option} '': must name a directory"
    if os.path.exists(out) and not os.path.isdir(out):
        return f"invalid {option} {out}: it is a file, not a directory"
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        return f"invalid {option} {out}: cannot create the directory ({e.strerror or e})"
    try:
        fd, probe = tempfile.mkstemp(dir=out, prefix=".stratotrack-write-test-")
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        return f"invalid {option} {out}: cannot write in the directory ({e.strerror or e})"
    return None


def check_destinations(out: str, files: Iterable[str], option: str = "--out") -> Optional[str]:
    """``out`` (as :func:`check_out_dir`), then each file name of ``files`` in it: a ``.zarr``
    store is a folder, anything else a file; an existing entry of the other type, or one that
    cannot be replaced, is a problem (found now, not after the run)."""
    problem = check_out_dir(out, option)
    if problem is not None:
        return problem
    for name in files:
        path = os.path.join(out, name)
        folder = name.endswith(".zarr")
        if folder and os.path.exists(path) and not os.path.isdir(path):
            return f"cannot write {path}: it is a file, and a .zarr store is a folder (remove it or choose another name)"
        if not folder and os.path.isdir(path):
            return f"cannot write {path}: it is a folder (remove it or choose another name)"
        if os.path.exists(path) and not os.access(path, os.W_OK):
            return f"cannot write {path}: the file is read-only"
    return None


def check_run_options(t_final: float, dt: float, record_every: int, n_runs: int = 1,
                      names=("--t-final", "--dt", "--record-every"), derived_every: bool = False) -> Optional[str]:
    """The run options as the simulator will see them (its own rules and the memory check),
    each error told in terms of the option (``names``: for t_final_s, dt_s and record_every,
    the option, or a template with ``{v}`` for the value such as ``"--dt {v} (the default)"``).
    ``derived_every``: record_every is derived from the options, so too many samples are
    blamed on the horizon. ``n_runs = 0``: the arguments only (no sample or memory check)."""
    from .errors import ConfigurationError
    from .run.args import check_memory, check_run_args

    opt = dict(zip(("t_final_s", "dt_s", "record_every"), names))
    given = {"t_final_s": t_final, "dt_s": dt, "record_every": record_every}
    from .run.args import _CORE_MAX_RECORDS

    try:
        t_final_s, dt_s, every = check_run_args(t_final, dt, record_every)
        per_run = int(round(t_final_s / dt_s)) // every + 1
        if n_runs and per_run > _CORE_MAX_RECORDS:
            # record_every derived (not an option): the horizon is what the user can change
            param = "t_final_s" if derived_every else "record_every"
            e = ConfigurationError(f"{param}: too many samples")
            e.param, e.value = param, str(given[param])
            e.reason = (f"a run would record {per_run} samples, over the limit of {_CORE_MAX_RECORDS}; "
                        + ("record less often" if param == "record_every" else "simulate a shorter horizon"))
            raise e
        if n_runs:
            check_memory(n_runs, t_final_s, dt_s, every)
    except ConfigurationError as e:
        param = getattr(e, "param", None) or ""
        if param not in opt:
            return str(e)
        name, v = opt[param], given[param]
        text = name.format(v=f"{v:g}" if isinstance(v, float) else v) if "{v}" in name else f"{name} {v:g}"
        return f"invalid {text}: {e.reason}"
    return None


def short_status(text: str, width: int = 40) -> str:
    """``text`` in at most ``width`` characters, cut at a word boundary (with an ellipsis),
    never in the middle of a word."""
    text = " ".join(str(text).split())
    if len(text) <= width:
        return text
    cut = text[: width - 1]
    if " " in cut:
        cut = cut[: cut.rindex(" ")]
    return cut.rstrip(" ,;:") + "…"
