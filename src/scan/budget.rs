//! A scan's size estimated before any line is planned ([`check`]): its lines, its ticks and
//! the bytes of its tables, each against its cap ([`ScanCaps`]), refused past it by the keys
//! that make it so. Planning a line costs a dry run over every one of its ticks, round after
//! round, so the estimate must not plan: it reads each line's probe table (built already, a
//! few hundred panels) and closed forms.
//!
//! A line takes at least the longest of: its trapezoid (or s-curve) at full speed over its
//! probe path (`Profile::new`, closed form); its turning over the angular speed limit (the
//! table's summed panel angles over ω_max, relative to the robot base when a linked rotary
//! turns the part during the line);
//! its pulses over the pulser's rate (the surface length over `cscan.pitch_mm`, over
//! `cscan.max_prf_hz`). Each leg between lines takes its retract and approach; the transits
//! are left out (they need the axes placed). So the estimate is a lower bound, up to the
//! tables' sampling of the turning: on `examples/blade-scan` it is within a few per cent of
//! the ticks planned (docs/hardening.md, section 12). A single line past
//! [`crate::tol::MAX_TICKS`] is refused here too, before its slowdown rounds would run.
//!
//! The scan checks first on the probe tables alone ([`LineWork::tabled`]: a linked rotary's
//! line counted as not turning the tool relative to the robot base, so still a lower bound),
//! before the linked axes' laws sample each probe path every 0.1 mm (a standoff of 1e6 mm
//! made those samples take minutes and gigabytes); and, when an axis is linked, again with
//! the laws' turning ([`LineWork::prepared`]).

use crate::profile::{explain_ticks, number, seconds, tick_count, KeyNames, Profile, ProfileError};
use crate::tick::columns::{self, ColumnType, Table};
use crate::tol;

use super::caps::{raise_with, ScanCaps, LINES_ENV, OUTPUT_ENV, TICKS_ENV};
use super::error::ScanError;
use super::legs::{straight_profile, transition_keys};
use super::line::one::{too_many_ticks, Prepared, Tabled};
use super::line::probe_table::{MAX_PANELS, MIN_PANELS, PANEL_MM};

use super::line::{tool_pose, LineGeometry, LineSlowing, TableFacts};
use super::setup::ScanSetup;
use super::surface::{Surface, Warm};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Points of a line's probe path the sketch before its table reads ([`LineWork::sketched`]).
pub(crate) const SKETCH_POINTS: usize = 17;

/// Panels of the lines' probe tables in all past which the scan is first estimated on their
/// sketches ([`sketched`]): building the tables takes about a microsecond a panel and node,
/// so 2·10⁶ panels (5,000 lines of 100 mm) take a second or two; 90,254 lines took 93-105 s
/// before the estimate could refuse them.
pub(crate) const SKETCH_PANELS: f64 = 2.0e6;

/// The scan estimated on its lines' sketches ([`LineWork::sketched`], in parallel) and
/// refused past `caps` as [`check`] refuses, before any probe table is built, when the tables
/// would have more than [`SKETCH_PANELS`] panels in all (below that, the tables are cheap
/// and the estimate on them, closer, decides alone). A lower bound: what it refuses the
/// tables' estimate refuses too; its numbers are the sketch's, a little below theirs.
///
/// # Errors
/// As [`check`]; [`ScanError::Surface`] where the surface has no normal.
pub(crate) fn sketched(
    setup: &ScanSetup,
    surface: Surface<'_>,
    ends: &[(f64, f64, f64, i8)],
    caps: &ScanCaps,
    measured_sections: usize,
) -> Result<(), ScanError> {
    let panels: f64 = ends
        .iter()
        .map(|(a, b, _, _)| {
            ((b - a).abs() / PANEL_MM)
                .ceil()
                .clamp(MIN_PANELS as f64, MAX_PANELS as f64)
        })
        .sum();
    if panels.is_nan() || panels <= SKETCH_PANELS || ends.len() as u64 > caps.lines {
        return Ok(());
    }
    let work: Vec<Result<LineWork, ScanError>> = ends
        .par_iter()
        .enumerate()
        .map(|(i, e)| LineWork::sketched(setup, surface, i, *e))
        .collect();
    let work: Vec<LineWork> = work.into_iter().collect::<Result<_, _>>()?;
    check(setup, &work, caps, measured_sections).map(|_| ())
}

/// Bytes of a CSV float column, comma included: ryu's shortest round-trip text of a
/// full-precision value is 17-20 characters; the example's `scan.csv` averages 17.1 bytes a
/// column, its `triggers.csv` 16.4.
const CSV_FLOAT_BYTES: f64 = 18.0;
/// Bytes of a CSV integer or name column, comma included.
const CSV_OTHER_BYTES: f64 = 8.0;

/// `x` past `cap`, or not a number (a count that overflowed to NaN is past every cap).
fn over(x: f64, cap: f64) -> bool {
    x.is_nan() || x > cap
}

/// The bytes of a row of `table` as CSV, about.
fn row_bytes(table: &Table) -> f64 {
    table
        .columns
        .iter()
        .map(|c| match c.ty {
            ColumnType::F64 => CSV_FLOAT_BYTES,
            _ => CSV_OTHER_BYTES,
        })
        .sum()
}

/// What the scan will be, at least.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Lines.
    pub lines: usize,
    /// Ticks of the whole scan, at least.
    pub ticks: f64,
    /// Pulses of the C-scan (0 without `[cscan]`).
    pub pulses: f64,
    /// Bytes of `scan.csv` and `triggers.csv`, about.
    pub bytes: f64,
}

/// What the estimate reads of a line.
pub(crate) struct LineWork {
    /// The line's index.
    pub index: usize,
    /// Its probe table's facts.
    pub facts: TableFacts,
    /// The tool's turning along the line relative to the robot base, rad (at least).
    pub turn_rad: f64,
}

impl LineWork {
    /// A line before its linked axes' laws: its table's turning, or 0 when a linked rotary
    /// turns the part during it (the rotary may take all the turning off the wrist), a lower
    /// bound either way.
    pub(crate) fn tabled(setup: &ScanSetup, line: &Tabled<'_>) -> LineWork {
        let rotary_linked = setup.rotary.as_ref().is_some_and(|r| r.linked());
        LineWork {
            index: line.geometry.index,
            facts: line.table.facts,
            turn_rad: if rotary_linked {
                0.0
            } else {
                line.table.facts.total_turn_rad
            },
        }
    }

    /// A line before its probe table, from [`SKETCH_POINTS`] of its probe path on either side
    /// of the surface (which side is outside is decided with the table): the shorter of the
    /// two polylines through them for its probe path, the polyline through their surface
    /// points for its surface, no turning. A polyline through points of a curve is no longer
    /// than the curve, so each is a lower bound of what the table gives, and so is the
    /// estimate on them ([`sketched`]).
    ///
    /// # Errors
    /// [`ScanError::Surface`] where the surface has no normal at a point.
    pub(crate) fn sketched(
        setup: &ScanSetup,
        surface: Surface<'_>,
        index: usize,
        (u_start, u_end, x_sense, _): (f64, f64, f64, i8),
    ) -> Result<LineWork, ScanError> {
        let polyline = |points: &[Vector3<f64>]| -> f64 {
            points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
        };
        let geometry = LineGeometry {
            surface,
            index,
            u_start,
            u_end,
            normal_sign: 1.0,
            x_sense,
            probe: setup.probe,
        };
        let big_v = geometry.parameter_length();
        let mut warm = Warm::default();
        // the tool on either side of each surface point (`LineGeometry::at`'s pose with
        // normal_sign ±1), the surface point evaluated once
        let mut tool: [Vec<Vector3<f64>>; 2] = [
            Vec::with_capacity(SKETCH_POINTS),
            Vec::with_capacity(SKETCH_POINTS),
        ];
        let mut on_surface = Vec::with_capacity(SKETCH_POINTS);
        for j in 0..SKETCH_POINTS {
            let v = big_v * j as f64 / (SKETCH_POINTS - 1) as f64;
            let u = u_start + geometry.direction() * v;
            let sp = surface
                .point(index, u, &mut warm)
                .map_err(|source| ScanError::Surface {
                    line: index,
                    section: setup.sections[index].id,
                    source,
                })?;
            let x_dir = sp.tangent * x_sense;
            for (side, sign) in tool.iter_mut().zip([1.0, -1.0]) {
                let (position, _) =
                    tool_pose(&sp.position, &(sp.normal * sign), &x_dir, &setup.probe);
                side.push(position);
            }
            on_surface.push(sp.position);
        }
        let probe_mm = polyline(&tool[0]).min(polyline(&tool[1]));
        let surface_mm = polyline(&on_surface);
        Ok(LineWork {
            index,
            facts: TableFacts {
                length_mm: probe_mm,
                panels: 0,
                total_turn_rad: 0.0,
                mean_normal: Vector3::zeros(),
                surface_length_mm: surface_mm,
            },
            turn_rad: 0.0,
        })
    }

    /// A prepared line: its turning relative to the robot base, the linked rotary's included.
    pub(crate) fn prepared(line: &Prepared<'_>) -> LineWork {
        LineWork {
            index: line.geometry.index,
            facts: line.table.facts,
            turn_rad: line.turn_rad,
        }
    }
}

/// The ticks of the estimate by what sets them.
#[derive(Default)]
struct ByCause {
    /// Lines at full speed: their profiles' ticks, their probe paths' length and their
    /// surface length, mm.
    speed: f64,
    speed_length_mm: f64,
    speed_surface_mm: f64,
    /// Lines held by the angular speed limit: ticks, turning (rad).
    turn: f64,
    turn_rad: f64,
    /// Lines held by the pulser: ticks, pulses.
    prf: f64,
    prf_pulses: f64,
    /// Retracts and approaches.
    legs: f64,
}

/// Estimates the scan of `setup` over its `lines` and refuses it past `caps`.
///
/// # Errors
/// [`ScanError::Budget`] naming the keys: a line that needs more than
/// [`tol::MAX_TICKS`] ticks, or a scan of more lines, ticks or bytes than its cap.
pub(crate) fn check(
    setup: &ScanSetup,
    lines: &[LineWork],
    caps: &ScanCaps,
    measured_sections: usize,
) -> Result<Estimate, ScanError> {
    let n = lines.len();
    if n as u64 > caps.lines {
        return Err(ScanError::Budget {
            keys: "[sections]".to_string(),
            message: format!(
                "{n} sections make {n} lines, more than the {} a scan may have ({})",
                caps.lines,
                raise_with(LINES_ENV, "lines")
            ),
        });
    }
    let t = setup.limits.period_s;
    let w = setup.max_angular_velocity_rad_s;
    let prf = setup
        .cscan
        .and_then(|c| c.max_prf_hz.map(|p| (c.pitch_mm, p)));
    let mut by = ByCause::default();
    let mut pulses = 0.0;
    for p in lines {
        let index = p.index;
        let length = p.facts.length_mm;
        let full = match Profile::new(length, &setup.limits) {
            Ok(f) => f.n() as f64,
            Err(ProfileError::TooManyTicks { ticks, limit }) => {
                return Err(too_many_ticks(
                    setup,
                    &p.facts,
                    index,
                    ticks,
                    limit,
                    &LineSlowing::default(),
                ))
            }
            Err(e) => {
                return Err(ScanError::Line {
                    line: index,
                    section: setup.sections[index].id,
                    message: e.to_string(),
                })
            }
        };
        let turn = p.turn_rad / (w * t);
        let line_pulses = setup.cscan.map_or(0.0, |c| {
            (p.facts.surface_length_mm / c.pitch_mm).floor() + 1.0
        });
        pulses += line_pulses;
        let fire = prf.map_or(0.0, |(_, hz)| line_pulses / (hz * t));
        let id = setup.sections[index].id;
        let head = |ticks: f64| {
            format!(
                "line {index} (section {id}) needs at least {} ticks, beyond the limit of {} ticks of a line",
                tick_count(ticks),
                tol::MAX_TICKS
            )
        };
        if turn >= full && turn >= fire {
            if over(turn, tol::MAX_TICKS as f64) {
                return Err(ScanError::Budget {
                    keys: "motion.max_angular_velocity_deg_s, motion.period_s".to_string(),
                    message: format!(
                        "{}: the tool turns by {:.3} deg along it, at most {} deg/s: {}",
                        head(turn),
                        p.turn_rad.to_degrees(),
                        number(setup.max_angular_velocity_deg_s),
                        seconds(turn * t)
                    ),
                });
            }
            by.turn += turn;
            by.turn_rad += p.turn_rad;
        } else if fire >= full {
            if over(fire, tol::MAX_TICKS as f64) {
                return Err(ScanError::Budget {
                    keys: "cscan.max_prf_hz, cscan.pitch_mm, motion.period_s".to_string(),
                    message: format!(
                        "{}: its {line_pulses} pulses at most {} Hz take {}",
                        head(fire),
                        number(prf.map_or(f64::NAN, |(_, hz)| hz)),
                        seconds(fire * t)
                    ),
                });
            }
            by.prf += fire;
            by.prf_pulses += line_pulses;
        } else {
            by.speed += full;
            by.speed_length_mm += length;
            by.speed_surface_mm += p.facts.surface_length_mm;
        }
    }
    let retract = straight_profile(&setup.transit_limits, &setup.limits, setup.retract_mm)?
        .map_or(0.0, |p| p.n() as f64);
    by.legs = 2.0 * n as f64 * retract;
    let ticks = by.speed + by.turn + by.prf + by.legs;
    let mut scan_table = row_bytes(&columns::SCAN);
    if setup.robot.is_some() {
        scan_table += row_bytes(&columns::SCAN_JOINTS);
    }
    let trigger_row = row_bytes(&columns::TRIGGERS);
    let bytes = ticks * scan_table + pulses * trigger_row;
    let estimate = Estimate {
        lines: n,
        ticks,
        pulses,
        bytes,
    };
    let split = format!(
        "{n} lines: {} ticks at full speed, {} held by the angular speed, {} by the pulser, {} retracting and approaching",
        tick_count(by.speed),
        tick_count(by.turn),
        tick_count(by.prf),
        tick_count(by.legs)
    );
    if over(ticks, caps.ticks as f64) {
        let (keys, why) = dominant(setup, &by, n > 4 * measured_sections);
        return Err(ScanError::Budget {
            keys,
            message: format!(
                "the scan needs at least {} ticks ({split}), more than the {} a scan may have ({}): {why}",
                tick_count(ticks),
                caps.ticks,
                raise_with(TICKS_ENV, "ticks")
            ),
        });
    }
    if over(bytes, caps.output_bytes as f64) {
        let trigger_bytes = pulses * trigger_row;
        let (keys, why) = if trigger_bytes > bytes / 2.0 {
            (
                "cscan.pitch_mm".to_string(),
                format!(
                    "{} pulses every {} mm",
                    tick_count(pulses),
                    setup.cscan.map_or(f64::NAN, |c| c.pitch_mm)
                ),
            )
        } else {
            dominant(setup, &by, n > 4 * measured_sections)
        };
        return Err(ScanError::Budget {
            keys,
            message: format!(
                "the scan's tables would take about {} ({} rows of scan.csv of about {scan_table} bytes, {} rows of triggers.csv of about {trigger_row}; {split}), more than the {} MiB allowed ({}): {why}",
                crate::profile::size(bytes),
                tick_count(ticks),
                tick_count(pulses),
                caps.output_bytes >> 20,
                raise_with(OUTPUT_ENV, "MiB")
            ),
        });
    }
    Ok(estimate)
}

/// The keys of the largest share of the estimate, and why.
/// With `interpolated`, `cscan.index_mm` made most of the lines and is named first.
fn dominant(setup: &ScanSetup, by: &ByCause, interpolated: bool) -> (String, String) {
    let t = setup.limits.period_s;
    let biggest = by.speed.max(by.turn).max(by.prf).max(by.legs);
    let mut keys: String;
    let why: String;
    if biggest == by.turn {
        keys = "motion.max_angular_velocity_deg_s, motion.period_s".to_string();
        why = format!(
            "the lines turn the tool by {:.3} deg in all, at most motion.max_angular_velocity_deg_s = {} deg/s: {} at motion.period_s = {} s",
            by.turn_rad.to_degrees(),
            number(setup.max_angular_velocity_deg_s),
            seconds(by.turn * t),
            number(t)
        );
    } else if biggest == by.prf {
        keys = "cscan.max_prf_hz, cscan.pitch_mm".to_string();
        why = format!(
            "{} pulses at most cscan.max_prf_hz = {} Hz take {}",
            tick_count(by.prf_pulses),
            number(setup.cscan.and_then(|c| c.max_prf_hz).unwrap_or(f64::NAN)),
            seconds(by.prf * t)
        );
    } else if biggest == by.legs {
        let (tl, ml) = (&setup.transit_limits, &setup.limits);
        let [velocity, acceleration, jerk] = transition_keys(tl, ml);
        let (k, w) = explain_ticks(
            setup.retract_mm,
            tl,
            &KeyNames {
                length: "each retract and approach",
                length_key: Some("transitions.retract_mm"),
                velocity: &velocity,
                acceleration: &acceleration,
                jerk: &jerk,
                period: "motion.period_s",
            },
        );
        keys = k;
        why = w;
    } else {
        // as a line's refusal (`too_many_ticks`): the standoff named when it made the probe
        // paths over ten times the surface's length
        let long_probe = by.speed_length_mm > 10.0 * by.speed_surface_mm;
        let (k, w) = explain_ticks(
            by.speed_length_mm,
            &setup.limits,
            &KeyNames {
                length: if long_probe {
                    "the lines' probe paths (standoff included)"
                } else {
                    "the lines' probe paths"
                },
                length_key: long_probe.then_some("probe.standoff_mm"),
                velocity: "motion.max_velocity_mm_s",
                acceleration: "motion.max_acceleration_mm_s2",
                jerk: "motion.max_jerk_mm_s3",
                period: "motion.period_s",
            },
        );
        keys = k;
        why = w;
    }
    if let Some(index_mm) = setup
        .cscan
        .and_then(|c| c.index_mm)
        .filter(|_| interpolated)
    {
        keys = format!("cscan.index_mm, {keys}");
        return (keys, format!("lines every {index_mm} mm; {why}"));
    }
    (keys, why)
}
