"""Every public object has a runnable example in its docstring, and the examples pass."""

import doctest

import pytest

import posekit
import posekit.cv
import posekit.cv.fisheye

PUBLIC = [getattr(posekit, n) for n in posekit.__all__ if n not in ("METHODS", "ACCEPTANCE", "CALIBRATION_DEFAULTS", "DISTORTION_MODELS", "TRACKER_DEFAULTS", "cv", "SolveError", "lie")]
PUBLIC += [getattr(posekit.lie, n) for n in posekit.lie.__all__]


@pytest.mark.parametrize("obj", PUBLIC, ids=lambda o: getattr(o, "__name__", str(o)))
def test_docstring_example_runs(obj):
    assert ">>>" in (obj.__doc__ or ""), f"{obj.__name__} has no example"
    tests = doctest.DocTestFinder().find(obj, obj.__name__, globs={})
    ran = 0
    for t in tests:
        r = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE).run(t, out=lambda s: None)
        assert r.failed == 0, f"{t.name} failed:\n" + "".join(str(e) for e in t.examples)
        ran += r.attempted
    assert ran > 0


@pytest.mark.parametrize("mod", [posekit, posekit.cv, posekit.cv.fisheye, posekit.lie])
def test_module_examples(mod):
    r = doctest.testmod(mod)
    assert r.failed == 0 and r.attempted > 0


def test_quaternion_order_stated_wherever_one_is_taken_or_returned():
    for f in [posekit.Rotation.from_quat, posekit.Rotation.as_quat, posekit.Pose.quat, posekit.Rotation]:
        assert "(x, y, z, w)" in f.__doc__ and "scalar_first" in f.__doc__, f


def test_stubs_cover_the_module():
    import pathlib
    import re

    stub = (pathlib.Path(posekit.__file__).parent / "_posekit.pyi").read_text()
    names = set(re.findall(r"^(?:def|class) (\w+)|^(\w+):", stub, re.M))
    names = {a or b for a, b in names}
    assert set(posekit.__all__) - {"cv", "lie"} <= names
    lie = (pathlib.Path(posekit.__file__).parent / "lie.pyi").read_text()
    assert set(posekit.lie.__all__) <= set(re.findall(r"^def (\w+)", lie, re.M))
    assert (pathlib.Path(posekit.__file__).parent / "py.typed").exists()
