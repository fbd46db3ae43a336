//! P3P: the pose from three correspondences, up to four solutions (thesis 1.6.2, fig. 1.4),
//! by Lambda Twist (M. Persson and K. Nordberg, "Lambda Twist: An Accurate Fast Robust
//! Perspective Three Point (P3P) Solver", ECCV 2018).
//!
//! With unit bearings `y_i`, depths `lambda_i` and world points `x_i`, the three distance
//! equations `|lambda_i y_i - lambda_j y_j|^2 = |x_i - x_j|^2` are quadratic forms
//! `Lambda^T M_ij Lambda = a_ij`. Two homogeneous combinations `D1`, `D2` of them vanish on the
//! solution, and so does every `D1 + gamma D2`; for a root `gamma` of the cubic
//! `det(D1 + gamma D2) = 0` that conic is degenerate, a pair of planes through the origin, so
//! `Lambda` lies on one of two planes `lambda_1 = w0 lambda_2 + w1 lambda_3`. Each plane turns
//! one distance equation into a quadratic in `tau = lambda_3 / lambda_2`: up to four depth
//! triples, refined by a few Newton steps on the three distance equations, each giving `R`
//! and `t` in closed form.
//!
//! Our own parts of the implementation: the degenerate conic's eigenvectors come from the null
//! vector (the best-conditioned cross product of its rows) and a closed-form 2x2 eigen-
//! decomposition in the orthogonal plane; the cubic's real root with the largest slope is
//! taken (the "sharpest", which the paper recommends for accuracy) and polished by Newton; the
//! pose from the three camera-frame points is the Kabsch solution rather than `Y X^-1`, so it
//! is a rotation even where the depths carry rounding.
//!
//! Preconditions: three finite, distinct, non-collinear world points and three finite bearings
//! (not necessarily unit). Degenerate triples give zero solutions, never a NaN pose.

use crate::register::register_3d3d;
use crate::{real::all_finite, Real, Se3};
use nalgebra::{Matrix3, Vector3};

/// Up to four `camera_from_world` poses and how many are valid.
///
/// ```
/// use pose_core::p3p::p3p;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, 0.3)).unwrap(), Vector3::new(0.0, 0.0, 5.0));
/// let world = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.5)];
/// let rays = world.map(|p| truth * p); // bearings need not be unit
/// let sols = p3p(&world, &rays);
/// assert!(sols.len >= 1 && sols.len <= 4);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct P3pSolutions<T> {
    /// The poses; only the first `len` are meaningful.
    pub poses: [Se3<T>; 4],
    /// Number of solutions.
    pub len: usize,
}

impl<T: Real> P3pSolutions<T> {
    /// The valid solutions.
    ///
    /// ```
    /// use pose_core::p3p::p3p;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, 0.3)).unwrap(), Vector3::new(0.0, 0.0, 5.0));
    /// let world = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.5)];
    /// let sols = p3p(&world, &world.map(|p| truth * p));
    /// assert!(sols.as_slice().iter().any(|s| s.rotation.angle_to(&truth.rotation) < 1e-9));
    /// ```
    pub fn as_slice(&self) -> &[Se3<T>] {
        &self.poses[..self.len]
    }
}

/// Real roots of `x^3 + a x^2 + b x + c` (one or three), returned with their count.
fn cubic_roots<T: Real>(a: T, b: T, c: T) -> ([T; 3], usize) {
    let three = T::lit(3.0);
    let q = (a * a - three * b) / T::lit(9.0);
    let r = (T::lit(2.0) * a * a * a - T::lit(9.0) * a * b + T::lit(27.0) * c) / T::lit(54.0);
    let shift = a / three;
    let q3 = q * q * q;
    if r * r < q3 {
        let th = (r / q3.fsqrt()).max(-T::one()).min(T::one()).acos();
        let m = T::lit(-2.0) * q.fsqrt();
        (
            [
                m * (th / three).cos() - shift,
                m * ((th + T::two_pi()) / three).cos() - shift,
                m * ((th - T::two_pi()) / three).cos() - shift,
            ],
            3,
        )
    } else {
        let big = -(r.signum()) * (r.abs() + (r * r - q3).fsqrt()).powf(T::one() / three);
        let small = if big == T::zero() { T::zero() } else { q / big };
        ([big + small - shift, T::zero(), T::zero()], 1)
    }
}

/// Real roots of `x^2 + b x + c`, numerically stable; `None` when complex.
fn quadratic_roots<T: Real>(b: T, c: T) -> Option<(T, T)> {
    let d = b * b - T::lit(4.0) * c;
    if d < T::zero() {
        return None;
    }
    let q = -T::lit(0.5) * (b + b.signum() * d.fsqrt());
    if q == T::zero() {
        return Some((T::zero(), T::zero()));
    }
    Some((q, c / q))
}

/// Eigen-decomposition of a symmetric 3x3 matrix with one zero eigenvalue: the two others
/// (`|l0| >= |l1|`) and their unit eigenvectors.
fn eig_known_zero<T: Real>(a: &Matrix3<T>) -> Option<(T, T, Vector3<T>, Vector3<T>)> {
    // The null vector: the longest of the rows' cross products.
    let (r0, r1, r2) = (a.row(0).transpose(), a.row(1).transpose(), a.row(2).transpose());
    let cands = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let mut n = cands[0];
    for c in &cands[1..] {
        if c.norm_squared() > n.norm_squared() {
            n = *c;
        }
    }
    let nn = n.norm();
    if !(nn > T::zero()) {
        return None;
    }
    let n = n / nn;
    // An orthonormal basis of the plane orthogonal to n.
    let helper = if n.x.abs() < T::lit(0.9) { Vector3::x() } else { Vector3::y() };
    let u1 = n.cross(&helper).normalize();
    let u2 = n.cross(&u1);
    let (b00, b01, b11) = ((a * u1).dot(&u1), (a * u1).dot(&u2), (a * u2).dot(&u2));
    // Closed-form 2x2 symmetric eigen-decomposition (a Jacobi rotation by the angle
    // `theta = atan2(b01, diff) / 2`), its cosine and sine from the half-angle formulas:
    // `atan2` and `sin_cos` were libm calls that evaluate in double, software floating point on
    // a Cortex-M4 (about 2,500 instructions a P3P there, issue 23). The larger of `c` and `|s|`
    // from its square root, the other from `b01 = 2 rad c s`, so that neither cancels.
    let half = T::lit(0.5);
    let mean = (b00 + b11) * half;
    let diff = (b00 - b11) * half;
    // `hypot` without libm: scaled by the larger magnitude (no overflow, no underflow).
    let big = diff.abs().max(b01.abs());
    let rad = if big > T::zero() {
        let (p, q) = (diff / big, b01 / big);
        big * (p * p + q * q).fsqrt()
    } else {
        T::zero()
    };
    let (l0, l1) = (mean + rad, mean - rad);
    let (c, s) = if !(rad > T::zero()) {
        (T::one(), T::zero())
    } else if diff >= T::zero() {
        // cos(theta) >= 1/sqrt(2).
        let c = ((rad + diff) / (T::lit(2.0) * rad)).fsqrt();
        (c, b01 / (T::lit(2.0) * rad * c))
    } else {
        // |sin(theta)| >= 1/sqrt(2), with the sign of b01 (atan2's: -0 gives -pi/2).
        let s = ((rad - diff) / (T::lit(2.0) * rad)).fsqrt();
        let s = if b01.is_sign_negative() { -s } else { s };
        (b01 / (T::lit(2.0) * rad * s), s)
    };
    let e0 = u1 * c + u2 * s;
    let e1 = u2 * c - u1 * s;
    if l0.abs() >= l1.abs() {
        Some((l0, l1, e0, e1))
    } else {
        Some((l1, l0, e1, e0))
    }
}

/// Newton steps on the three distance equations
/// `lambda_i^2 + lambda_j^2 + b_ij lambda_i lambda_j = a_ij` (`b_ij = -2 y_i . y_j`).
fn refine_depths<T: Real>(l: &mut Vector3<T>, a: [T; 3], b: [T; 3]) {
    let [a12, a13, a23] = a;
    let [b12, b13, b23] = b;
    for _ in 0..5 {
        let (l1, l2, l3) = (l.x, l.y, l.z);
        let r = Vector3::new(
            l1 * l1 + l2 * l2 + b12 * l1 * l2 - a12,
            l1 * l1 + l3 * l3 + b13 * l1 * l3 - a13,
            l2 * l2 + l3 * l3 + b23 * l2 * l3 - a23,
        );
        if r.amax() <= T::EPS * (a12 + a13 + a23) {
            break;
        }
        let two = T::lit(2.0);
        let j = Matrix3::new(
            two * l1 + b12 * l2,
            two * l2 + b12 * l1,
            T::zero(),
            two * l1 + b13 * l3,
            T::zero(),
            two * l3 + b13 * l1,
            T::zero(),
            two * l2 + b23 * l3,
            two * l3 + b23 * l2,
        );
        match j.try_inverse() {
            Some(ji) => {
                let step = ji * r;
                if !all_finite(step.as_slice()) {
                    break;
                }
                *l -= step;
            }
            None => break,
        }
    }
}

/// All poses `camera_from_world` that map `world[i]` onto the ray `bearing[i]` (a direction in
/// the camera frame, e.g. `[m; 1]` for a normalized image point `m`). See the module docs.
///
/// ```
/// use pose_core::p3p::p3p;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.2, -0.3, 0.1)).unwrap(), Vector3::new(0.1, -0.2, 5.0));
/// let world = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.2), Vector3::new(0.0, 1.0, -0.3)];
/// let rays = world.map(|x| truth * x);
/// let sols = p3p(&world, &rays);
/// assert!(sols.as_slice().iter().any(|s| s.rotation.angle_to(&truth.rotation) < 1e-12));
/// ```
pub fn p3p<T: Real>(world: &[Vector3<T>; 3], bearings: &[Vector3<T>; 3]) -> P3pSolutions<T> {
    let mut out = P3pSolutions { poses: [Se3::identity(); 4], len: 0 };
    if world.iter().chain(bearings.iter()).any(|v| !all_finite(v.as_slice())) {
        return out;
    }
    let mut y = [Vector3::zeros(); 3];
    for i in 0..3 {
        let n = bearings[i].norm();
        if !(n > T::zero()) {
            return out;
        }
        y[i] = bearings[i] / n;
    }
    // The world points scaled by a power of two into [2^-16, 2^16]: the quartic's coefficients
    // are products of up to six squared lengths, which overflow or underflow f32 for a scene in
    // units 1e9 or 1e-9 of its size (the degenerate-scene catalogue). A power of two scales
    // exactly, so ordinary scenes compute the very same numbers; the pose maps back exactly,
    // `R x / scale + t'` being `(R x + scale t') / scale`.
    let size = world.iter().fold(T::zero(), |m, x| m.max(x.amax()));
    if !(size > T::zero() && size.finite()) {
        return out;
    }
    let (step, mut scale) = (T::lit(65536.0), T::one());
    while size / scale > step {
        scale *= step;
    }
    while size / scale < T::one() / step {
        scale /= step;
    }
    let (x1, x2, x3) = (world[0] / scale, world[1] / scale, world[2] / scale);
    let (d12, d13, d23) = (x1 - x2, x1 - x3, x2 - x3);
    let (a12, a13, a23) = (d12.norm_squared(), d13.norm_squared(), d23.norm_squared());
    // Collinear or repeated world points: no unique pose.
    let area = d12.cross(&d13).norm_squared();
    if !(area > T::degeneracy_tolerance() * T::degeneracy_tolerance() * a12 * a13) {
        return out;
    }
    let two = T::lit(2.0);
    let (b12, b13, b23) = (-two * y[0].dot(&y[1]), -two * y[0].dot(&y[2]), -two * y[1].dot(&y[2]));
    // The cubic det(D1 + g D2) (coefficients from the paper, section 3).
    let half = T::lit(0.5);
    let (c31, c23, c12) = (-half * b13, -half * b23, -half * b12);
    let blob = c12 * c23 * c31 - T::one();
    let (s31, s23, s12) = (T::one() - c31 * c31, T::one() - c23 * c23, T::one() - c12 * c12);
    let p3 = a13 * (a23 * s31 - a13 * s23);
    let p2 = two * blob * a23 * a13 + a13 * (two * a12 + a13) * s23 + a23 * (a23 - a12) * s31;
    let p1 = a23 * (a13 - a23) * s12 - a12 * a12 * s23 - two * a12 * (blob * a23 + a13 * s23);
    let p0 = a12 * (a12 * s23 - a23 * s12);
    if !(p3.abs() > T::EPS * (p2.abs() + p1.abs() + p0.abs())) {
        return out;
    }
    let (roots, nroots) = cubic_roots(p2 / p3, p1 / p3, p0 / p3);
    let f = |g: T| ((g + p2 / p3) * g + p1 / p3) * g + p0 / p3;
    let df = |g: T| (T::lit(3.0) * g + two * p2 / p3) * g + p1 / p3;
    let mut g = roots[0];
    for &r in &roots[1..nroots] {
        if df(r).abs() > df(g).abs() {
            g = r;
        }
    }
    for _ in 0..3 {
        let d = df(g);
        if d == T::zero() {
            break;
        }
        let step = f(g) / d;
        if !step.finite() {
            break;
        }
        g -= step;
    }
    // The degenerate conic D0 = D1 + g D2.
    let a = Matrix3::new(
        a23 * (T::one() - g),
        a23 * b12 * half,
        -a23 * b13 * g * half,
        a23 * b12 * half,
        a23 - a12 + a13 * g,
        b23 * (a13 * g - a12) * half,
        -a23 * b13 * g * half,
        b23 * (a13 * g - a12) * half,
        g * (a13 - a23) - a12,
    );
    let Some((l0, l1, e0, e1)) = eig_known_zero(&a) else { return out };
    if l0 == T::zero() {
        return out;
    }
    let v = (-l1 / l0).max(T::zero()).fsqrt();
    let mut depths = [Vector3::zeros(); 4];
    let mut nd = 0;
    for s in [v, -v] {
        // The plane (e0 - s e1) . Lambda = 0, written lambda1 = w0 lambda2 + w1 lambda3.
        let p = e0 - e1 * s;
        if !(p.x.abs() > T::EPS) {
            continue;
        }
        let (w0, w1) = (-p.y / p.x, -p.z / p.x);
        // Substituted into the a12 and a13 equations: a quadratic in tau = lambda3 / lambda2.
        let den = (a13 - a12) * w1 * w1 - a12 * b13 * w1 - a12;
        if !(den.abs() > T::EPS) {
            continue;
        }
        let qb = (a13 * b12 * w1 - a12 * b13 * w0 - two * w0 * w1 * (a12 - a13)) / den;
        let qc = ((a13 - a12) * w0 * w0 + a13 * b12 * w0 + a13) / den;
        let Some((t1, t2)) = quadratic_roots(qb, qc) else { continue };
        for tau in [t1, t2] {
            if !(tau > T::zero()) {
                continue;
            }
            let d = a23 / (tau * (b23 + tau) + T::one());
            if !(d > T::zero()) {
                continue;
            }
            let l2 = d.fsqrt();
            let l3 = tau * l2;
            let l1 = w0 * l2 + w1 * l3;
            if l1 >= T::zero() && nd < 4 {
                depths[nd] = Vector3::new(l1, l2, l3);
                nd += 1;
            }
        }
    }
    // R = Y X^-1 with X = [d12, d13, d12 x d13] (world) and Y the same of the camera-frame
    // points: exact for exact depths; X^-1 is shared by all solutions.
    let xm = Matrix3::from_columns(&[d12, d13, d12.cross(&d13)]);
    let Some(xi) = xm.try_inverse() else { return out };
    for lam in depths.iter_mut().take(nd) {
        refine_depths(lam, [a12, a13, a23], [b12, b13, b23]);
        if !all_finite(lam.as_slice()) || !(lam.min() > T::zero()) {
            continue;
        }
        let cam = [y[0] * lam.x, y[1] * lam.y, y[2] * lam.z];
        let (e12, e13) = (cam[0] - cam[1], cam[0] - cam[2]);
        let ym = Matrix3::from_columns(&[e12, e13, e12.cross(&e13)]);
        let r = ym * xi;
        // Rounding leaves R a few ulp from orthonormal; the quaternion round trip makes it
        // exact, and a far-off R (spurious depths) is refused by the check below. Where the
        // product is ill-conditioned the Kabsch solution takes over.
        let ortho = (r.transpose() * r - Matrix3::identity()).amax();
        let rot = if ortho <= T::unit_tolerance() {
            Some(crate::Rotation::from(crate::UnitQuaternion::from_matrix_unchecked(&r)))
        } else {
            register_3d3d(&[x1, x2, x3], &cam, None).ok().map(|p| p.rotation)
        };
        if let Some(rot) = rot {
            let pose = Se3::new(rot, (cam[0] - rot * x1) * scale);
            // Reject depth triples that do not reproduce the triangle (spurious roots).
            let err = (0..3)
                .fold(T::zero(), |e, i| e.max((pose.transform_point(&world[i]) - cam[i] * scale).norm()));
            if err <= T::unit_tolerance() * (a12 + a13 + a23).fsqrt() * scale && out.len < 4 {
                out.poses[out.len] = pose;
                out.len += 1;
            }
        }
    }
    out
}
