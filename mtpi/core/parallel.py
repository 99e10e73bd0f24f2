"""Running many seeded episodes in this process or in spawned worker processes.

Collection and evaluation both hold an expensive simulator + renderer per process and map it
over jobs. ``run_jobs`` does that with a progress bar: in-process for ``workers <= 1``, else a
``spawn`` pool (no OpenGL context crosses a fork) whose workers build their own object once.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import resource
import sys
from collections.abc import Callable, Sequence

_STATE: dict = {}
CORES_ENV = "MTPI_CORES"  # the cores this process may use (set for jobs launched side by side)


def core_seconds(own: bool = True) -> float:
    """CPU time (user + system) of the finished child processes (workers, subprocesses) and,
    with ``own``, of this process too."""
    who = [resource.RUSAGE_CHILDREN] + ([resource.RUSAGE_SELF] if own else [])
    return sum(u.ru_utime + u.ru_stime for u in map(resource.getrusage, who))


def available_cores() -> int:
    """Cores this process may use: ``$MTPI_CORES`` when a launcher gave it a share (see
    ``limit_cores``), else the cores it may run on."""
    if os.environ.get(CORES_ENV):
        return max(1, int(os.environ[CORES_ENV]))
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def limit_cores(cores: int) -> None:
    """Keep this process (torch's threads) and the workers it spawns within ``cores``."""
    os.environ[CORES_ENV] = str(cores)
    os.environ["OMP_NUM_THREADS"] = str(cores)
    import torch

    torch.set_num_threads(cores)


def _init(make_worker: Callable, args: tuple, mujoco_gl: str, threads: int) -> None:
    os.environ.setdefault("MUJOCO_GL", mujoco_gl)
    # each worker gets its share of the cores: torch's default (all cores per process) makes
    # N workers oversubscribe the machine (a policy call then takes many times longer)
    os.environ.setdefault("OMP_NUM_THREADS", str(threads))
    _STATE["worker"] = make_worker(*args)
    if "torch" in sys.modules:  # imported before the variable could act (e.g. by unpickling)
        sys.modules["torch"].set_num_threads(threads)


def _call(job):
    return _STATE["worker"](job)


@contextlib.contextmanager
def _children_can_start():
    """While a spawn pool starts its workers, a host whose default start method is one a fresh
    interpreter does not know (``loky`` in a joblib launcher's job) has ``spawn`` as its
    default: a spawned child sets its parent's default start method, and one it cannot find
    kills it (the pool then waits forever). The host's own default is back afterwards."""
    if mp.get_start_method(allow_none=True) in (None, *mp.get_all_start_methods()):
        yield
        return
    default = mp.context._default_context  # the module-level context behind mp.get_start_method
    saved = default._actual_context
    default._actual_context = default.get_context("spawn")
    try:
        yield
    finally:
        default._actual_context = saved


def run_jobs(
    make_worker: Callable, args: tuple, jobs: Sequence, workers: int, desc: str, progress: bool
) -> list:
    """``make_worker(*args)`` -> a callable ``worker(job) -> result`` with ``close()``.

    Returns the results (in completion order for a pool). ``make_worker`` and ``args`` must be
    picklable when ``workers > 1``. At most ``available_cores()`` workers run: a job given one
    core of two (side by side with another) steps its episodes in-process, not in two workers.
    """
    from tqdm import tqdm

    workers = min(workers, available_cores())
    results: list = []
    bar = tqdm(total=len(jobs), desc=desc, disable=not progress)
    try:
        if workers <= 1 or len(jobs) <= 1:
            worker = make_worker(*args)
            try:
                for job in jobs:
                    results.append(worker(job))
                    bar.update()
            finally:
                worker.close()
        else:
            gl = os.environ.get("MUJOCO_GL", "egl")
            threads = max(1, available_cores() // workers)
            init_args = (make_worker, args, gl, threads)
            with _children_can_start():
                pool = mp.get_context("spawn").Pool(workers, _init, init_args)
            with pool:
                for r in pool.imap_unordered(_call, jobs):
                    results.append(r)
                    bar.update()
    finally:
        bar.close()
    return results
