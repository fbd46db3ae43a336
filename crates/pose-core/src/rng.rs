//! A seeded, deterministic random generator of our own, `no_std`: xoshiro256** (Blackman &
//! Vigna, 2018) seeded through SplitMix64. RANSAC, random rotations and the tests draw from
//! it, so the same input and seed always give the same answer on every target.

use crate::{Real, Rotation};

/// xoshiro256** seeded by SplitMix64.
///
/// ```
/// use pose_core::rng::Rng;
/// let (mut a, mut b) = (Rng::new(7), Rng::new(7));
/// assert_eq!(a.next_u64(), b.next_u64());
/// let u: f64 = a.uniform();
/// assert!((0.0..1.0).contains(&u));
/// assert!(a.below(10) < 10);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator from a seed (any value, zero included).
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let (mut a, mut b) = (Rng::new(42), Rng::new(42));
    /// assert_eq!(a.next_u64(), b.next_u64()); // the same seed, the same sequence
    /// ```
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Self { s: [next(), next(), next(), next()] }
    }

    /// 64 random bits.
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let mut r = Rng::new(0);
    /// assert_ne!(r.next_u64(), r.next_u64());
    /// ```
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)`, with the type's full mantissa (53 bits in f64, 24 in f32).
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let mut r = Rng::new(1);
    /// assert!((0..1000).map(|_| r.uniform::<f32>()).all(|x| (0.0..1.0).contains(&x)));
    /// ```
    pub fn uniform<T: Real>(&mut self) -> T {
        T::unit_from_bits(self.next_u64())
    }

    /// Uniform in `[lo, hi)`.
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let x: f64 = Rng::new(1).range(-2.0, 3.0);
    /// assert!((-2.0..3.0).contains(&x));
    /// ```
    pub fn range<T: Real>(&mut self, lo: T, hi: T) -> T {
        lo + (hi - lo) * self.uniform::<T>()
    }

    /// A standard normal number (Box-Muller).
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let mut r = Rng::new(3);
    /// let xs: Vec<f64> = (0..20000).map(|_| r.normal()).collect();
    /// let mean = xs.iter().sum::<f64>() / 20000.0;
    /// let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 20000.0;
    /// assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05); // 4 standard errors
    /// ```
    pub fn normal<T: Real>(&mut self) -> T {
        // 1 - u is in (0, 1], so the logarithm is finite.
        let u1 = T::one() - self.uniform::<T>();
        let u2 = self.uniform::<T>();
        (T::lit(-2.0) * u1.ln()).fsqrt() * (T::two_pi() * u2).cos()
    }

    /// Uniform integer in `[0, n)` (Lemire's multiply-shift with rejection); 0 when `n = 0`.
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// let mut r = Rng::new(4);
    /// assert!((0..1000).all(|_| r.below(7) < 7));
    /// assert_eq!(r.below(0), 0);
    /// ```
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            return 0;
        }
        let n = n as u64;
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            let low = m as u64;
            if low >= n.wrapping_neg() % n {
                return (m >> 64) as usize;
            }
        }
    }

    /// A uniformly distributed rotation (Shoemake; see [`Rotation::from_uniform`]).
    ///
    /// ```
    /// use pose_core::rng::Rng;
    /// use pose_core::Rotation;
    /// let r: Rotation<f64> = Rng::new(5).rotation();
    /// assert!((r.matrix().determinant() - 1.0).abs() < 1e-14);
    /// ```
    pub fn rotation<T: Real>(&mut self) -> Rotation<T> {
        let (a, b, c) = (self.uniform(), self.uniform(), self.uniform());
        Rotation::from_uniform(a, b, c)
    }
}
