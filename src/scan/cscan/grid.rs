//! The C-scan grid of a planned scan (docs/cscan.md): the lines' surface arc tables, their spacing
//! and place across the part, every line's pulses run once for the summary. The maths is in
//! [`crate::scan::cscan`]'s other files; this one only joins it to the planned lines.

use rayon::prelude::*;

use crate::io::config::Cscan;
use crate::scan::axes::linked::LineAxes;
use crate::scan::error::ScanError;
use crate::scan::line::one::Planned;
use crate::scan::line::surface_arc::SurfaceArc;
use crate::scan::setup::ScanSetup;

use super::pulses::{pulse_count, LinePulses, PulseLine, PulseStats};
use super::spacing::{pair_spacing, PairSpacing};
use super::summary::{self, CscanSummary, LineFacts};

/// What the grid keeps per line for writing `triggers.csv` later.
#[derive(Debug, Clone)]
pub(crate) struct GridLine {
    pub arc: SurfaceArc,
    pub v_mm: f64,
    pub first_tick: u64,
}

/// The grid of the planned lines: per line its arc table, place and first tick, the pairs'
/// spacings (for the coverage map) and the summary block.
pub(crate) struct Grid {
    pub lines: Vec<GridLine>,
    pub pairs: Vec<PairSpacing>,
    pub summary: CscanSummary,
}

/// The pulse line of a planned line.
pub(crate) fn pulse_line<'a>(
    p: &'a Planned<'a>,
    arc: &'a SurfaceArc,
    line: usize,
    v_mm: f64,
    first_tick: u64,
    axes: LineAxes,
) -> PulseLine<'a> {
    PulseLine {
        geometry: p.geometry,
        table: &p.table,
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
    let total = length / cscan.pitch_mm + sections.len() as f64;
    if total.is_finite() && total <= crate::tol::MAX_TICKS as f64 {
        return Ok(());
    }
    Err(ScanError::Grid {
        key: "cscan.pitch_mm",
        message: format!(
            "{} mm gives about {total:.4e} pulses over {length:.3} mm of lines, more than the {} allowed: give a larger pitch",
            cscan.pitch_mm,
            crate::tol::MAX_TICKS
        ),
    })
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
    let arcs: Vec<SurfaceArc> = planned
        .par_iter()
        .map(|p| SurfaceArc::build(&p.geometry, &p.table))
        .collect();
    let total: u64 = arcs
        .iter()
        .map(|a| pulse_count(a.length_mm(), cscan.pitch_mm))
        .fold(0u64, u64::saturating_add);
    if total > crate::tol::MAX_TICKS {
        return Err(ScanError::Grid {
            key: "cscan.pitch_mm",
            message: format!(
                "{} mm gives {total} pulses over {:.3} mm of lines, more than the {} allowed: give a larger pitch",
                cscan.pitch_mm,
                arcs.iter().map(SurfaceArc::length_mm).sum::<f64>(),
                crate::tol::MAX_TICKS
            ),
        });
    }
    let surface_err = |i: usize| {
        let id = setup.sections[i].id;
        move |e| ScanError::Surface {
            line: i,
            section: id,
            source: e,
        }
    };
    let n = planned.len();
    let pairs: Vec<PairSpacing> = (0..n.saturating_sub(1))
        .into_par_iter()
        .map(|i| {
            pair_spacing(
                &planned[i].geometry,
                &arcs[i],
                setup.sections[i + 1].curve.domain(),
                cscan.pitch_mm,
                cscan.beam_diameter_mm,
                cscan.max_spacing_mm(),
            )
            .map_err(surface_err(i))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    // v_mm: 0 on line 0, then the mean spacing of each pair added
    let mut v = Vec::with_capacity(n);
    v.push(0.0);
    for p in &pairs {
        let last = v[v.len() - 1];
        v.push(last + p.mean_mm);
    }
    let stats: Vec<PulseStats> = (0..n)
        .into_par_iter()
        .map(|i| {
            let line = pulse_line(
                &planned[i],
                &arcs[i],
                i,
                v[i],
                first_ticks[i],
                axes_at[i].clone(),
            );
            let mut pulses = LinePulses::new(line, cscan.pitch_mm, setup.limits.period_s);
            for p in pulses.by_ref() {
                p.map_err(surface_err(i))?;
            }
            Ok(pulses.stats())
        })
        .collect::<Vec<Result<_, ScanError>>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    let facts: Vec<LineFacts> = planned
        .iter()
        .enumerate()
        .map(|(i, p)| LineFacts {
            section: setup.sections[i].id,
            v_mm: v[i],
            surface_length_mm: arcs[i].length_mm(),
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
        .map(|(i, arc)| GridLine {
            arc,
            v_mm: v[i],
            first_tick: first_ticks[i],
        })
        .collect();
    Ok(Grid {
        lines,
        pairs,
        summary,
    })
}
