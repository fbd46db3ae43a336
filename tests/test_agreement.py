"""The wheel and the CLI give the same verdict on the same input: every case of
tests/agreement/ (cases.json, written by make_cases.py) through ``posekit.solve_pnp`` and
``pose solve``. A pose agrees to 1e-12 (the same core code on the same doubles); an error is the
same message, and the wheel raises SolveError exactly where the core's error is about the data
(no pose fits) rather than the arguments. crates/pose-cli/tests/agreement.rs holds the core's
half against the same CLI, so the three faces agree.

The CLI binary: $POSEKIT_CLI (the test command sets it to the release build of the main-job
step), else a release build that cargo brings up to date first.
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import posekit

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASES = json.loads((ROOT / "tests/agreement/cases.json").read_text())
# The core's error kinds that say the data admit no (good) pose: SolveError in the wheel.
SOLVE_ERRORS = {"Degenerate", "Singular", "NotConverged", "BehindCamera", "PoorFit", "NoConsensus"}


@pytest.fixture(scope="module")
def cli():
    exe = os.environ.get("POSEKIT_CLI")
    if exe:
        return exe
    # Never a stale binary: cargo rebuilds it when the sources changed.
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "pose-cli"], cwd=ROOT, check=True)
    return str(ROOT / "target/release/pose")


def verdicts():
    return list(_verdicts())


def _verdicts():
    for case in CASES:
        for m in case["methods"]:
            yield pytest.param(case, m, id=f"{case['name']}-{m}")


@pytest.mark.parametrize("case,method", verdicts())
def test_wheel_and_cli_agree(cli, case, method):
    csv = ROOT / "tests/agreement" / case["csv"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    X, px = data[:, 1:4], data[:, 4:6]
    fx, fy, cx, cy = case["intrinsics"]
    camera = posekit.Camera(fx, fy, cx, cy, dist=case["dist"] or None)
    args = [cli, "solve", str(csv), "--intrinsics", ",".join(map(repr, case["intrinsics"])), "--method", method]
    if case["dist"]:
        args += ["--dist", ",".join(map(repr, case["dist"]))]
    out = subprocess.run(args, capture_output=True, text=True)
    record = json.loads(out.stdout.splitlines()[0])
    try:
        pose = posekit.solve_pnp(X, px, camera, method=method)
    except ValueError as e:
        assert out.returncode != 0, f"the CLI solved what the wheel refused ({e})"
        assert str(e) == "solve_pnp: " + record["error"]
        assert e.kind == record["kind"]
        assert isinstance(e, posekit.SolveError) == (e.kind in SOLVE_ERRORS), (type(e), e.kind)
        return
    assert out.returncode == 0, f"the wheel solved what the CLI refused: {record}"
    np.testing.assert_allclose(pose.R, np.array(record["R"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.t, np.array(record["t"]), rtol=0, atol=1e-12)
    # The RMS to 1e-11 relative: the two binaries (a cdylib and an executable, same features)
    # are compiled apart and differ in the last ulp somewhere on P3P's path (measured on
    # cloud_distorted: the pose by 7e-14, the RMS by 1.7e-12 of 1.7 px; every other case is
    # equal to 1e-12 absolute).
    assert abs(pose.rms_px - record["rms_px"]) <= 1e-11 * max(1.0, pose.rms_px)


def test_every_method_is_exercised():
    names = {m for c in CASES for m in c["methods"]}
    assert names == set(posekit.METHODS)
