//! The fit keys of `[path]` (plan) and `[sections]` (scan), declared once (`fit_table!`) and
//! parsed by one function into a [`FitSpec`]: `fit`, `degree`, `axis`, `noise_mm`,
//! `smoothing`, `outlier_threshold`, `max_rejected_fraction`, `closed`.

use nalgebra::Vector3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::checks::vec3;
use super::error::{ConfigError, KeyErrors};
use crate::path::{outliers, FitKind, FitSpec, OutlierRule, Smoothing};
use crate::quote::quoted;

/// Declares a config table that holds the fit keys between keys of its own: `fit`, `degree`,
/// `axis`, `noise_mm`, `smoothing`, `outlier_threshold`, `max_rejected_fraction`, `closed`,
/// written once here, in place of the `..fit_keys,` line; `fit_keys()` lends them to
/// [`FitKeys::spec`], whose errors name them `<table>.<key>`, the table as `in "path"` or
/// `in "sections"` says.
///
/// A macro rather than `#[serde(flatten)]`, which does not combine with
/// `deny_unknown_fields`: the derives and `serde` attributes are the caller's, and the keys
/// keep the order serde lists them in ("expected one of ...").
macro_rules! fit_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident in $table:literal {
            $($(#[$before_meta:meta])* pub $before:ident: $before_ty:ty,)*
            ..fit_keys,
            $($(#[$after_meta:meta])* pub $after:ident: $after_ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $($(#[$before_meta])* pub $before: $before_ty,)*
            /// "polynomial" (default) | "smoothing-spline" | "spline" | "polyline" (not in a
            /// scan, whose normal needs a smooth tangent).
            pub fit: Option<$crate::io::config::fit::FitName>,
            /// Polynomial degree, 1 to 5 (default 2 in a plan, 3 in a scan).
            pub degree: Option<u32>,
            /// Polynomial fit axis: "x", "y", "z" or a vector; default the points' (each
            /// section's) principal direction.
            pub axis: Option<$crate::io::config::fit::AxisConfig>,
            /// "smoothing-spline" only: the laser's noise, mm; λ is chosen so that the residual
            /// rms equals it (`path::Smoothing::Noise`).
            pub noise_mm: Option<f64>,
            /// "smoothing-spline" only: "auto" (generalised cross-validation, the default) or
            /// λ, mm³.
            pub smoothing: Option<$crate::io::config::fit::SmoothingConfig>,
            /// Robust standard deviations beyond which a point is rejected (default 6), or
            /// "off".
            pub outlier_threshold: Option<$crate::io::config::fit::ThresholdConfig>,
            /// Refuse the fit if more than this fraction of the points are rejected (default
            /// 0.05).
            pub max_rejected_fraction: Option<f64>,
            /// The profile goes all round (default false): the closing chord joins the last
            /// point to the first and the fit is periodic, C² across that seam
            /// ("smoothing-spline", "spline", "polyline"; a polynomial is refused). A last
            /// point repeating the first is dropped.
            pub closed: Option<bool>,
            $($(#[$after_meta])* pub $after: $after_ty,)*
        }

        impl $name {
            /// The fit keys, for
            /// [`FitKeys::spec`](crate::io::config::fit::FitKeys::spec).
            pub fn fit_keys(&self) -> $crate::io::config::fit::FitKeys<'_> {
                $crate::io::config::fit::FitKeys {
                    table: $table,
                    fit: self.fit.as_ref(),
                    degree: self.degree,
                    axis: self.axis.as_ref(),
                    noise_mm: self.noise_mm,
                    smoothing: self.smoothing.as_ref(),
                    outlier_threshold: self.outlier_threshold.as_ref(),
                    max_rejected_fraction: self.max_rejected_fraction,
                    closed: self.closed,
                }
            }

            /// The fit keys with the defaults [`FitKeys::spec`] takes filled in, for the
            /// resolved `config.toml`: `fit` (polynomial); for a polynomial `degree`
            /// (`default_degree`); for a smoothing spline without `noise_mm`, `smoothing =
            /// "auto"`; `outlier_threshold` (6) and, unless it is "off",
            /// `max_rejected_fraction` (0.05); `closed` (false). Keys whose default comes from
            /// the points (a polynomial's `axis`) stay as given. A fit name that is no fit
            /// (refused before anything is written) is left as it is.
            ///
            /// [`FitKeys::spec`]: crate::io::config::fit::FitKeys::spec
            pub(crate) fn fill_fit_defaults(&mut self, default_degree: u32) {
                use $crate::io::config::fit::{FitName, SmoothingConfig, ThresholdConfig};
                use $crate::path::{outliers, FitKind};
                let kind = match self.fit.get_or_insert(FitName::Kind(FitKind::Polynomial)) {
                    FitName::Kind(kind) => *kind,
                    FitName::Unknown(_) => return,
                };
                if kind == FitKind::Polynomial {
                    self.degree.get_or_insert(default_degree);
                }
                if kind == FitKind::SmoothingSpline && self.noise_mm.is_none() {
                    self.smoothing
                        .get_or_insert_with(|| SmoothingConfig::Name("auto".to_string()));
                }
                let threshold = self
                    .outlier_threshold
                    .get_or_insert(ThresholdConfig::Value(outliers::DEFAULT_THRESHOLD));
                if !matches!(threshold, ThresholdConfig::Name(n) if n == "off") {
                    self.max_rejected_fraction
                        .get_or_insert(outliers::DEFAULT_MAX_REJECTED_FRACTION);
                }
                self.closed.get_or_insert(false);
            }
        }
    };
}
pub(crate) use fit_table;

/// `fit`: the kind of fit as the config names it, parsed once when the file is read. A name
/// that is no fit of points is kept as given: [`FitKeys::spec`] refuses it naming the key and
/// the kinds the command knows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FitName {
    /// A fit of points (one of `FitKind::OF_POINTS`).
    Kind(FitKind),
    /// Any other name.
    Unknown(String),
}

impl FitName {
    /// The fit called `name`.
    pub fn of(name: &str) -> FitName {
        match FitKind::of_points(name) {
            Some(kind) => FitName::Kind(kind),
            None => FitName::Unknown(name.to_string()),
        }
    }

    /// The name as the config writes it.
    pub fn as_str(&self) -> &str {
        match self {
            FitName::Kind(kind) => kind.name(),
            FitName::Unknown(name) => name,
        }
    }
}

impl<'de> Deserialize<'de> for FitName {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        String::deserialize(deserializer).map(|name| FitName::of(&name))
    }
}

impl Serialize for FitName {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// The fit axis of a polynomial: a vector, or "x", "y", "z".
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum AxisConfig {
    /// A direction (need not be unit).
    Vector(#[serde(deserialize_with = "crate::exact::array")] [f64; 3]),
    /// A coordinate axis by name.
    Name(String),
}

impl AxisConfig {
    /// The fit axis as a vector: a given one (refused unless finite) or the named coordinate
    /// axis; `key` (`path.axis`, `sections.axis`) names it in errors. One parser for plan and
    /// scan configs.
    pub fn direction(
        &self,
        key: &str,
        errors: &KeyErrors<'_>,
    ) -> Result<Vector3<f64>, ConfigError> {
        match self {
            AxisConfig::Vector(v) => vec3(errors, key, v),
            AxisConfig::Name(n) => match n.as_str() {
                "x" => Ok(Vector3::x()),
                "y" => Ok(Vector3::y()),
                "z" => Ok(Vector3::z()),
                other => Err(errors.at(
                    key,
                    format!(
                        "must be \"x\", \"y\", \"z\" or [x, y, z], got \"{}\"",
                        quoted(other)
                    ),
                )),
            },
        }
    }
}

/// `smoothing`: "auto" (generalised cross-validation) or λ in mm³.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(untagged)]
pub enum SmoothingConfig {
    /// λ, mm³ (≥ 0).
    Lambda(f64),
    /// "auto".
    Name(String),
}

/// `outlier_threshold`: robust standard deviations (> 0), or "off".
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(untagged)]
pub enum ThresholdConfig {
    /// In robust standard deviations.
    Value(f64),
    /// "off".
    Name(String),
}

/// A number or a name, read by a visitor whose refusal says what the key takes: serde's
/// untagged enums refused `outlier_threshold = true` as "data did not match any variant of
/// untagged enum ThresholdConfig" (issue 35). The key's rules are checked later, by name.
struct NumberOrName(&'static str);

impl serde::de::Visitor<'_> for NumberOrName {
    type Value = Result<f64, String>;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(Ok(v))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Ok(Ok(v as f64))
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(Ok(v as f64))
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(Err(v.to_string()))
    }
}

impl<'de> Deserialize<'de> for SmoothingConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(
            match d.deserialize_any(NumberOrName(
                "smoothing = \"auto\" (generalised cross-validation) or a number, λ ≥ 0 in mm³",
            ))? {
                Ok(v) => SmoothingConfig::Lambda(v),
                Err(n) => SmoothingConfig::Name(n),
            },
        )
    }
}

impl<'de> Deserialize<'de> for ThresholdConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(
            match d.deserialize_any(NumberOrName(
                "outlier_threshold = a number > 0 (robust standard deviations) or \"off\"",
            ))? {
                Ok(v) => ThresholdConfig::Value(v),
                Err(n) => ThresholdConfig::Name(n),
            },
        )
    }
}

/// The fit keys as a config gives them, borrowed from `[path]` or `[sections]`.
#[derive(Debug, Clone, Copy)]
pub struct FitKeys<'a> {
    /// "path" or "sections": the table, for error messages.
    pub table: &'a str,
    /// `fit`: the fit named.
    pub fit: Option<&'a FitName>,
    /// `degree`: the polynomial degree, 1 to 5.
    pub degree: Option<u32>,
    /// `axis`: the polynomial's fit axis ("x", "y", "z" or a vector).
    pub axis: Option<&'a AxisConfig>,
    /// `noise_mm`: the laser's noise, mm, that sets the smoothing spline's λ.
    pub noise_mm: Option<f64>,
    /// `smoothing`: "auto" or the smoothing spline's λ, mm³.
    pub smoothing: Option<&'a SmoothingConfig>,
    /// `outlier_threshold`: the rejection threshold, in robust standard deviations, or "off".
    pub outlier_threshold: Option<&'a ThresholdConfig>,
    /// `max_rejected_fraction`: the largest fraction of the points the fit may reject.
    pub max_rejected_fraction: Option<f64>,
    /// `closed`: the profile goes all round (default false).
    pub closed: Option<bool>,
}

/// The polynomial degree of `lieplan plan` without `path.degree`.
pub const PLAN_DEFAULT_DEGREE: u32 = 2;

/// The polynomial degree of `lieplan scan` without `sections.degree`.
pub const SCAN_DEFAULT_DEGREE: u32 = 3;

/// What [`FitKeys::spec`] allows.
#[derive(Debug, Clone, Copy)]
pub struct FitRules<'a> {
    /// The kinds this command accepts (scan has no polyline: its normal needs a smooth tangent).
    pub kinds: &'a [FitKind],
    /// Said after the known kinds when an unknown one is given.
    pub why: &'a str,
    /// The polynomial degree without `degree`.
    pub default_degree: u32,
}

impl FitKeys<'_> {
    /// The fit the keys describe, every key checked: a kind the command knows (default
    /// polynomial); `degree` 1 to 5 and `axis` only for a polynomial; `noise_mm` (≥ 0) or
    /// `smoothing` ("auto" or λ ≥ 0), not both, only for a smoothing spline (default "auto");
    /// `outlier_threshold` (> 0 or "off") and `max_rejected_fraction` (0 to 1) for every
    /// kind (for a spline or polyline the threshold flags spikes in a warning; they are kept);
    /// `closed` (default false) for every kind but a polynomial, which cannot close (refused
    /// naming the key).
    pub fn spec(
        &self,
        rules: FitRules<'_>,
        errors: &KeyErrors<'_>,
    ) -> Result<FitSpec, ConfigError> {
        let key = |k: &str| format!("{}.{k}", self.table);
        let kind = match self.fit {
            None => FitKind::Polynomial,
            Some(FitName::Kind(kind)) if rules.kinds.contains(kind) => *kind,
            Some(name) => {
                let known: Vec<&str> = rules.kinds.iter().map(|k| k.name()).collect();
                return Err(errors.at(
                    key("fit"),
                    format!(
                        "unknown fit \"{}\" (known: {}{})",
                        quoted(name.as_str()),
                        known.join(", "),
                        rules.why
                    ),
                ));
            }
        };
        if let Some(degree) = self.degree {
            if !(1..=5).contains(&degree) {
                return Err(errors.at(key("degree"), format!("must be 1 to 5, got {degree}")));
            }
        }
        let only = |name: &str, given: bool, owner: FitKind| {
            if given && kind != owner {
                Err(errors.at(
                    key(name),
                    format!("applies to fit = \"{owner}\" only, not \"{kind}\""),
                ))
            } else {
                Ok(())
            }
        };
        only("degree", self.degree.is_some(), FitKind::Polynomial)?;
        only("axis", self.axis.is_some(), FitKind::Polynomial)?;
        only(
            "noise_mm",
            self.noise_mm.is_some(),
            FitKind::SmoothingSpline,
        )?;
        only(
            "smoothing",
            self.smoothing.is_some(),
            FitKind::SmoothingSpline,
        )?;
        let outliers = self.outlier_rule(errors)?;
        let closed = self.closed.unwrap_or(false);
        if closed && kind == FitKind::Polynomial {
            return Err(errors.at(
                key("closed"),
                format!(
                    "a polynomial cannot close: closed = true needs fit = \"{}\", \"{}\"{} (a periodic curve round the profile), not \"{kind}\"",
                    FitKind::SmoothingSpline,
                    FitKind::Spline,
                    if rules.kinds.contains(&FitKind::Polyline) {
                        format!(" or \"{}\"", FitKind::Polyline)
                    } else {
                        String::new()
                    }
                ),
            ));
        }
        Ok(match kind {
            FitKind::Polynomial => FitSpec::Polynomial {
                degree: self.degree.unwrap_or(rules.default_degree),
                axis: self
                    .axis
                    .map(|a| a.direction(&key("axis"), errors))
                    .transpose()?,
                outliers,
            },
            FitKind::SmoothingSpline => FitSpec::SmoothingSpline {
                smoothing: self.smoothing_rule(errors)?,
                outliers,
                closed,
            },
            FitKind::Spline => FitSpec::Spline { outliers, closed },
            FitKind::Polyline | FitKind::Line => FitSpec::Polyline { outliers, closed },
        })
    }

    /// `noise_mm` / `smoothing` as a rule (default GCV).
    fn smoothing_rule(&self, errors: &KeyErrors<'_>) -> Result<Smoothing, ConfigError> {
        let key = |k: &str| format!("{}.{k}", self.table);
        match (self.noise_mm, self.smoothing) {
            (Some(_), Some(_)) => {
                Err(errors.at(key("smoothing"), "give noise_mm or smoothing, not both"))
            }
            (Some(noise), None) if noise.is_finite() && noise >= 0.0 => {
                Ok(Smoothing::Noise { rms_mm: noise })
            }
            (Some(noise), None) => Err(errors.at(
                key("noise_mm"),
                format!(
                    "must be a finite number ≥ 0 (the laser's noise, mm), got {}",
                    crate::profile::number(noise)
                ),
            )),
            (None, None) => Ok(Smoothing::Gcv),
            (None, Some(SmoothingConfig::Name(n))) if n == "auto" => Ok(Smoothing::Gcv),
            (None, Some(SmoothingConfig::Lambda(l))) if l.is_finite() && *l >= 0.0 => {
                Ok(Smoothing::Lambda(*l))
            }
            (None, Some(other)) => Err(errors.at(
                key("smoothing"),
                format!(
                    "must be \"auto\" (generalised cross-validation) or λ ≥ 0 in mm³, got {}",
                    match other {
                        SmoothingConfig::Name(n) => format!("\"{}\"", quoted(n)),
                        SmoothingConfig::Lambda(l) => crate::profile::number(*l),
                    }
                ),
            )),
        }
    }

    /// `outlier_threshold` / `max_rejected_fraction` as a rule (default on, 6, 5 %).
    pub fn outlier_rule(&self, errors: &KeyErrors<'_>) -> Result<OutlierRule, ConfigError> {
        let key = |k: &str| format!("{}.{k}", self.table);
        let fraction = match self.max_rejected_fraction {
            None => outliers::DEFAULT_MAX_REJECTED_FRACTION,
            Some(f) if (0.0..=1.0).contains(&f) => f,
            Some(f) => {
                return Err(errors.at(
                    key("max_rejected_fraction"),
                    format!(
                        "must be 0 to 1 (a fraction of the points), got {}",
                        crate::profile::number(f)
                    ),
                ))
            }
        };
        match self.outlier_threshold {
            None => Ok(OutlierRule::Reject {
                threshold: outliers::DEFAULT_THRESHOLD,
                max_rejected_fraction: fraction,
            }),
            Some(ThresholdConfig::Name(n)) if n == "off" => {
                if self.max_rejected_fraction.is_some() {
                    return Err(errors.at(
                        key("max_rejected_fraction"),
                        "has no effect with outlier_threshold = \"off\"",
                    ));
                }
                Ok(OutlierRule::Off)
            }
            Some(ThresholdConfig::Value(t)) if t.is_finite() && *t > 0.0 => {
                Ok(OutlierRule::Reject {
                    threshold: *t,
                    max_rejected_fraction: fraction,
                })
            }
            Some(other) => Err(errors.at(
                key("outlier_threshold"),
                format!(
                    "must be a number > 0 (robust standard deviations) or \"off\", got {}",
                    match other {
                        ThresholdConfig::Name(n) => format!("\"{}\"", quoted(n)),
                        ThresholdConfig::Value(v) => crate::profile::number(*v),
                    }
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::config::toml::parse_toml;
    use crate::io::config::PathConfig;
    use std::path::Path;

    #[test]
    fn a_fit_name_is_a_kind_of_points_or_kept_as_given() {
        for kind in FitKind::OF_POINTS {
            assert_eq!(FitName::of(kind.name()), FitName::Kind(kind));
            assert_eq!(FitName::of(kind.name()).as_str(), kind.name());
        }
        // a line is no fit of points
        assert_eq!(FitName::of("line"), FitName::Unknown("line".into()));
        assert_eq!(FitName::of("Spline").as_str(), "Spline");
    }

    #[test]
    fn the_fit_keys_sit_between_the_tables_own_keys() {
        let e = parse_toml::<PathConfig>("bogus = 1", Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("expected one of `points`, `fit`, `degree`, `axis`, `noise_mm`, `smoothing`, `outlier_threshold`, `max_rejected_fraction`, `closed`, `start_mm`, `end_mm`, `line`"),
            "{e}"
        );
        let c: PathConfig = parse_toml("fit = \"spline\"", Path::new("c.toml")).unwrap();
        assert_eq!(c.fit_keys().fit, Some(&FitName::Kind(FitKind::Spline)));
        assert_eq!(c.fit_keys().table, "path");
    }
}
