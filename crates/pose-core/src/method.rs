//! The pose methods by name: the one registry that the Python wheel, the CLI and the firmware
//! read (names, which targets each method takes, how few points it needs, the solver options it
//! runs with). No face keeps a list of its own (docs/contracts.md, "Methods").
//!
//! A method is a closed form (`dlt`, `posit`, `posit-coplanar`, `p3p`, `epnp`), one of the
//! patent's iterations (`gn`, `lm`: updated Jacobian; `gn-fixed` fig. 6, `gn-fixed-pinv`
//! fig. 7, `lm-fixed` fig. 8, `lm-fixed-eigen` fig. 10), or `auto`, the default solver
//! ([`Options::default`]). The iterative ones start from the patent's linear `T1` on non-planar
//! points and from IPPE on planar ones ([`crate::solve`]).

use crate::dlt::DLT_MIN_POINTS;
use crate::epnp::EPNP_MIN_POINTS;
use crate::planar::PLANAR_MIN_POINTS;
use crate::refine::{Algorithm, JacobianStrategy, Options, Polish};
use crate::{Error, Real, Result};

/// A pose method.
///
/// ```
/// use pose_core::method::Method;
/// let m: Method = "gn-fixed".parse().unwrap();
/// assert_eq!(m, Method::GnFixed);
/// assert_eq!(m.name(), "gn-fixed");
/// assert!(m.is_iterative() && Method::Auto.is_iterative() && !Method::Epnp.is_iterative());
/// assert!("sqpnp".parse::<Method>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The patent's linear pose (calibrated DLT); non-planar points.
    Dlt,
    /// POSIT (DeMenthon and Davis); non-planar points.
    Posit,
    /// Coplanar POSIT (Oberkampf, DeMenthon and Davis), the better of its two poses; planar points.
    PositCoplanar,
    /// P3P on the first three points, the solution that best fits all of them.
    P3p,
    /// EPnP (Lepetit, Moreno-Noguer and Fua).
    Epnp,
    /// Gauss-Newton, Jacobian updated every iteration.
    Gn,
    /// Levenberg-Marquardt, Jacobian updated every iteration.
    Lm,
    /// Gauss-Newton with the Jacobian computed once (patent fig. 6).
    GnFixed,
    /// Gauss-Newton with the fixed Jacobian's pseudo-inverse stored (patent fig. 7).
    GnFixedPinv,
    /// Levenberg-Marquardt with the Jacobian computed once (patent fig. 8).
    LmFixed,
    /// Levenberg-Marquardt on the fixed Jacobian's eigen-decomposition (patent fig. 10).
    LmFixedEigen,
    /// The default: the fixed-Jacobian solver, polished when needed (f32, and under 30 points),
    /// else Gauss-Newton on the updated Jacobian to the optimum, on a subset finished over every
    /// point from 512 points; planar targets via IPPE.
    Auto,
}

/// Which point sets a method takes.
///
/// ```
/// use pose_core::method::{Method, Structure};
/// assert_eq!(Method::Dlt.structure(), Structure::NonPlanar);
/// assert_eq!(Method::PositCoplanar.structure(), Structure::Planar);
/// assert!(Method::Auto.structure().accepts(true) && Method::Auto.structure().accepts(false));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Structure {
    /// Points that span 3D (not all on one plane).
    NonPlanar,
    /// Points on one plane (a marker, a board).
    Planar,
    /// Either.
    Both,
}

impl Structure {
    /// Whether a point set (`planar` or not) suits the method.
    ///
    /// ```
    /// use pose_core::method::Structure;
    /// assert!(!Structure::Planar.accepts(false));
    /// ```
    pub const fn accepts(self, planar: bool) -> bool {
        match self {
            Structure::NonPlanar => !planar,
            Structure::Planar => planar,
            Structure::Both => true,
        }
    }
}

impl Method {
    /// Every method, in the contract's order (the order of `posekit.METHODS` and of
    /// `pose solve --help`).
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert_eq!(Method::ALL.len(), 12);
    /// assert!(Method::ALL.iter().all(|m| m.name().parse::<Method>() == Ok(*m)));
    /// ```
    pub const ALL: [Method; 12] = [
        Method::Dlt,
        Method::Posit,
        Method::PositCoplanar,
        Method::P3p,
        Method::Epnp,
        Method::Gn,
        Method::Lm,
        Method::GnFixed,
        Method::GnFixedPinv,
        Method::LmFixed,
        Method::LmFixedEigen,
        Method::Auto,
    ];

    /// The contract name.
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert_eq!(Method::LmFixedEigen.name(), "lm-fixed-eigen");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Method::Dlt => "dlt",
            Method::Posit => "posit",
            Method::PositCoplanar => "posit-coplanar",
            Method::P3p => "p3p",
            Method::Epnp => "epnp",
            Method::Gn => "gn",
            Method::Lm => "lm",
            Method::GnFixed => "gn-fixed",
            Method::GnFixedPinv => "gn-fixed-pinv",
            Method::LmFixed => "lm-fixed",
            Method::LmFixedEigen => "lm-fixed-eigen",
            Method::Auto => "auto",
        }
    }

    /// Parses a contract name; the error lists them.
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert_eq!(Method::parse("epnp").unwrap(), Method::Epnp);
    /// assert!(Method::parse("EPNP").is_err()); // names are lower case
    /// ```
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|m| m.name() == name).ok_or(Error::InvalidArgument {
            what: "method",
            reason: "expected one of dlt, posit, posit-coplanar, p3p, epnp, gn, lm, gn-fixed, \
                     gn-fixed-pinv, lm-fixed, lm-fixed-eigen, auto",
        })
    }

    /// One line on what the method is (the CLI's `--method` help).
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert!(Method::GnFixed.summary().contains("fig. 6"));
    /// ```
    pub const fn summary(self) -> &'static str {
        match self {
            Method::Dlt => "the patent's linear pose (calibrated DLT); non-planar points, N >= 6",
            Method::Posit => "POSIT; non-planar points",
            Method::PositCoplanar => "coplanar POSIT, the better of its two poses; planar points",
            Method::P3p => "P3P on the first three points, the solution that fits all best",
            Method::Epnp => "EPnP",
            Method::Gn => "Gauss-Newton, Jacobian updated",
            Method::Lm => "Levenberg-Marquardt, Jacobian updated",
            Method::GnFixed => "Gauss-Newton, Jacobian computed once (patent fig. 6)",
            Method::GnFixedPinv => "Gauss-Newton, the fixed Jacobian's pseudo-inverse (patent fig. 7)",
            Method::LmFixed => "Levenberg-Marquardt, Jacobian computed once (patent fig. 8)",
            Method::LmFixedEigen => {
                "Levenberg-Marquardt on the fixed Jacobian's eigenvectors (patent fig. 10)"
            }
            Method::Auto => {
                "the default solver: fixed Jacobian (f32, under 30 points) or updated Gauss-Newton, on a subset from 512 points; IPPE start on planar targets"
            }
        }
    }

    /// Whether the method iterates the patent's solver (and so can refine a given pose).
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert!(Method::Lm.is_iterative() && !Method::P3p.is_iterative());
    /// ```
    pub const fn is_iterative(self) -> bool {
        !matches!(self, Method::Dlt | Method::Posit | Method::PositCoplanar | Method::P3p | Method::Epnp)
    }

    /// Which point sets the method takes.
    ///
    /// ```
    /// use pose_core::method::{Method, Structure};
    /// assert_eq!(Method::Epnp.structure(), Structure::Both);
    /// ```
    pub const fn structure(self) -> Structure {
        match self {
            Method::Dlt | Method::Posit => Structure::NonPlanar,
            Method::PositCoplanar => Structure::Planar,
            _ => Structure::Both,
        }
    }

    /// The fewest points the method takes (P3P: three fix up to four poses, a fourth picks one).
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert_eq!(Method::Dlt.min_points(), 6);
    /// assert_eq!(Method::Auto.min_points(), 4);
    /// ```
    pub const fn min_points(self) -> usize {
        match self {
            Method::Dlt => DLT_MIN_POINTS,
            Method::Epnp => EPNP_MIN_POINTS,
            Method::PositCoplanar => PLANAR_MIN_POINTS,
            _ => 4,
        }
    }

    /// The solver options the method runs with, the rest taken from `base` (loss, iteration
    /// limit, acceptance test, tolerances): a named patent iteration sets its algorithm and
    /// Jacobian strategy and runs as the patent states it (never polished, over every point);
    /// `auto` and the closed forms (whose result the solver does not refine) return `base`.
    ///
    /// ```
    /// use pose_core::method::Method;
    /// use pose_core::refine::{Algorithm, JacobianStrategy, Options, Polish};
    /// let mut base = Options::<f64>::default();
    /// base.max_iterations = 7;
    /// let o = Method::LmFixed.options(&base);
    /// assert_eq!((o.algorithm, o.jacobian, o.polish), (Algorithm::LevenbergMarquardt, JacobianStrategy::Fixed, Polish::Never));
    /// assert_eq!(o.max_iterations, 7);
    /// assert_eq!(Method::Auto.options(&base), base);
    /// ```
    pub fn options<T: Real>(self, base: &Options<T>) -> Options<T> {
        let (algorithm, jacobian) = match self {
            Method::Gn => (Algorithm::GaussNewton, JacobianStrategy::Updated),
            Method::Lm => (Algorithm::LevenbergMarquardt, JacobianStrategy::Updated),
            Method::GnFixed => (Algorithm::GaussNewton, JacobianStrategy::Fixed),
            Method::GnFixedPinv => (Algorithm::GaussNewton, JacobianStrategy::FixedPseudoInverse),
            Method::LmFixed => (Algorithm::LevenbergMarquardt, JacobianStrategy::Fixed),
            Method::LmFixedEigen => (Algorithm::LevenbergMarquardt, JacobianStrategy::FixedEigen),
            _ => return *base,
        };
        Options { algorithm, jacobian, polish: Polish::Never, subset_points: 0, ..*base }
    }

    /// The options that refine a given pose with this method: [`Method::options`] for an
    /// iterative method, an error for a closed form (it solves from scratch; OpenCV's
    /// `useExtrinsicGuess` is likewise only for the iterative solver).
    ///
    /// ```
    /// use pose_core::method::Method;
    /// use pose_core::refine::Options;
    /// assert!(Method::Gn.refinement_options(&Options::<f64>::default()).is_ok());
    /// assert!(Method::Epnp.refinement_options(&Options::<f64>::default()).is_err());
    /// ```
    pub fn refinement_options<T: Real>(self, base: &Options<T>) -> Result<Options<T>> {
        if self.is_iterative() {
            Ok(self.options(base))
        } else {
            Err(Error::InvalidArgument {
                what: "method",
                reason: "a given pose is refined by an iterative method (gn, lm, gn-fixed, gn-fixed-pinv, \
                         lm-fixed, lm-fixed-eigen, auto), not a closed form",
            })
        }
    }

    /// Whether this method may be named with RANSAC ([`crate::ransac::solve_pnp_ransac`]), which
    /// samples with P3P and refines the consensus with the default solver: `p3p` (the sampler,
    /// OpenCV's habit) and `auto` (the default) are accepted, any other is an error.
    ///
    /// ```
    /// use pose_core::method::Method;
    /// assert!(Method::P3p.check_ransac().is_ok() && Method::Auto.check_ransac().is_ok());
    /// assert!(Method::Epnp.check_ransac().is_err());
    /// ```
    pub fn check_ransac(self) -> Result<()> {
        match self {
            Method::P3p | Method::Auto => Ok(()),
            _ => Err(Error::InvalidArgument {
                what: "method",
                reason:
                    "RANSAC samples with p3p and refines with the default solver: only p3p or auto applies",
            }),
        }
    }
}

impl core::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Method::parse(s)
    }
}

impl core::fmt::Display for Method {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips_and_is_unique() {
        for (i, m) in Method::ALL.iter().enumerate() {
            assert_eq!(Method::parse(m.name()).unwrap(), *m);
            assert!(Method::ALL[..i].iter().all(|o| o.name() != m.name()));
        }
    }

    /// The error messages spell the lists out (they are `&'static str`); they must name every
    /// method the registry has, and `refinement_options`' only the iterative ones.
    #[test]
    fn error_messages_list_the_registry() {
        let Err(Error::InvalidArgument { reason, .. }) = Method::parse("x") else { panic!() };
        let listed = reason.trim_start_matches("expected one of ").split(", ").map(str::trim);
        assert!(listed.eq(Method::ALL.iter().map(|m| m.name())), "{reason}");
        let Err(Error::InvalidArgument { reason, .. }) =
            Method::Epnp.refinement_options(&Options::<f64>::default())
        else {
            panic!()
        };
        let inner = &reason[reason.find('(').unwrap() + 1..reason.find(')').unwrap()];
        let iterative = Method::ALL.iter().filter(|m| m.is_iterative()).map(|m| m.name());
        assert!(inner.split(", ").map(str::trim).eq(iterative), "{reason}");
    }

    #[test]
    fn named_iterations_run_as_the_patent_states_them() {
        let base = Options::<f32> { max_iterations: 3, ..Options::default() };
        for m in Method::ALL.iter().filter(|m| m.is_iterative() && **m != Method::Auto) {
            let o = m.options(&base);
            assert_eq!((o.polish, o.subset_points, o.max_iterations), (Polish::Never, 0, 3), "{m}");
        }
    }
}
