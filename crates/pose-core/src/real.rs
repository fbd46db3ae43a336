//! The scalar trait: `f32` and `f64`, with the tolerances that each type can honour.
//!
//! Every tolerance in pose-core is derived here from the type's machine epsilon, so that
//! f32 code never tests against an f64 number such as `1e-12`.

use core::fmt::{Debug, Display};
use nalgebra::RealField;

/// A floating-point scalar: implemented for `f32` and `f64` only.
///
/// ```
/// use pose_core::Real;
/// assert!(f32::EPS > f64::EPS as f32);
/// assert!(<f64 as Real>::taylor_threshold() < <f32 as Real>::taylor_threshold() as f64);
/// ```
pub trait Real: RealField + Copy + Default + Debug + Display + PartialOrd + 'static {
    /// Machine epsilon (the gap between 1 and the next representable number).
    const EPS: Self;
    /// `"f32"` or `"f64"`.
    const NAME: &'static str;

    /// Converts an `f64` constant (a literal, a coefficient) to this type.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(f32::lit(0.1), 0.1f32);
    /// ```
    fn lit(x: f64) -> Self;
    /// Converts to `f64` (for reports and errors; never used inside the maths).
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(0.5f32.to_f64(), 0.5);
    /// ```
    fn to_f64(self) -> f64;
    /// `true` when the value is neither NaN nor infinite.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert!(1.0f64.finite() && !f64::NAN.finite() && !f32::INFINITY.finite());
    /// ```
    fn finite(self) -> bool;
    /// Converts a count (exact below 2^24 in f32). Unlike `lit(n as f64)` it never goes
    /// through `f64`, which on a Cortex-M4F is a software routine.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(f32::from_count(100), 100.0);
    /// ```
    fn from_count(n: usize) -> Self;
    /// Truncates toward zero to a count, saturating (negative and NaN give 0), without an
    /// `f64` step.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!((7.9f32.to_count(), (-1.0f64).to_count(), f64::NAN.to_count()), (7, 0, 0));
    /// ```
    fn to_count(self) -> usize;
    /// The square root, correctly rounded like `sqrt` (the two are bit-identical). On 32-bit
    /// ARM with a hardware FPU (`eabihf`: Cortex-M4F, M7) it is f32's `vsqrt.f32` instruction;
    /// `sqrt` there is libm's software loop, 76 instructions per call and a quarter of the
    /// whole solve at N = 20 (BENCHMARKS.md, ARM). Elsewhere it is `sqrt`.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(2.0f32.fsqrt(), 2.0f32.sqrt());
    /// assert_eq!(2.0f64.fsqrt(), 2.0f64.sqrt());
    /// ```
    fn fsqrt(self) -> Self {
        self.sqrt()
    }
    /// Uniform in `[0, 1)` from 64 random bits, with the type's full mantissa, computed in
    /// the type itself (no `f64` step in f32).
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(f64::unit_from_bits(1 << 63), 0.5);
    /// assert!(f32::unit_from_bits(u64::MAX) < 1.0);
    /// ```
    fn unit_from_bits(bits: u64) -> Self;

    /// Below this angle the trigonometric coefficients of exp, log and their Jacobians are
    /// evaluated by their Taylor series (kept to the `theta^8` term). `eps^(1/8)`: the first
    /// neglected term is then `O(eps^(5/4))`, far below one ulp, while the closed forms
    /// above it lose at most `eps / theta^2 = eps^(3/4)` relative to cancellation, on
    /// coefficients that are multiplied by `theta^2` (so an absolute error of about `eps`).
    ///
    /// ```
    /// use pose_core::Real;
    /// assert!((<f64 as Real>::taylor_threshold() - 2f64.powf(-6.5)).abs() < 1e-17); // eps^(1/8)
    /// ```
    fn taylor_threshold() -> Self {
        Self::EPS.powf(Self::lit(0.125))
    }

    /// How far a user's quaternion norm, axis norm or `R^T R` may be from unit/identity
    /// and still be accepted (then normalised): `eps^(1/3)`, 6e-6 in f64 and 5e-3 in f32.
    /// It accepts values printed with 6 significant digits; it rejects vectors that were
    /// never normalised.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert!(<f32 as Real>::unit_tolerance() > 1e-3 && <f64 as Real>::unit_tolerance() < 1e-5);
    /// ```
    fn unit_tolerance() -> Self {
        Self::EPS.powf(Self::lit(1.0 / 3.0))
    }

    /// Relative size below which a singular value or a spread counts as zero when deciding
    /// that input is degenerate (coplanar, collinear, a rank-deficient linear system):
    /// `sqrt(eps)`, 1.5e-8 in f64 and 3.5e-4 in f32. A ratio of eigenvalues of a covariance
    /// below it means a thickness below `eps^(1/4)` of the extent.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(<f64 as Real>::degeneracy_tolerance(), f64::EPSILON.sqrt());
    /// ```
    fn degeneracy_tolerance() -> Self {
        Self::EPS.fsqrt()
    }

    /// Distance of the middle Euler angle from its singular value (+-pi/2 for Tait-Bryan
    /// sequences, 0 or pi for proper Euler sequences) under which a decomposition reports
    /// gimbal lock: scipy's 1e-7 rad in f64, and 16 ulp (1.9e-6) in f32, which cannot
    /// resolve 1e-7 rad near pi/2.
    ///
    /// ```
    /// use pose_core::Real;
    /// assert_eq!(<f64 as Real>::gimbal_tolerance(), 1e-7); // scipy's
    /// ```
    fn gimbal_tolerance() -> Self;

    /// `f` on `len` numbers of scratch whose contents are unspecified (the solver's workspace,
    /// which it writes before it reads, as it does a caller's). This default allocates; f32
    /// and f64 with `std` reuse a buffer kept per thread: two fresh allocations of a few
    /// hundred kilobytes per solve made glibc's heap shrink and grow again every call, about
    /// 60 page faults and twice the time of a solve at N = 10,000.
    #[doc(hidden)]
    #[cfg(feature = "alloc")]
    fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [Self]) -> R) -> R {
        f(&mut alloc::vec![Self::zero(); len])
    }
}

/// The most numbers a thread's scratch keeps between calls (8 MB of f64).
#[cfg(feature = "std")]
const SCRATCH_KEEP: usize = 1 << 20;

/// The buffers a thread keeps: one per level of nesting (a solve whose fallback solves again),
/// at most [`SCRATCH_LEVELS`].
#[cfg(feature = "std")]
type Scratch<T> = core::cell::Cell<alloc::vec::Vec<alloc::vec::Vec<T>>>;

/// The most buffers a thread keeps (the pixel path nests two: the solve's columns and the
/// refinement's workspace; a nested call that found none would allocate, and free, its own
/// every call, which is what the buffers are for).
#[cfg(feature = "std")]
const SCRATCH_LEVELS: usize = 4;

/// [`Real::with_scratch`] through a thread's buffers: one is taken off its stack for the call
/// and put back after it (a call nested in `f` takes the next; one after a panic in `f` finds
/// one fewer and allocates its own).
#[cfg(feature = "std")]
fn scratch_in<T: Copy + Default + 'static, R>(
    key: &'static std::thread::LocalKey<Scratch<T>>,
    len: usize,
    f: impl FnOnce(&mut [T]) -> R,
) -> R {
    let mut buf = key
        .try_with(|c| {
            let mut stack = c.take();
            let b = stack.pop();
            c.set(stack);
            b
        })
        .ok()
        .flatten()
        .unwrap_or_default();
    if buf.len() < len {
        buf.resize(len, T::default());
    }
    let r = f(&mut buf[..len]);
    if buf.len() <= SCRATCH_KEEP {
        let _ = key.try_with(|c| {
            let mut stack = c.take();
            if stack.len() < SCRATCH_LEVELS {
                stack.push(buf);
            }
            c.set(stack);
        });
    }
    r
}

impl Real for f64 {
    const EPS: Self = f64::EPSILON;
    #[cfg(feature = "std")]
    fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [Self]) -> R) -> R {
        std::thread_local! {
            static SCRATCH: Scratch<f64> = const { core::cell::Cell::new(alloc::vec::Vec::new()) };
        }
        scratch_in(&SCRATCH, len, f)
    }
    const NAME: &'static str = "f64";
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline(always)]
    fn from_count(n: usize) -> Self {
        n as f64
    }
    #[inline(always)]
    fn to_count(self) -> usize {
        self as usize
    }
    #[inline(always)]
    fn unit_from_bits(bits: u64) -> Self {
        (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    // The tolerances as constants: `powf` is a library call that the compiler does not fold,
    // and `taylor_threshold` sits on the path of every exp/log (the `real_constants` test
    // checks these against the formulas of the trait's defaults).
    #[inline(always)]
    fn taylor_threshold() -> Self {
        0.011_048_543_456_039_806
    }
    #[inline(always)]
    fn unit_tolerance() -> Self {
        6.055_454_452_393_343e-6
    }
    #[inline(always)]
    fn degeneracy_tolerance() -> Self {
        1.490_116_119_384_765_6e-8
    }
    fn gimbal_tolerance() -> Self {
        1e-7
    }
}

impl Real for f32 {
    const EPS: Self = f32::EPSILON;
    #[cfg(feature = "std")]
    fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [Self]) -> R) -> R {
        std::thread_local! {
            static SCRATCH: Scratch<f32> = const { core::cell::Cell::new(alloc::vec::Vec::new()) };
        }
        scratch_in(&SCRATCH, len, f)
    }
    const NAME: &'static str = "f32";
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    #[inline(always)]
    fn from_count(n: usize) -> Self {
        n as f32
    }
    #[inline(always)]
    fn to_count(self) -> usize {
        self as usize
    }
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    #[inline(always)]
    fn fsqrt(self) -> Self {
        arm::vsqrt(self)
    }
    #[inline(always)]
    fn unit_from_bits(bits: u64) -> Self {
        // The top 24 bits; a u32 converts with one instruction on an M4F.
        ((bits >> 40) as u32) as f32 * (1.0 / (1u32 << 24) as f32)
    }
    #[inline(always)]
    fn taylor_threshold() -> Self {
        0.136_313_47
    }
    #[inline(always)]
    fn unit_tolerance() -> Self {
        0.004_921_566_6
    }
    #[inline(always)]
    fn degeneracy_tolerance() -> Self {
        3.452_669_8e-4
    }
    fn gimbal_tolerance() -> Self {
        16.0 * f32::EPSILON
    }
}

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[allow(unsafe_code)]
mod arm {
    /// `vsqrt.f32` (VFPv2 and later; every `eabihf` target has it). The one `unsafe` of
    /// pose-core: stable Rust offers no hardware square root without std (`core_float_math` is
    /// unstable) and does not expose the VFP register class on these targets, so the value
    /// passes through `s0`, saved and restored around the instruction.
    #[inline(always)]
    pub(super) fn vsqrt(x: f32) -> f32 {
        let bits: u32;
        // SAFETY: touches only s0 (saved on the stack and restored) and the two core
        // registers given; reads and writes no memory Rust can see; sets no condition flags.
        unsafe {
            core::arch::asm!(
                "vpush {{s0}}",
                "vmov s0, {x}",
                "vsqrt.f32 s0, s0",
                "vmov {r}, s0",
                "vpop {{s0}}",
                x = in(reg) x.to_bits(),
                r = lateout(reg) bits,
                options(pure, nomem, preserves_flags),
            );
        }
        f32::from_bits(bits)
    }
}

/// `true` when every entry of the slice is finite.
pub(crate) fn all_finite<T: Real>(xs: &[T]) -> bool {
    xs.iter().all(|x| x.finite())
}

/// Whether every coordinate of every vector is finite: one pass without an early exit, four
/// independent sums of `0 x` (0 for finite x, NaN for infinities and NaN), for the checks
/// over every point of a large problem (per point with an early exit, the checks of one solve
/// cost as much as one of its passes at N = 10,000).
pub(crate) fn all_finite_vectors<T: Real, const D: usize>(v: &[nalgebra::SVector<T, D>]) -> bool {
    let mut acc = [T::zero(); 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, p) in acc.iter_mut().zip(c) {
            for x in p.iter() {
                *a += T::zero() * *x;
            }
        }
    }
    for p in rest {
        for x in p.iter() {
            acc[0] += T::zero() * *x;
        }
    }
    acc.iter().all(|a| *a == T::zero())
}

/// Weights (optional; all 1 when absent) for `n` items: as many, finite, `>= 0`, not all zero.
/// Returns the largest weight (1 when absent): the means and Wahba's problem divide by it, since
/// their answers do not change when every weight is scaled and products of weights near the
/// type's range would overflow or underflow.
pub(crate) fn check_weights<T: Real>(weights: Option<&[T]>, n: usize) -> crate::Result<T> {
    let Some(w) = weights else { return Ok(T::one()) };
    if w.len() != n {
        return Err(crate::Error::LengthMismatch { expected: n, got: w.len() });
    }
    let largest = largest_weight(w.iter().copied())?;
    if !(largest > T::zero()) {
        return Err(crate::Error::InvalidArgument { what: "weights", reason: "must not all be zero" });
    }
    Ok(largest)
}

/// The largest of `weights` (0 for none), each of which must be finite and `>= 0`.
pub(crate) fn largest_weight<T: Real>(mut weights: impl Iterator<Item = T>) -> crate::Result<T> {
    weights.try_fold(T::zero(), |m, x| {
        if x.finite() && x >= T::zero() {
            Ok(m.max(x))
        } else {
            Err(crate::Error::InvalidArgument { what: "weights", reason: "must be finite and >= 0" })
        }
    })
}

#[cfg(test)]
mod tests {
    use super::Real;

    /// The constants of both impls are the trait's formulas, to the type's rounding.
    fn constants<T: Real>() {
        let close = |a: T, b: T| (a - b).abs() <= T::lit(4.0) * T::EPS * b.abs();
        assert!(close(T::taylor_threshold(), T::EPS.powf(T::lit(0.125))));
        assert!(close(T::unit_tolerance(), T::EPS.powf(T::lit(1.0 / 3.0))));
        assert!(close(T::degeneracy_tolerance(), T::EPS.fsqrt()));
        assert_eq!(T::from_count(1 << 20), T::lit((1u64 << 20) as f64));
        assert_eq!(T::lit(7.9).to_count(), 7);
        assert_eq!(T::lit(-3.0).to_count(), 0);
        assert_eq!(T::lit(f64::NAN).to_count(), 0);
        assert_eq!(T::unit_from_bits(0), T::zero());
        assert!(T::unit_from_bits(u64::MAX) < T::one());
        assert_eq!(T::unit_from_bits(1 << 63), T::lit(0.5));
    }

    #[test]
    fn real_constants() {
        constants::<f32>();
        constants::<f64>();
    }

    /// A call nested in another's scratch gets a buffer of its own (the outer's contents stay
    /// as written), each of the asked length, in both types; a buffer's earlier contents are
    /// unspecified, so each call writes before it reads.
    #[cfg(feature = "alloc")]
    fn scratch_nests_without_sharing_for<T: Real>() {
        for round in 0..3 {
            let n = 1000 + 10 * round;
            T::with_scratch(n, |outer| {
                assert_eq!(outer.len(), n);
                outer.fill(T::one());
                T::with_scratch(7, |inner| {
                    assert_eq!(inner.len(), 7);
                    inner.fill(T::zero());
                    T::with_scratch(3 * n, |deeper| {
                        assert_eq!(deeper.len(), 3 * n);
                        deeper.fill(T::lit(2.0));
                    });
                    assert!(inner.iter().all(|x| *x == T::zero()));
                });
                assert!(outer.iter().all(|x| *x == T::one()), "{} round {round}", T::NAME);
            });
        }
    }

    #[test]
    #[cfg(feature = "alloc")]
    fn scratch_nests_without_sharing() {
        scratch_nests_without_sharing_for::<f32>();
        scratch_nests_without_sharing_for::<f64>();
    }
}
