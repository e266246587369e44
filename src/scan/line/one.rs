//! One line planned whole ([`plan_one`]): which way its normal faces, its probe table, the
//! pulser's and the robot's caps, its linked axes and its speed plan.

use nalgebra::Vector3;

use crate::io::config::SlowdownKind;
use crate::planner::scaled;
use crate::profile::{Limits, Profile, ProfileError};
use crate::scan::axes::linked::LinkedAxes;
use crate::scan::error::{ScanError, SurfaceError};
use crate::scan::setup::ScanSetup;
use crate::scan::shared_span::shared_span_position;
use crate::scan::surface::{Surface, Warm};

use super::geometry::{LineGeometry, ProbeSample};
use super::link::{line_frame, link_line};
use super::plan::{LineError, LinePlan, LineSlowing};
use super::probe_table::{LineCursor, ProbeTable};
use super::pulser::{max_surface_speed_ratio, pulser_cuts, pulser_speed_cap_mm_s, PULSER_MARGIN};
use super::speed::plan_line;
use super::tables::{LineTables, TableFacts};

/// One line, planned.
pub(crate) struct Planned<'a> {
    pub geometry: LineGeometry<'a>,
    /// The prepared line's tables (kept or rebuilt: `tables.rs`).
    pub table: LineTables,
    pub plan: LinePlan,
    pub start: ProbeSample,
    pub end: ProbeSample,
    pub against_outside: usize,
    pub slowdown_point: Option<Vector3<f64>>,
    pub travel: i8,
    /// Slowed for the robot's joints (`robot.auto_slow`).
    pub robot_slowed: bool,
    /// With `[cscan]`: the largest surface speed / tool speed ratio and the factor applied to
    /// the speed limit for `cscan.max_prf_hz` (1 when not slowed for the pulser).
    pub pulser: Option<(f64, f64)>,
    /// The laws of its linked axes (`rotary.mode` / `track.mode` = "linked").
    pub linked: Option<LinkedAxes>,
}

/// Samples used to decide which way the normal faces.
pub(crate) const ORIENTATION_SAMPLES: usize = 65;

/// A line before its speed plan: which way its normal faces, its probe table and its linked
/// axes ([`prepare_table`], [`Tabled::link`]); what the scan's estimate reads (`budget.rs`) and [`plan_one`] plans.
#[derive(Clone)]
pub(crate) struct Prepared<'a> {
    pub geometry: LineGeometry<'a>,
    pub against_outside: usize,
    /// Shared with the [`Planned`] line (a scan keeps one table a line, or none past its
    /// budget: `tables.rs`).
    pub table: LineTables,
    pub travel: i8,
    /// The laws of its linked axes (`rotary.mode` / `track.mode` = "linked").
    pub linked: Option<LinkedAxes>,
    /// The tool's turning along the line relative to the robot base, rad (what the angular
    /// speed limit bounds): the table's panel angles, the linked rotary's turning included.
    pub turn_rad: f64,
}

/// A line with its probe table, before its linked axes' laws: what the scan's estimate
/// reads first (`budget.rs`), so that a line too long to plan is refused before the laws
/// sample its probe path every [`super::link::SAMPLE_MM`] ([`Tabled::link`]).
pub(crate) struct Tabled<'a> {
    pub geometry: LineGeometry<'a>,
    pub against_outside: usize,
    /// Kept within the line's share of the scan's budget, as the [`Prepared`] line's.
    pub table: LineTables,
    pub travel: i8,
}

/// Line `index` before its linked axes and its speed plan: which way its normal faces
/// ([`facing_outside`]) and its probe table, kept when `share_bytes` (the line's share of the
/// memory the scan keeps its tables in) holds it.
///
/// # Errors
/// [`ScanError::Surface`] where the surface has no normal or the section shares its plane
/// with a neighbour, [`ScanError::Key`] naming `probe.outside` when the outside cannot be told
/// ([`facing_outside`]).
pub(crate) fn prepare_table<'a>(
    setup: &ScanSetup,
    surface: Surface<'a>,
    share_bytes: usize,
    index: usize,
    (u_start, u_end, x_sense, travel): (f64, f64, f64, i8),
) -> Result<Tabled<'a>, ScanError> {
    let id = setup.sections[index].id;
    let geometry = LineGeometry {
        surface,
        index,
        u_start,
        u_end,
        normal_sign: 1.0,
        x_sense,
        probe: setup.probe,
    };
    let (geometry, against_outside) = facing_outside(setup, geometry)?;
    let table = ProbeTable::build(&geometry).map_err(|e| ScanError::Surface {
        line: index,
        section: id,
        source: e,
    })?;
    Ok(Tabled {
        geometry,
        against_outside,
        table: LineTables::new(table, share_bytes),
        travel,
    })
}

impl<'a> Tabled<'a> {
    /// The linked axes at the line's ends ([`super::link::check_ends`]), before its laws.
    ///
    /// # Errors
    /// As [`super::link::check_ends`].
    pub(crate) fn check_ends(
        &self,
        setup: &ScanSetup,
        reference_mm: Vector3<f64>,
    ) -> Result<(), ScanError> {
        let (index, id) = (self.geometry.index, setup.sections[self.geometry.index].id);
        let probe = self
            .table
            .probe(&self.geometry)
            .map_err(|e| ScanError::Surface {
                line: index,
                section: id,
                source: e,
            })?;
        let frame = line_frame(setup, index, reference_mm);
        super::link::check_ends(setup, &self.geometry, &probe, id, &frame)
    }

    /// The line prepared: its linked axes' laws ([`link_line`], on its probe table kept or
    /// rebuilt) and its turning relative to the robot base. `reference_mm` is the track's
    /// reference ([`super::link::unrotated_reference`]).
    ///
    /// # Errors
    /// The linked axes' refusals of [`link_line`], [`ScanError::Surface`] where the surface
    /// has no normal.
    pub(crate) fn link(
        self,
        setup: &ScanSetup,
        reference_mm: Vector3<f64>,
    ) -> Result<Prepared<'a>, ScanError> {
        let Tabled {
            geometry,
            against_outside,
            table,
            travel,
        } = self;
        let (index, id) = (geometry.index, setup.sections[geometry.index].id);
        let surface_err = |e| ScanError::Surface {
            line: index,
            section: id,
            source: e,
        };
        let rotary = setup.rotary.as_ref().is_some_and(|r| r.linked());
        let track = setup.track.as_ref().is_some_and(|t| t.linked());
        let (linked, turn_rad) = if rotary || track {
            // the linked axes (rotary.mode / track.mode = "linked"): their laws along the line
            let probe = table.probe(&geometry).map_err(surface_err)?;
            let frame = line_frame(setup, index, reference_mm);
            let linked = link_line(setup, &geometry, &probe, id, &frame)?;
            let turn_rad = match &linked {
                Some(l) => base_turn(&geometry, &probe, l).map_err(surface_err)?,
                None => table.facts.total_turn_rad,
            };
            (linked, turn_rad)
        } else {
            (None, table.facts.total_turn_rad)
        };
        Ok(Prepared {
            geometry,
            against_outside,
            table,
            travel,
            linked,
            turn_rad,
        })
    }
}

/// The tool's turning relative to the robot base along a linked line, rad: the angles between
/// the orientations R_a(θ(s))·R at the table's nodes, summed (as the table sums R's).
fn base_turn(
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    linked: &LinkedAxes,
) -> Result<f64, SurfaceError> {
    let mut cursor = LineCursor::new(*geometry, table);
    let mut prev = None;
    let mut turn = 0.0;
    for &s in &table.s {
        let here = linked.base_rotation(s, &cursor.at(s)?.rotation);
        if let Some(p) = prev {
            turn += crate::so3::distance(&p, &here);
        }
        prev = Some(here);
    }
    Ok(turn)
}

/// Plans a prepared line whole: the pulser's and the linked axes' limits ([`pulser_limits`],
/// [`linked_limits`]), its speed plan ([`plan_line`]) and its ends ([`ends`]).
///
/// # Errors
/// [`ScanError::Surface`] where the surface has no normal or the orientation steps where the
/// section shares its plane with a neighbour, [`ScanError::Key`] naming the fit's key where it
/// steps otherwise, [`ScanError::Line`] when no speed plan keeps the limits,
/// [`ScanError::Grid`] naming `cscan.max_prf_hz` when the line slowed for the pulser cannot be
/// planned, [`ScanError::Budget`] naming the keys when the line needs more ticks than a line
/// may have.
pub(crate) fn plan_one<'a>(
    setup: &ScanSetup,
    prepared: &Prepared<'a>,
    robot: &LineSlowing,
) -> Result<Planned<'a>, ScanError> {
    let (geometry, against_outside, travel) =
        (prepared.geometry, prepared.against_outside, prepared.travel);
    let index = geometry.index;
    let id = setup.sections[index].id;
    let surface_err = |e: SurfaceError| ScanError::Surface {
        line: index,
        section: id,
        source: e,
    };
    // the table, kept or built again for this plan (dropped after it when not kept)
    let table = prepared.table.probe(&geometry).map_err(surface_err)?;
    let mut limits = setup.limits;
    let mut caps = robot.clone();
    let pulser = pulser_limits(setup, &geometry, &table, &mut limits, &mut caps);
    // the linked axes' speed limit along the line, acceleration limit or whole-line scale
    // that keeps them within their own limits
    let linked = prepared.linked.clone();
    if let Some(l) = &linked {
        linked_limits(setup, l, &mut limits, &mut caps);
    }
    let plan = plan_line(
        &geometry,
        &table,
        &limits,
        setup.max_angular_velocity_rad_s,
        setup.slowdown,
        &caps,
        linked.as_ref(),
    )
    .map_err(|e| match e {
        LineError::Surface(s) => surface_err(s),
        // a kink or fold of the fitted surface: no speed helps, the fit's key is at fault
        // (not cscan.max_prf_hz, even when the line was slowed for the pulser)
        // unless the section shares its plane with a neighbour: the sections are at fault
        step @ LineError::OrientationStep { .. } => match shared_span_position(
            &setup.sections,
            index,
            "its normals turn by nearly a step along the line",
        ) {
            Some(e) => surface_err(e),
            None => ScanError::Key {
                key: fit_key(&setup.fit_spec),
                message: format!("line {index} (section {id}): {step}"),
            },
        },
        other => match pulser {
            Some((ratio, scale)) if scale < 1.0 => ScanError::Grid {
                key: "cscan.max_prf_hz",
                message: format!(
                    "line {index} (section {id}), slowed for the pulser to {:.6} mm/s (surface speed up to {ratio:.4} times the tool's over cscan.pitch_mm): {other}",
                    setup.limits.max_velocity_mm_s * scale
                ),
            },
            _ => match other {
                LineError::Profile(ProfileError::TooManyTicks { ticks, limit }) => {
                    too_many_ticks(setup, &prepared.table.facts, index, ticks, limit, robot)
                }
                other => ScanError::Line {
                    line: index,
                    section: id,
                    message: other.to_string(),
                },
            },
        },
    })?;
    let (start, end, slowdown_point) = ends(&geometry, &table, &plan).map_err(surface_err)?;
    Ok(Planned {
        geometry,
        table: prepared.table.clone(),
        plan,
        start,
        end,
        against_outside,
        slowdown_point,
        travel,
        robot_slowed: robot.is_slowed(),
        pulser,
        linked,
    })
}

/// A line refused for more ticks than a line may have, by the keys that make it so: the
/// motion limits, the period and (when the probe path is over ten times the surface's
/// length) `probe.standoff_mm` when the line at full speed is already too long; else
/// `robot.auto_slow` when the robot slowed it, else `motion.max_angular_velocity_deg_s`.
pub(crate) fn too_many_ticks(
    setup: &ScanSetup,
    table: &TableFacts,
    index: usize,
    ticks: f64,
    limit: u64,
    robot: &LineSlowing,
) -> ScanError {
    let id = setup.sections[index].id;
    let head = format!(
        "line {index} (section {id}) needs {} ticks, beyond the limit of {limit} ticks of a line",
        crate::profile::tick_count(ticks)
    );
    let length = table.length_mm;
    if Profile::new(length, &setup.limits).is_ok() {
        let (keys, why) = if robot.is_slowed() {
            (
                "robot.auto_slow",
                "slowed so that every joint keeps its limits",
            )
        } else {
            (
                "motion.max_angular_velocity_deg_s",
                "slowed where it turns faster than that",
            )
        };
        return ScanError::Budget {
            keys: format!("{keys}, motion.period_s"),
            message: format!("{head}: {why}"),
        };
    }
    let long_probe = length > 10.0 * table.surface_length_mm;
    let (keys, why) = crate::profile::explain_ticks(
        length,
        &setup.limits,
        &crate::profile::KeyNames {
            length: if long_probe {
                "the probe path (standoff included)"
            } else {
                "the probe path"
            },
            length_key: long_probe.then_some("probe.standoff_mm"),
            velocity: "motion.max_velocity_mm_s",
            acceleration: "motion.max_acceleration_mm_s2",
            jerk: "motion.max_jerk_mm_s3",
            period: "motion.period_s",
        },
    );
    ScanError::Budget {
        keys,
        message: format!("{head}: {why}"),
    }
}

/// Which way is out: the majority, weighted, of [`ORIENTATION_SAMPLES`] samples along the
/// line, each the cosine of its normal with `probe.outside`'s direction there. Returns the
/// geometry with its `normal_sign` set and the number of samples that face against it.
///
/// # Errors
/// [`ScanError::Surface`] ([`SurfaceError::OnePlane`]) when the votes cancel and the section
/// shares its plane with a neighbour, else [`ScanError::Key`] naming `probe.outside` when
/// they cancel (the normals lie across the outside rule); [`ScanError::Surface`] where the
/// surface has no normal.
fn facing_outside<'a>(
    setup: &ScanSetup,
    mut geometry: LineGeometry<'a>,
) -> Result<(LineGeometry<'a>, usize), ScanError> {
    let (index, surface, u_start) = (geometry.index, geometry.surface, geometry.u_start);
    let id = setup.sections[index].id;
    let mut warm = Warm::default();
    let big_v = geometry.parameter_length();
    let section_centroid = setup.sections[index].centroid_mm;
    let mut votes = Vec::with_capacity(ORIENTATION_SAMPLES);
    for j in 0..ORIENTATION_SAMPLES {
        let v = big_v * j as f64 / (ORIENTATION_SAMPLES - 1) as f64;
        let sp = surface
            .point(index, u_start + geometry.direction() * v, &mut warm)
            .map_err(|e| ScanError::Surface {
                line: index,
                section: id,
                source: e,
            })?;
        let towards = setup.probe.outside.towards(&sp.position, &section_centroid);
        votes.push(sp.normal.dot(&towards) / towards.norm().max(f64::MIN_POSITIVE));
    }
    let total: f64 = votes.iter().sum();
    if total.is_nan() || total.abs() <= 1e-9 {
        // the section and a neighbour in one plane: the sections are at fault (named by
        // their key and the config, `ScanError::Sections`), else the outside rule is
        if let Some(e) = shared_span_position(
            &setup.sections,
            index,
            "its normals lie across probe.outside",
        ) {
            return Err(ScanError::Surface {
                line: index,
                section: id,
                source: e,
            });
        }
        return Err(ScanError::Key {
            key: "probe.outside",
            message: format!("line {index} (section {id}): cannot tell the outside from the inside here: the normals lie across it"),
        });
    }
    geometry.normal_sign = total.signum();
    let against_outside = votes
        .iter()
        .filter(|v| *v * geometry.normal_sign < 0.0)
        .count();
    Ok((geometry, against_outside))
}

/// The pulser's limit (`cscan.max_prf_hz`): the tool speed at which the surface speed / pitch
/// equals max_prf_hz (less 1e-6, so that the ticks keep it). With slowdown = "local" a speed
/// limit along the line (caps in `caps` where the surface moves fastest under the beam), else
/// a whole-line speed scale on `limits`. Returns the largest surface / tool speed ratio and the
/// scale (1 when not slowed), `None` without `[cscan]`.
fn pulser_limits(
    setup: &ScanSetup,
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &mut Limits,
    caps: &mut LineSlowing,
) -> Option<(f64, f64)> {
    let pulser = setup.cscan.map(|c| {
        let (ratio, _) = max_surface_speed_ratio(geometry, table);
        let scale = match c.max_prf_hz {
            Some(prf) => {
                let cap = pulser_speed_cap_mm_s(c.pitch_mm, prf, ratio) * PULSER_MARGIN;
                (cap / setup.limits.max_velocity_mm_s).min(1.0)
            }
            None => 1.0,
        };
        (ratio, scale)
    });
    if let (Some((_, scale)), Some(c)) = (pulser, setup.cscan) {
        if scale < 1.0 {
            match (setup.slowdown, c.max_prf_hz) {
                (SlowdownKind::Local, Some(prf)) => {
                    caps.cuts
                        .extend(pulser_cuts(geometry, table, c.pitch_mm, prf));
                }
                _ => *limits = scaled(&setup.limits, scale),
            }
        }
    }
    pulser
}

/// The linked axes' own limits on the line ([`LinkedAxes::constraints`]): with slowdown =
/// "local" caps along it and the acceleration limit, else a whole-line speed scale.
fn linked_limits(setup: &ScanSetup, l: &LinkedAxes, limits: &mut Limits, caps: &mut LineSlowing) {
    let c = l.constraints(limits, setup.rotary.as_ref(), setup.track.as_ref());
    match setup.slowdown {
        SlowdownKind::Local => {
            caps.cuts.extend(c.cuts);
            limits.max_acceleration_mm_s2 = c.max_acceleration_mm_s2;
        }
        SlowdownKind::WholeLine => {
            if c.scale < 1.0 {
                *limits = scaled(limits, c.scale);
            }
        }
    }
}

/// The line's first and last probe samples, the end exactly as the stitch reaches it (through
/// every tick of the profile), and where it turned fastest at full speed when it was slowed.
fn ends(
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    plan: &LinePlan,
) -> Result<(ProbeSample, ProbeSample, Option<Vector3<f64>>), SurfaceError> {
    let mut cursor = LineCursor::new(*geometry, table);
    let start = cursor.at(0.0)?;
    let mut end = start;
    for k in 1..=plan.profile.n() {
        end = cursor.at(plan.profile.distance_mm(k))?;
    }
    let slowdown_point = if plan.speed_scale < 1.0 {
        let mut c = LineCursor::new(*geometry, table);
        Some(c.at(plan.full_speed_angular_at_mm)?.surface.position)
    } else {
        None
    };
    Ok((start, end, slowdown_point))
}

/// The `[sections]` key that sets how closely the fitted surface follows the points, named
/// when the surface has a kink or fold no speed can follow: `noise_mm` or `smoothing` for a
/// smoothing spline (the one given; `smoothing` for its default, "auto"), else `fit`.
fn fit_key(spec: &crate::path::FitSpec) -> &'static str {
    use crate::path::{FitSpec, Smoothing};
    match spec {
        FitSpec::SmoothingSpline {
            smoothing: Smoothing::Noise { .. },
            ..
        } => "sections.noise_mm",
        FitSpec::SmoothingSpline { .. } => "sections.smoothing",
        _ => "sections.fit",
    }
}
