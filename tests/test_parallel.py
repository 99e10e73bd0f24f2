"""Worker pools leave the process that hosts them alone: its default start method is the same
after a pool ran, also where it is joblib's ``loky`` (a sweep job's), which a spawned worker
could not set itself."""

import multiprocessing as mp

import pytest

from mtpi.core.parallel import available_cores, run_jobs


class Square:
    """A picklable worker factory: ``Square()(job) -> job ** 2``."""

    def __call__(self, job: int) -> int:
        return job * job

    def close(self) -> None:
        pass


@pytest.fixture
def loky_host():
    """This process with joblib's loky as its default start method, as in a joblib job."""
    import joblib.externals.loky.backend.context  # noqa: F401 (registers "loky")

    before = mp.get_start_method(allow_none=True)
    mp.set_start_method("loky", force=True)
    yield
    mp.set_start_method(before, force=True)


@pytest.mark.skipif(available_cores() < 2, reason="a pool needs 2 cores here")
def test_a_pool_in_a_loky_host_runs_and_leaves_its_start_method(loky_host):
    assert sorted(run_jobs(Square, (), [1, 2, 3, 4], 2, "test", False)) == [1, 4, 9, 16]
    assert mp.get_start_method() == "loky"


@pytest.mark.skipif(available_cores() < 2, reason="a pool needs 2 cores here")
def test_a_pool_leaves_the_hosts_own_start_method():
    before = mp.get_start_method(allow_none=True)
    mp.set_start_method("forkserver", force=True)  # a host's choice, not the pool's (spawn)
    try:
        assert sorted(run_jobs(Square, (), [2, 3], 2, "test", False)) == [4, 9]
        assert mp.get_start_method() == "forkserver"
    finally:
        mp.set_start_method(before, force=True)
