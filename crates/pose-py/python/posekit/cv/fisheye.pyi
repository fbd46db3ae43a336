from typing import Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

def projectPoints(
    objectPoints: npt.ArrayLike,
    rvec: npt.ArrayLike,
    tvec: npt.ArrayLike,
    K: npt.ArrayLike,
    D: npt.ArrayLike,
    imagePoints: object = None,
    alpha: float = 0.0,
    jacobian: object = None,
) -> Tuple[npt.NDArray[np.floating], npt.NDArray[np.float64]]: ...
def distortPoints(
    undistorted: npt.ArrayLike, K: npt.ArrayLike, D: npt.ArrayLike, distorted: object = None, alpha: float = 0.0
) -> npt.NDArray[np.floating]: ...
def undistortPoints(
    distorted: npt.ArrayLike,
    K: npt.ArrayLike,
    D: npt.ArrayLike,
    undistorted: object = None,
    R: Optional[npt.ArrayLike] = None,
    P: Optional[npt.ArrayLike] = None,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> npt.NDArray[np.floating]: ...
def solvePnP(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: npt.ArrayLike,
    rvec: Optional[npt.ArrayLike] = None,
    tvec: Optional[npt.ArrayLike] = None,
    useExtrinsicGuess: bool = False,
    flags: int = ...,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> Tuple[bool, npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def solvePnPRansac(
    objectPoints: npt.ArrayLike,
    imagePoints: npt.ArrayLike,
    cameraMatrix: npt.ArrayLike,
    distCoeffs: npt.ArrayLike,
    rvec: Optional[npt.ArrayLike] = None,
    tvec: Optional[npt.ArrayLike] = None,
    useExtrinsicGuess: bool = False,
    iterationsCount: int = 100,
    reprojectionError: float = 8.0,
    confidence: float = 0.99,
    inliers: object = None,
    flags: int = ...,
    criteria: Optional[Tuple[int, int, float]] = None,
) -> Tuple[bool, npt.NDArray[np.float64], npt.NDArray[np.float64], Optional[npt.NDArray[np.int32]]]: ...
def calibrate(
    objectPoints: Sequence[npt.ArrayLike],
    imagePoints: Sequence[npt.ArrayLike],
    image_size: Tuple[int, int],
    K: Optional[npt.ArrayLike],
    D: Optional[npt.ArrayLike],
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
def __getattr__(name: str) -> int: ...  # the CALIB_* flags, cv2.fisheye's numbers
