"""The real data (tests/data/opencv_left in the repository, the other sets in ../shared/data; READMEs there): per-view poses against OpenCV's, calibration
against OpenCV's calibrateCamera on the same corners."""

import csv
import json
from collections import OrderedDict

import cv2
import numpy as np
import pytest

import posekit
from conftest import rot_err_deg


def pnp_views(path):
    views = OrderedDict()
    with open(path) as f:
        for row in csv.DictReader(f):
            v = views.setdefault(row["image_id"], {"X": [], "x": []})
            v["X"].append([float(row[k]) for k in "XYZ"])
            v["x"].append([float(row["u"]), float(row["v"])])
            v["rvec"] = [float(row[f"ref_rvec_{a}"]) for a in "xyz"]
            v["tvec"] = [float(row[f"ref_tvec_{a}"]) for a in "xyz"]
    return views


def corners(path):
    views = OrderedDict()
    with open(path) as f:
        for row in csv.DictReader(f):
            v = views.setdefault(row["image_id"], ([], []))
            v[0].append([float(row["X"]), float(row["Y"])])
            v[1].append([float(row["u"]), float(row["v"])])
    return [np.array(o) for o, _ in views.values()], [np.array(i) for _, i in views.values()]


@pytest.mark.parametrize("name", ["opencv_left", "bouguet"])
def test_per_view_poses_agree_with_opencv(data, name):
    ref = json.load(open(data / name / "reference.json"))["pnp"]
    K, dist = np.array(ref["K"]), np.array(ref["dist"])
    worst = 0.0
    for view, v in pnp_views(data / name / "pnp_views.csv").items():
        X, x = np.array(v["X"]), np.array(v["x"])
        R_ref = cv2.Rodrigues(np.array(v["rvec"]))[0]
        ok, rvec, tvec = cv2.solvePnP(X, x, K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        for method in ["auto", "gn", "lm", "gn-fixed", "lm-fixed"]:
            p = posekit.solve_pnp(X, x, K, dist=dist, method=method)
            e = rot_err_deg(p.R, cv2.Rodrigues(rvec)[0])
            assert e < 0.1, (view, method, e)
            assert rot_err_deg(p.R, R_ref) < 0.1, (view, method)
            assert np.linalg.norm(p.t - tvec.ravel()) < 1e-3 * np.linalg.norm(tvec), (view, method)
            worst = max(worst, e)
        # The planar solver's best pose too.
        best = posekit.solve_pnp_planar(X, x, K, dist=dist)[0]
        assert rot_err_deg(best.R, cv2.Rodrigues(rvec)[0]) < 0.1, view
    # posekit minimises the patent's error on the undistorted normalized plane, OpenCV the
    # pixel error through the distortion: with k1 = -0.27 (opencv_left) the two optima differ
    # by 0.023 degrees at most, bouguet's by 0.006; without distortion they coincide
    # (test_opencv.py). A tighter bound than the contract's 0.1 degree guards the finding.
    assert worst < 0.03, worst


def test_zhang_views_against_published_poses(data):
    # The published model has skew, which posekit keeps (OpenCV has to drop it).
    ref = json.load(open(data / "zhang" / "reference.json"))
    pub = ref["published"]
    cam = posekit.Camera(pub["alpha"], pub["beta"], pub["u0"], pub["v0"], skew=pub["gamma"], dist=[pub["k1"], pub["k2"], 0, 0], model="brown")
    for view, v in pnp_views(data / "zhang" / "pnp_views.csv").items():
        p = posekit.solve_pnp(np.array(v["X"]), np.array(v["x"]), cam)
        assert rot_err_deg(p.R, cv2.Rodrigues(np.array(v["rvec"]))[0]) < 0.1, view


@pytest.mark.parametrize("name,file,flags,radial,tangential", [
    ("opencv_left", "corners.csv", "default", 3, True),
    ("opencv_left", "corners.csv", "fix_k3", 2, True),
    ("bouguet", "corners_bouguet_toolbox.csv", None, 2, True),
])
def test_calibration_agrees_with_opencv(data, name, file, flags, radial, tangential):
    obj, img = corners(data / name / file)
    c = posekit.calibrate_zhang(obj, img, radial=radial, tangential=tangential)
    obj3 = [np.c_[o, np.zeros(len(o))].astype(np.float32) for o in obj]
    cvflags = (0 if radial == 3 else cv2.CALIB_FIX_K3) | (0 if tangential else cv2.CALIB_ZERO_TANGENT_DIST)
    rms, Kcv, dcv, rv, tv = cv2.calibrateCamera(obj3, [i.astype(np.float32) for i in img], (640, 480), None, None, flags=cvflags)
    # The same model and the same minimum: RMS equal to 1e-4 px, focal lengths to 0.05 px.
    assert abs(c.rms_px - rms) < 1e-4, (c.rms_px, rms)
    assert np.abs(c.K - Kcv).max() < 0.05, (c.K, Kcv)
    for k in range(len(obj)):
        assert rot_err_deg(posekit.so3_exp(c.rvecs[k]), cv2.Rodrigues(rv[k])[0]) < 0.01
