from typing import Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

SOLVEPNP_ITERATIVE: int
SOLVEPNP_EPNP: int
SOLVEPNP_P3P: int
SOLVEPNP_AP3P: int
SOLVEPNP_IPPE: int
SOLVEPNP_IPPE_SQUARE: int
SOLVEPNP_SQPNP: int

def solvePnP(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    rvec: Optional[npt.ArrayLike] = None,
    tvec: Optional[npt.ArrayLike] = None,
    useExtrinsicGuess: bool = False,
    flags: int = ...,
) -> Tuple[bool, npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def solvePnPRansac(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    rvec: Optional[npt.ArrayLike] = None,
    tvec: Optional[npt.ArrayLike] = None,
    useExtrinsicGuess: bool = False,
    iterationsCount: int = 100,
    reprojectionError: float = 8.0,
    confidence: float = 0.99,
    inliers: Optional[npt.ArrayLike] = None,
    flags: int = ...,
) -> Tuple[bool, npt.NDArray[np.float64], npt.NDArray[np.float64], Optional[npt.NDArray[np.int32]]]: ...
def solveP3P(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    flags: Optional[int] = None,
    rvecs: object = None,
    tvecs: object = None,
) -> Tuple[int, Tuple[npt.NDArray[np.float64], ...], Tuple[npt.NDArray[np.float64], ...]]: ...
def solvePnPGeneric(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    rvecs: object = None,
    tvecs: object = None,
    useExtrinsicGuess: bool = False,
    flags: int = ...,
    rvec: Optional[npt.ArrayLike] = None,
    tvec: Optional[npt.ArrayLike] = None,
    reprojectionError: object = None,
) -> Tuple[
    int, Tuple[npt.NDArray[np.float64], ...], Tuple[npt.NDArray[np.float64], ...], Optional[npt.NDArray[np.float64]]
]: ...
def solvePnPRefineLM(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    rvec: npt.ArrayLike,
    tvec: npt.ArrayLike,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> Tuple[npt.NDArray[np.floating], npt.NDArray[np.floating]]: ...
def solvePnPRefineVVS(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    rvec: npt.ArrayLike,
    tvec: npt.ArrayLike,
    criteria: Optional[Tuple[int, int, float]] = None,
    VVSlambda: float = 1.0,
) -> Tuple[npt.NDArray[np.floating], npt.NDArray[np.floating]]: ...
def Rodrigues(
    src: npt.ArrayLike, dst: object = None, jacobian: object = None
) -> Tuple[npt.NDArray[np.floating], npt.NDArray[np.floating]]: ...
def projectPoints(
    objectPoints: npt.ArrayLike,
    rvec: npt.ArrayLike,
    tvec: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    imagePoints: object = None,
    jacobian: object = None,
    aspectRatio: float = 0,
) -> Tuple[npt.NDArray[np.floating], npt.NDArray[np.float64]]: ...
def undistortPoints(
    src: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    dst: object = None,
    R: Optional[npt.ArrayLike] = None,
    P: Optional[npt.ArrayLike] = None,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> npt.NDArray[np.floating]: ...
def undistortPointsIter(
    src: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: Optional[npt.ArrayLike],
    R: Optional[npt.ArrayLike],
    P: Optional[npt.ArrayLike],
    criteria: Optional[Tuple[int, int, float]],
) -> npt.NDArray[np.floating]: ...

def calibrateCamera(
    objectPoints: Sequence[npt.ArrayLike],
    imagePoints: Sequence[npt.ArrayLike],
    imageSize: Tuple[int, int],
    cameraMatrix: Optional[npt.ArrayLike],
    distCoeffs: Optional[npt.ArrayLike],
    rvecs: object = None,
    tvecs: object = None,
    flags: int = 0,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> Tuple[
    float,
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    Tuple[npt.NDArray[np.float64], ...],
    Tuple[npt.NDArray[np.float64], ...],
]: ...

def __getattr__(name: str) -> int: ...  # the CALIB_* flags, cv2's numbers

from . import fisheye as fisheye
