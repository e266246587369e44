//! The measured sections of a scan: read from the point files (one file with a `section`
//! column, or one file per section) and fitted, each in parallel, every refusal naming its
//! file, section and line.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::io::config::KeyErrors;
use crate::io::points::read_points;
use crate::io::summary::{FitQuality, OutlierLines};
use crate::path::{self, FitSpec};

use crate::path::Curve;

use super::error::ScanError;
use crate::io::config::SectionsConfig;

/// Where an interpolated line lies: between which measured sections, at what fraction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Between {
    /// The ids of the measured sections on either side.
    pub sections: [i64; 2],
    /// (v − v_j)/(v_{j+1} − v_j), in (0, 1).
    pub fraction: f64,
}

/// One measured section, fitted.
#[derive(Debug, Clone)]
pub struct MeasuredSection {
    /// The `section` value of the point file, or the 0-based index in `sections.files`.
    pub id: i64,
    /// Where it came from, for messages (`file` or `file, section 12`).
    pub source: String,
    /// The measured points, mm, in file order; empty for a line interpolated on the surface
    /// (`cscan.index_mm`): its stations are fitted and dropped, so that a scan of many such
    /// lines keeps a few kB a line (docs/hardening.md §12). What the scan needs of the points
    /// is kept in the next three fields.
    pub points: Vec<Vector3<f64>>,
    /// The points' mean, mm (the track's reference and each line's track position).
    pub centroid_mm: Vector3<f64>,
    /// The first point, mm (where the first line starts without `start_near_mm`); `None`
    /// without points.
    pub first_point_mm: Option<Vector3<f64>>,
    /// How many points were fitted (the summary's `points`).
    pub point_count: usize,
    /// The fitted curve.
    pub curve: Curve,
    /// How it fits the points, with the outliers rejected by file line.
    pub fit: FitQuality,
    /// For a line interpolated on the surface (`cscan.index_mm`): the measured sections it
    /// lies between; `None` for a measured section.
    pub interpolated: Option<Between>,
}

impl MeasuredSection {
    /// A fitted section of `points`: their centroid, first point and count taken, the points
    /// kept when `keep_points` (a measured section's: the figures draw them).
    pub(super) fn new(
        id: i64,
        source: String,
        points: Vec<Vector3<f64>>,
        fitted: (Curve, FitQuality),
        interpolated: Option<Between>,
        keep_points: bool,
    ) -> MeasuredSection {
        let (curve, fit) = fitted;
        MeasuredSection {
            id,
            source,
            centroid_mm: centroid(&points),
            first_point_mm: points.first().copied(),
            point_count: points.len(),
            points: if keep_points { points } else { Vec::new() },
            curve,
            fit,
            interpolated,
        }
    }
}

/// The mean of `points`, mm (the origin for none).
pub(crate) fn centroid(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64
}

/// Every section fitted (in parallel), refused when it has fewer distinct points than the fit
/// needs (by the config and the key that names its file, [`ConfigError::Value`]) or its fit
/// fails, naming its source.
///
/// [`ConfigError::Value`]: crate::io::config::ConfigError::Value
pub(super) fn fit_sections(
    raw: Vec<RawSection>,
    spec: &FitSpec,
    degree: Option<u32>,
    errors: &KeyErrors<'_>,
) -> Result<Vec<MeasuredSection>, ScanError> {
    let needed = spec.min_points();
    raw.into_par_iter()
        .map(|raw| {
            let RawSection {
                id,
                source,
                key,
                points,
                lines,
            } = raw;
            let distinct = path::distinct_count(&points);
            if distinct < needed {
                return Err(errors
                    .at(
                        key,
                        format!(
                            "{source}: {} point(s), {distinct} distinct: a {} needs {needed}",
                            points.len(),
                            degree.map_or(spec.kind().to_string(), |d| format!(
                                "degree-{d} polynomial"
                            ))
                        ),
                    )
                    .into());
            }
            let fitted = path::fit_points(&points, spec).map_err(|e| {
                if let Some(lambda) = path::too_smooth(&e, spec) {
                    return ScanError::Key {
                        key: "sections.smoothing",
                        message: format!("{source}: {}", path::too_smooth_message(lambda, &e)),
                    };
                }
                if path::threshold_at_fault(&e).is_some() {
                    return ScanError::Key {
                        key: "sections.outlier_threshold",
                        message: format!("{source}: {e}"),
                    };
                }
                if path::rejection_at_fault(&e) {
                    return ScanError::Key {
                        key: "sections.outlier_threshold, sections.max_rejected_fraction",
                        message: format!("{source}: {e}"),
                    };
                }
                ScanError::Fit {
                    source_name: source.clone(),
                    message: e.to_string(),
                }
            })?;
            let fit = FitQuality::new(
                &fitted.report(),
                OutlierLines::of(&fitted.rejection, &lines),
            );
            Ok(MeasuredSection::new(
                id,
                source,
                points,
                (fitted.curve, fit),
                None,
                true,
            ))
        })
        // every section fitted, then the first failure in section order: rayon's own
        // collect into a Result returns whichever failure a thread met first
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// One section as read: its id, its source for messages, the config key that names its file
/// (`sections.points`, `sections.files[2]`), its points and their file lines.
pub(super) struct RawSection {
    id: i64,
    source: String,
    key: String,
    points: Vec<Vector3<f64>>,
    lines: Vec<usize>,
}

/// The sections of `sections.points` (grouped by their `section` column) or
/// `sections.files` (one a file, in order), read; refused by key when two of them coincide
/// ([`refuse_coinciding`]).
pub(super) fn read_sections(
    s: &SectionsConfig,
    base: &Path,
    errors: &KeyErrors<'_>,
) -> Result<Vec<RawSection>, ScanError> {
    let raw = read_raw_sections(s, base, errors)?;
    refuse_coinciding(&raw, s.files.as_deref(), errors)?;
    Ok(raw)
}

/// Refuses two sections that coincide, which leave the surface between them no span
/// direction (it had been refused only when a line was planned, as "line 0 (section 0):
/// … neighbouring sections coincide here", with neither the config nor a key): a file listed
/// twice in `files` (the same name), or two sections of exactly the same points (in the same
/// order, bit for bit), named by `sections.files[i]` or `sections.points`.
fn refuse_coinciding(
    raw: &[RawSection],
    files: Option<&[String]>,
    errors: &KeyErrors<'_>,
) -> Result<(), ScanError> {
    use std::collections::HashMap;
    use std::hash::{DefaultHasher, Hash, Hasher};
    let mut seen: HashMap<u64, Vec<usize>> = HashMap::new();
    for (i, section) in raw.iter().enumerate() {
        let mut h = DefaultHasher::new();
        for p in &section.points {
            for x in p.iter() {
                x.to_bits().hash(&mut h);
            }
        }
        let same = seen.entry(h.finish()).or_default();
        if let Some(&first) = same.iter().find(|&&k| raw[k].points == section.points) {
            return Err(match files {
                Some(names) => {
                    let how = if names.get(first) == names.get(i) {
                        "is the same file as"
                    } else {
                        "holds exactly the same points as"
                    };
                    errors.at(
                        format!("sections.files[{i}]"),
                        format!(
                            "\"{}\" {how} sections.files[{first}]: two sections that coincide leave the surface between them no span direction (list each section once)",
                            crate::quote::quoted(&section.source)
                        ),
                    )
                }
                None => errors.at(
                    "sections.points",
                    format!(
                        "{} holds exactly the same points as {}: two sections that coincide leave the surface between them no span direction (give each section once)",
                        section.source, raw[first].source
                    ),
                ),
            }
            .into());
        }
        same.push(i);
    }
    Ok(())
}

/// [`read_sections`] before the check that no two coincide.
fn read_raw_sections(
    s: &SectionsConfig,
    base: &Path,
    errors: &KeyErrors<'_>,
) -> Result<Vec<RawSection>, ScanError> {
    match (&s.points, &s.files) {
        (Some(_), Some(_)) => Err(errors
            .at("sections", "give either points or files, not both")
            .into()),
        (None, None) => Err(errors
            .at(
                "sections",
                "give points = \"file with a section column\" or files = [\"one file per section\", ...]",
            )
            .into()),
        (Some(name), None) => {
            let set = read_points(&base.join(name))
                .map_err(|e| errors.points_file::<ScanError>("sections.points", e))?;
            let Some(ids) = &set.sections else {
                return Err(errors
                    .at(
                        "sections.points",
                        format!("{name} has no section column: give a header section,x,y,z, or list one file per section in sections.files"),
                    )
                    .into());
            };
            let mut grouped: BTreeMap<i64, (Vec<Vector3<f64>>, Vec<usize>)> = BTreeMap::new();
            for ((p, id), line) in set.points.iter().zip(ids).zip(&set.lines) {
                let entry = grouped.entry(*id).or_default();
                entry.0.push(*p);
                entry.1.push(*line);
            }
            Ok(grouped
                .into_iter()
                .map(|(id, (points, lines))| RawSection {
                    id,
                    source: format!("{name}, section {id}"),
                    key: "sections.points".to_string(),
                    points,
                    lines,
                })
                .collect())
        }
        (None, Some(files)) => files
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let set = read_points(&base.join(name))
                    .map_err(|e| errors.points_file::<ScanError>(format!("sections.files[{i}]"), e))?;
                Ok(RawSection {
                    id: i as i64,
                    source: name.clone(),
                    key: format!("sections.files[{i}]"),
                    points: set.points,
                    lines: set.lines,
                })
            })
            .collect(),
    }
}
