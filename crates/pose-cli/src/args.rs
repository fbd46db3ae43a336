//! The core's registries as clap values: `--method` takes the core's [`Method`]s and
//! `--dist-model` its [`DistortionModel`]s, with their names (and summaries) from the core, so
//! the CLI keeps no list of its own.

use pose_core::camera::DistortionModel;
use pose_core::method::Method;

/// A clap `ValueEnum` over a core type that has `ALL` and `name()` (a foreign trait cannot be
/// implemented on a foreign type, hence the newtype); `help` gives each value's help line.
macro_rules! core_value_enum {
    ($(#[$doc:meta])* $arg:ident($core:ty), $all:expr, $help:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $arg(pub $core);

        impl $arg {
            const VARIANTS: [$arg; $all.len()] = {
                let mut a = [$arg($all[0]); $all.len()];
                let mut i = 0;
                while i < a.len() {
                    a[i] = $arg($all[i]);
                    i += 1;
                }
                a
            };
        }

        impl clap::ValueEnum for $arg {
            fn value_variants<'a>() -> &'a [Self] {
                &Self::VARIANTS
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let help: fn($core) -> Option<&'static str> = $help;
                let v = clap::builder::PossibleValue::new(self.0.name());
                Some(match help(self.0) {
                    Some(h) => v.help(h),
                    None => v,
                })
            }
        }

        impl std::fmt::Display for $arg {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.0.name())
            }
        }
    };
}

core_value_enum!(
    /// `--method`.
    MethodArg(Method),
    Method::ALL,
    |m| Some(m.summary())
);

core_value_enum!(
    /// `--dist-model`.
    DistortionModelArg(DistortionModel),
    DistortionModel::ALL,
    |_| None
);

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn every_core_method_is_a_value_under_its_core_name() {
        let names: Vec<String> = MethodArg::value_variants()
            .iter()
            .map(|v| v.to_possible_value().unwrap().get_name().into())
            .collect();
        let core: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names, core);
        assert_eq!(MethodArg::from_str("lm-fixed", false).unwrap(), MethodArg(Method::LmFixed));
    }
}
