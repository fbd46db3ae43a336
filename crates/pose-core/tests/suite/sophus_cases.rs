//! Sophus' own SO(3) and SE(3) tests (`test/core/test_so3.cpp`, `test_se3.cpp` and the
//! property checks of `tests.hpp`), ported to pose-core with Sophus' group elements, tangent
//! vectors, points and tolerances (`Constants::epsilon()`: 1e-10 in double, 1e-5 in float),
//! in f64 and f32. Each test is named after the upstream check. Conventions agree: Sophus'
//! SE(3) tangent is `[upsilon; omega]`, translation part first, as posekit's `[v; w]`.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector6};
use pose_core::rotation::so3::{hat, vee};
use pose_core::{Real, Rotation, Se3, UnitQuaternion};

/// The matrix exponential by scaling and squaring of a 30-term Taylor series (Eigen's
/// `MatrixFunctions`, which Sophus compares with, is Pade; both are exact to f64 rounding for
/// these sizes).
fn expm<const N: usize>(a: &nalgebra::SMatrix<f64, N, N>) -> nalgebra::SMatrix<f64, N, N> {
    let norm = a.abs().column_sum().max();
    let s = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let b = a / 2f64.powi(s);
    let mut term = nalgebra::SMatrix::<f64, N, N>::identity();
    let mut sum = term;
    for k in 1..30 {
        term = term * b / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            use num_traits::{One, Zero};
            type T = $t;

            /// Sophus' `Constants<Scalar>::epsilon()`.
            fn small_eps() -> f64 {
                if <T as Real>::EPS.to_f64() < 1e-10 {
                    1e-10
                } else {
                    1e-5
                }
            }
            fn v(x: f64, y: f64, z: f64) -> Vector3<T> {
                Vector3::new(x, y, z).map(T::lit)
            }
            fn exp(w: Vector3<T>) -> Rotation<T> {
                Rotation::from_rotation_vector(&w).unwrap()
            }
            const PI: f64 = core::f64::consts::PI;

            /// test_so3.cpp's `so3_vec_`.
            fn so3_elements() -> Vec<Rotation<T>> {
                vec![
                    // Eigen::Quaternion(w, x, y, z) = (1e-12, 0, 1, 0) and (-1, 1e-5, 0, 0),
                    // normalised as Sophus does.
                    UnitQuaternion::normalize(T::lit(0.1e-11), T::zero(), T::one(), T::zero())
                        .unwrap()
                        .into(),
                    UnitQuaternion::normalize(-T::one(), T::lit(0.00001), T::zero(), T::zero())
                        .unwrap()
                        .into(),
                    exp(v(0.2, 0.5, 0.0)),
                    exp(v(0.2, 0.5, -1.0)),
                    exp(v(0.0, 0.0, 0.0)),
                    exp(v(0.0, 0.0, 0.00001)),
                    exp(v(PI, 0.0, 0.0)),
                    exp(v(0.2, 0.5, 0.0)) * exp(v(PI, 0.0, 0.0)) * exp(v(-0.2, -0.5, -0.0)),
                    exp(v(0.3, 0.5, 0.1)) * exp(v(PI, 0.0, 0.0)) * exp(v(-0.3, -0.5, -0.1)),
                ]
            }
            fn so3_tangents() -> Vec<Vector3<T>> {
                vec![
                    v(0.0, 0.0, 0.0),
                    v(1.0, 0.0, 0.0),
                    v(0.0, 1.0, 0.0),
                    v(PI / 2.0, PI / 2.0, 0.0),
                    v(-1.0, 1.0, 0.0),
                    v(20.0, -1.0, 0.0),
                    v(30.0, 5.0, -1.0),
                ]
            }
            fn points() -> Vec<Vector3<T>> {
                vec![v(1.0, 2.0, 4.0), v(1.0, -3.0, 0.5)]
            }
            /// test_se3.cpp's `se3_vec`.
            fn se3_elements() -> Vec<Se3<T>> {
                let s = |w: Vector3<T>, t: Vector3<T>| Se3::new(exp(w), t);
                vec![
                    s(v(0.2, 0.5, 0.0), v(0.0, 0.0, 0.0)),
                    s(v(0.2, 0.5, -1.0), v(10.0, 0.0, 0.0)),
                    s(v(0.0, 0.0, 0.0), v(0.0, 100.0, 5.0)),
                    s(v(0.0, 0.0, 0.00001), v(0.0, 0.0, 0.0)),
                    s(v(0.0, 0.0, 0.00001), v(0.0, -0.00000001, 0.0000000001)),
                    s(v(0.0, 0.0, 0.00001), v(0.01, 0.0, 0.0)),
                    s(v(PI, 0.0, 0.0), v(4.0, -5.0, 0.0)),
                    s(v(0.2, 0.5, 0.0), v(0.0, 0.0, 0.0))
                        * s(v(PI, 0.0, 0.0), v(0.0, 0.0, 0.0))
                        * s(v(-0.2, -0.5, -0.0), v(0.0, 0.0, 0.0)),
                    s(v(0.3, 0.5, 0.1), v(2.0, 0.0, -7.0))
                        * s(v(PI, 0.0, 0.0), v(0.0, 0.0, 0.0))
                        * s(v(-0.3, -0.5, -0.1), v(0.0, 6.0, 0.0)),
                ]
            }
            fn se3_tangents() -> Vec<Vector6<T>> {
                [
                    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0, 1.0, 0.0, 0.0],
                    [0.0, -5.0, 10.0, 0.0, 0.0, 0.0],
                    [-1.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                    [20.0, -1.0, 0.0, -1.0, 1.0, 0.0],
                    [30.0, 5.0, -1.0, 20.0, -1.0, 0.0],
                ]
                .iter()
                .map(|a| Vector6::from_row_slice(a).map(T::lit))
                .collect()
            }
            fn se3_hat(x: &Vector6<T>) -> Matrix4<T> {
                let mut m = Matrix4::zeros();
                m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&Vector3::new(x[3], x[4], x[5])));
                m[(0, 3)] = x[0];
                m[(1, 3)] = x[1];
                m[(2, 3)] = x[2];
                m
            }
            fn se3_vee(m: &Matrix4<T>) -> Vector6<T> {
                let w = vee(&m.fixed_view::<3, 3>(0, 0).into_owned());
                Vector6::new(m[(0, 3)], m[(1, 3)], m[(2, 3)], w.x, w.y, w.z)
            }

            /// tests.hpp `adjointTest`: `Ad(T) x = vee(T hat(x) T^-1)`, to 20 eps.
            #[test]
            fn adjoint_test() {
                for (i, r) in so3_elements().iter().enumerate() {
                    for (j, x) in so3_tangents().iter().enumerate() {
                        // SO(3)'s adjoint is R itself.
                        let ad2 = vee(&(r.matrix() * hat(x) * r.inverse().matrix()));
                        let e = (r.matrix() * x - ad2).norm().to_f64();
                        assert!(e <= 20.0 * small_eps(), "SO3 case {i},{j}: {e}");
                    }
                }
                for (i, t) in se3_elements().iter().enumerate() {
                    for (j, x) in se3_tangents().iter().enumerate() {
                        let ad2 = se3_vee(&(t.to_matrix() * se3_hat(x) * t.inverse().to_matrix()));
                        let e = (t.adjoint() * x - ad2).norm().to_f64();
                        // SE(3) tangents reach 30 units and translations 100: the relative size.
                        let scale = 1.0 + t.translation.norm().to_f64() * x.norm().to_f64();
                        assert!(e <= 20.0 * small_eps() * scale, "SE3 case {i},{j}: {e}");
                    }
                }
            }

            /// tests.hpp `expLogTest`: `G = exp(log(G))` to eps (Frobenius).
            #[test]
            fn exp_log_test() {
                for (i, r) in so3_elements().iter().enumerate() {
                    let e = (r.matrix() - exp(r.log()).matrix()).norm().to_f64();
                    assert!(e <= small_eps(), "SO3 case {i}: {e}");
                }
                for (i, t) in se3_elements().iter().enumerate() {
                    let back = Se3::exp(&t.log().unwrap()).unwrap();
                    let e = (t.to_matrix() - back.to_matrix()).norm().to_f64();
                    // Relative to the translation's size (Sophus' elements reach 100 units).
                    let scale = 1.0 + t.translation.norm().to_f64();
                    assert!(e <= small_eps() * scale, "SE3 case {i}: {e}");
                }
            }

            /// tests.hpp `expMapTest`: `exp(x)` against the matrix exponential of `hat(x)`, to
            /// 10 eps (the matrix exponential's own error grows with |x|: Sophus' tolerance
            /// holds for its smaller tangents; the large ones are held to 10 eps of |x|^2).
            #[test]
            fn exp_map_test() {
                for (i, x) in so3_tangents().iter().enumerate() {
                    let x64 = x.map(|c| c.to_f64());
                    let reference = expm(&hat(&x64));
                    let e = (exp(*x).matrix().map(|c| c.to_f64()) - reference).norm();
                    let scale = 1.0f64.max(x64.norm_squared());
                    assert!(e <= 10.0 * small_eps() * scale, "SO3 case {i}: {e}");
                }
                for (i, x) in se3_tangents().iter().enumerate() {
                    let x64 = x.map(|c| c.to_f64());
                    let h = {
                        let mut m = Matrix4::zeros();
                        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&Vector3::new(x64[3], x64[4], x64[5])));
                        m[(0, 3)] = x64[0];
                        m[(1, 3)] = x64[1];
                        m[(2, 3)] = x64[2];
                        m
                    };
                    let e = (Se3::exp(x).unwrap().to_matrix().map(|c| c.to_f64()) - expm(&h)).norm();
                    let scale = 1.0f64.max(x64.norm_squared());
                    assert!(e <= 10.0 * small_eps() * scale, "SE3 case {i}: {e}");
                }
            }

            /// tests.hpp `groupActionTest`: `G * p` equals the matrix times `p`.
            #[test]
            fn group_action_test() {
                for r in so3_elements() {
                    for p in points() {
                        assert!(((r * p) - r.matrix() * p).norm().to_f64() <= small_eps());
                    }
                }
                for t in se3_elements() {
                    for p in points() {
                        let m = t.to_matrix();
                        let q = m.fixed_view::<3, 3>(0, 0) * p + m.fixed_view::<3, 1>(0, 3);
                        let scale = 1.0 + t.translation.norm().to_f64();
                        assert!((t.transform_point(&p) - q).norm().to_f64() <= small_eps() * scale);
                    }
                }
            }

            /// tests.hpp `lieBracketTest`: `[a, b] = vee(hat(a) hat(b) - hat(b) hat(a))`, which
            /// for so(3) is the cross product.
            #[test]
            fn lie_bracket_test() {
                for a in so3_tangents() {
                    for b in so3_tangents() {
                        let r2 = vee(&(hat(&a) * hat(&b) - hat(&b) * hat(&a)));
                        let scale = 1.0 + a.norm().to_f64() * b.norm().to_f64();
                        assert!((a.cross(&b) - r2).norm().to_f64() <= small_eps() * scale);
                    }
                }
            }

            /// tests.hpp `veeHatTest`.
            #[test]
            fn vee_hat_test() {
                for x in so3_tangents() {
                    assert!((x - vee(&hat(&x))).norm().to_f64() <= small_eps());
                }
                for x in se3_tangents() {
                    assert!((x - se3_vee(&se3_hat(&x))).norm().to_f64() <= small_eps());
                }
            }

            /// test_so3.cpp `testUnity`: the quaternion's norm after 1000 rounds of products of
            /// the nine elements stays 1 to eps.
            #[test]
            fn test_unity() {
                let qs: Vec<UnitQuaternion<T>> = so3_elements().iter().map(|r| r.to_quaternion()).collect();
                let mut cur = UnitQuaternion::<T>::identity();
                for _ in 0..1000 {
                    for q in &qs {
                        cur = cur * *q;
                    }
                }
                let n = cur.wxyz().iter().map(|c| c.to_f64() * c.to_f64()).sum::<f64>().sqrt();
                assert!((n - 1.0).abs() <= small_eps(), "{n}");
            }

            /// test_so3.cpp `testRawDataAcces`'s last checks: rotX, rotY, rotZ equal exp of the
            /// axis vector.
            #[test]
            fn rot_xyz_equal_exp() {
                use pose_core::rotation::euler::axis_rotation;
                use pose_core::Axis;
                for (axis, w) in
                    [(Axis::X, v(0.2, 0.0, 0.0)), (Axis::Y, v(0.0, -0.2, 0.0)), (Axis::Z, v(0.0, 0.0, 1.1))]
                {
                    let a = w.norm() * if w.sum() < T::zero() { -T::one() } else { T::one() };
                    let e = (axis_rotation(axis, a) - exp(w).matrix()).amax().to_f64();
                    assert!(e <= 4.0 * <T as Real>::EPS.to_f64(), "{axis:?}: {e}");
                }
            }

            /// test_so3.cpp `testConstructors`: SO3 from the first element's matrix gives it back.
            #[test]
            fn test_constructors() {
                let r = so3_elements()[0];
                let back = Rotation::try_from_matrix(r.matrix()).unwrap();
                assert!((back.matrix() - r.matrix()).amax().to_f64() <= small_eps());
            }

            /// test_so3.cpp `testFit`: `fitToSO3` (posekit's `Rotation::project`) of a random
            /// matrix, projected again, is unchanged.
            #[test]
            fn test_fit() {
                let mut rng = pose_core::rng::Rng::new(7);
                for _ in 0..100 {
                    let m = Matrix3::from_fn(|_, _| T::lit(rng.range(-1.0, 1.0)));
                    let r = Rotation::project(&m).unwrap();
                    let r2 = Rotation::project(r.matrix()).unwrap();
                    assert!((r.matrix() - r2.matrix()).amax().to_f64() <= small_eps());
                }
            }

            /// test_so3.cpp `testSampleUniformSymmetry`: a chi-square coin toss (p = 0.01) on
            /// which side of a random plane uniformly random rotations put a random point.
            #[test]
            fn test_sample_uniform_symmetry() {
                let mut rng = pose_core::rng::Rng::new(0);
                for _ in 0..5 {
                    let unit = |rng: &mut pose_core::rng::Rng| {
                        Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                            .normalize()
                    };
                    let (normal, p) = (unit(&mut rng), unit(&mut rng));
                    let samples = 5000;
                    let positive = (0..samples).filter(|_| normal.dot(&(rng.rotation() * p)) > 0.0).count();
                    let expected = samples as f64 / 2.0;
                    let chi2 = 2.0 * (positive as f64 - expected).powi(2) / expected;
                    assert!(chi2 < 6.635, "{chi2}");
                }
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
