"""The Dask scale-out example (examples/python/dask_tracking.py, issue 22): tracking sequences on
a two-worker LocalCluster gives the single-process run's poses bit for bit."""

import importlib.util
import os

import numpy as np
import pytest

from conftest import REPO

try:
    import dask.distributed as distributed
except ImportError:  # the test command installs it; elsewhere the test says why it is skipped
    if os.environ.get("CI") == "true":
        raise
    pytest.skip("dask[distributed] is not installed (scripts/python_env.sh installs it)", allow_module_level=True)


def load_example():
    spec = importlib.util.spec_from_file_location("dask_tracking", REPO / "examples" / "python" / "dask_tracking.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_dask_tracking_matches_one_process():
    ex = load_example()
    sequences = [ex.make_sequence(seed, frames=40) for seed in range(4)]
    local = [ex.track_sequence(s, smoothing=True) for s in sequences]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = ex.track_all(client, sequences, smoothing=True)
    assert len(remote) == 4
    for (pa, sa), (pb, sb) in zip(remote, local):
        assert sa == sb and sa[0] == "started"
        assert np.array_equal(pa, pb, equal_nan=True)
    assert all(s.count("tracked") >= 35 for _, s in remote)
