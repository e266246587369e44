//! The C-scan grid of a planned scan (docs/cscan.md): the lines' surface arc tables, their spacing
//! and place across the part, every line's pulses run once for the summary. The maths is in
//! [`crate::scan::cscan`]'s other files; this one only joins it to the planned lines.

use std::sync::Arc;

use rayon::prelude::*;

use crate::io::config::Cscan;
use crate::scan::axes::linked::LineAxes;
use crate::scan::error::ScanError;
use crate::scan::line::one::Planned;
use crate::scan::line::surface_arc::SurfaceArc;
use crate::scan::line::ProbeTable;
use crate::scan::setup::ScanSetup;

use super::pulses::{pulse_count, LinePulses, PulseLine, PulseStats};
use super::spacing::{pair_spacing, PairSpacing};
use super::summary::{self, CscanSummary, LineFacts};

/// What the grid keeps per line for writing `triggers.csv` later.
#[derive(Debug, Clone)]
pub(crate) struct GridLine {
    /// Its surface arc table when the line's tables are kept (`line/tables.rs`), else built
    /// again when its pulses are written.
    pub arc: Option<Arc<SurfaceArc>>,
    pub v_mm: f64,
    pub first_tick: u64,
}

/// The grid of the planned lines: per line its arc table, place and first tick, and the
/// summary block (the pairs' spacings and gaps, which the coverage map draws).
pub(crate) struct Grid {
    pub lines: Vec<GridLine>,
    pub summary: CscanSummary,
}

/// What the grid measures of one line: its surface length (its arc table's), the arc table
/// when the line's tables are kept, its pulses' statistics and its spacing to the next line.
struct LineGrid {
    length_mm: f64,
    arc: Option<Arc<SurfaceArc>>,
    stats: PulseStats,
    pair: Option<PairSpacing>,
}

/// The pulse line of a planned line, its tables given.
pub(crate) fn pulse_line<'a>(
    p: &Planned<'a>,
    (table, arc): (Arc<ProbeTable>, Arc<SurfaceArc>),
    line: usize,
    v_mm: f64,
    first_tick: u64,
    axes: LineAxes,
) -> PulseLine<'a> {
    PulseLine {
        geometry: p.geometry,
        table,
        arc,
        profile: p.plan.profile.clone(),
        line,
        v_mm,
        first_tick,
        axes,
    }
}

/// Refuses a pitch that would give more than [`crate::tol::MAX_TICKS`] pulses over the
/// lines' fitted sections (each line scans its whole section), before any line is planned.
///
/// # Errors
/// [`ScanError::Grid`] naming `cscan.pitch_mm`.
pub(crate) fn check_pulse_count(
    sections: &[crate::scan::sections::MeasuredSection],
    cscan: &Cscan,
) -> Result<(), ScanError> {
    let length: f64 = sections.iter().map(|s| s.curve.length_mm().abs()).sum();
    crate::scan::index::pulses_within(length, sections.len(), cscan, 1.0)
}

/// Measures the grid.
///
/// # Errors
/// Too many pulses ([`crate::tol::MAX_TICKS`], refused before any is computed, naming
/// `cscan.pitch_mm`), or the surface fails at a station or pulse.
pub(crate) fn measure(
    setup: &ScanSetup,
    cscan: &Cscan,
    planned: &[Planned<'_>],
    axes_at: &[LineAxes],
    first_ticks: &[u64],
    measured_sections: usize,
) -> Result<Grid, ScanError> {
    let surface_err = |i: usize| {
        let id = setup.sections[i].id;
        move |e| ScanError::Surface {
            line: i,
            section: id,
            source: e,
        }
    };
    // the pulses counted from the lines' surface lengths (the probe tables' Simpson sums of
    // |X'|, what the arc tables integrate again) and refused before any is computed
    let total: u64 = planned
        .iter()
        .map(|p| pulse_count(p.table.facts.surface_length_mm, cscan.pitch_mm))
        .fold(0u64, u64::saturating_add);
    if total > crate::tol::MAX_TICKS {
        return Err(ScanError::Grid {
            key: "cscan.pitch_mm",
            message: format!(
                "{} mm gives {total} pulses over {:.3} mm of lines, more than the {} allowed: give a larger pitch",
                cscan.pitch_mm,
                planned.iter().map(|p| p.table.facts.surface_length_mm).sum::<f64>(),
                crate::tol::MAX_TICKS
            ),
        });
    }
    // then each line's arc table, pulses and spacing to the next, from one build of its
    // tables (kept, or built for this pass and dropped after it: line/tables.rs)
    let n = planned.len();
    let per_line: Vec<LineGrid> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = &planned[i];
            let probe = p.table.probe(&p.geometry).map_err(surface_err(i))?;
            let arc = Arc::new(SurfaceArc::build(&p.geometry, &probe));
            let pair = (i + 1 < n)
                .then(|| {
                    pair_spacing(
                        &p.geometry,
                        &arc,
                        setup.sections[i + 1].curve.domain(),
                        cscan.pitch_mm,
                        cscan.beam_diameter_mm,
                        cscan.max_spacing_mm(),
                    )
                    .map_err(surface_err(i))
                })
                .transpose()?;
            let (length_mm, kept) = (arc.length_mm(), p.table.kept().then(|| Arc::clone(&arc)));
            // the statistics do not read the line's place or first tick (the rows do)
            let line = pulse_line(p, (probe, arc), i, 0.0, 0, axes_at[i].clone());
            let mut pulses = LinePulses::new(line, cscan.pitch_mm, setup.limits.period_s);
            for p in pulses.by_ref() {
                p.map_err(surface_err(i))?;
            }
            Ok(LineGrid {
                length_mm,
                arc: kept,
                stats: pulses.stats(),
                pair,
            })
        })
        .collect::<Vec<Result<_, ScanError>>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    let mut arcs = Vec::with_capacity(n);
    let (mut stats, mut pairs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for l in per_line {
        arcs.push((l.length_mm, l.arc));
        stats.push(l.stats);
        pairs.extend(l.pair);
    }
    // v_mm: 0 on line 0, then the mean spacing of each pair added
    let mut v = Vec::with_capacity(n);
    v.push(0.0);
    for p in &pairs {
        let last = v[v.len() - 1];
        v.push(last + p.mean_mm);
    }
    let facts: Vec<LineFacts> = planned
        .iter()
        .enumerate()
        .map(|(i, p)| LineFacts {
            section: setup.sections[i].id,
            v_mm: v[i],
            surface_length_mm: arcs[i].0,
            max_ratio: p.pulser.map_or(0.0, |(r, _)| r),
            pulser_speed_scale: p.pulser.map_or(1.0, |(_, s)| s),
        })
        .collect();
    let mut summary = summary::build(cscan, &facts, &stats, &pairs);
    summary.measured_sections = measured_sections;
    summary.interpolated_lines = setup
        .sections
        .iter()
        .enumerate()
        .filter_map(|(line, s)| {
            s.interpolated.map(|b| summary::InterpolatedLine {
                line,
                between_sections: b.sections,
                fraction: b.fraction,
            })
        })
        .collect();
    let lines = arcs
        .into_iter()
        .enumerate()
        .map(|(i, (_, arc))| GridLine {
            arc,
            v_mm: v[i],
            first_tick: first_ticks[i],
        })
        .collect();
    Ok(Grid { lines, summary })
}
