//! summary.json's `cscan` block (docs/cscan.md): the pulses, the pulse rate against the pulser, the
//! lines' spacing against the beam, the gaps and the covered fraction.

use serde::Serialize;

use crate::io::config::Cscan;
use crate::scan::checks::RateCheck;

use super::pulses::PulseStats;
use super::spacing::{Gap, PairSpacing};

/// Where a spacing was found: the pair of lines, u on the first, the surface point.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SpacingAt {
    /// The spacing, mm.
    pub spacing_mm: f64,
    /// The pair (i, i+1).
    pub lines: [usize; 2],
    /// Surface arc length on line i from its start, mm.
    pub u_mm: f64,
    /// The surface point on line i (part frame), mm.
    pub point_mm: [f64; 3],
}

/// The surface spacing of neighbouring lines over every pair.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct LineSpacing {
    /// Smallest spacing and where.
    pub min: SpacingAt,
    /// Largest spacing and where.
    pub max: SpacingAt,
    /// The largest spacing that keeps the overlap, beam_diameter·(1 − overlap), mm.
    pub allowed_mm: f64,
}

/// One line's pulses.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CscanLine {
    /// Line number in scan order.
    pub line: usize,
    /// The `section` column of scan.csv for this line.
    pub section: i64,
    /// The line's place across the part, mm (docs/cscan.md).
    pub v_mm: f64,
    /// Surface length of the beam's path, mm.
    pub surface_length_mm: f64,
    /// Pulses on the line.
    pub pulses: u64,
    /// Largest surface speed over its ticks, mm/s.
    pub max_surface_speed_mm_s: f64,
    /// That speed / pitch, Hz.
    pub pulse_rate_hz: f64,
    /// Largest surface speed / tool speed along the line (R/(R + h) on a convex radius R).
    pub max_surface_speed_ratio: f64,
    /// Factor applied to the line's speed limit so that the pulses keep `max_prf_hz`
    /// (the acceleration limit by its square); 1 when not slowed for the pulser.
    pub pulser_speed_scale: f64,
}

/// The `cscan` block.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CscanSummary {
    /// `cscan.pitch_mm`: one pulse every this much of the beam's path on the surface, mm.
    pub pitch_mm: f64,
    /// Beam diameter, mm.
    pub beam_diameter_mm: f64,
    /// Overlap of neighbouring beams, as a fraction of the diameter.
    pub overlap: f64,
    /// Index between lines, mm (null: one line per measured section).
    pub index_mm: Option<f64>,
    /// Pulses in all.
    pub pulses: u64,
    /// Pulses per line, in scan order.
    pub pulses_per_line: Vec<u64>,
    /// Largest |arc length between neighbouring pulses − pitch|, mm.
    pub max_spacing_error_mm: f64,
    /// The pulse rate needed (largest surface speed / pitch), Hz, against `max_prf_hz`.
    pub pulse_rate_hz: RateCheck,
    /// Largest surface speed over the scan lines, mm/s.
    pub max_surface_speed_mm_s: f64,
    /// The surface spacing between neighbouring lines (null with fewer than two lines that
    /// face each other).
    pub line_spacing: Option<LineSpacing>,
    /// Fraction of the area between the first and the last line seen by a footprint.
    pub covered_fraction: f64,
    /// Every place where neighbouring lines are further apart than the overlap allows.
    pub gaps: Vec<Gap>,
    /// Measured sections in the config.
    pub measured_sections: usize,
    /// The lines interpolated by `index_mm` (empty without it), in scan order.
    pub interpolated_lines: Vec<InterpolatedLine>,
    /// Per line.
    pub per_line: Vec<CscanLine>,
}

/// A line interpolated between measured sections (`cscan.index_mm`).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct InterpolatedLine {
    /// Its line number (also its `section` in scan.csv).
    pub line: usize,
    /// The ids of the measured sections it lies between.
    pub between_sections: [i64; 2],
    /// Its place between them, (v − v_a)/(v_b − v_a).
    pub fraction: f64,
}

/// Per line, what [`build`] needs besides the pulses' stats.
#[derive(Debug, Clone, Copy)]
pub struct LineFacts {
    pub section: i64,
    pub v_mm: f64,
    pub surface_length_mm: f64,
    pub max_ratio: f64,
    pub pulser_speed_scale: f64,
}

/// The block from the settings, the lines' facts and pulse stats, and the pairs' spacings.
pub fn build(
    cscan: &Cscan,
    lines: &[LineFacts],
    stats: &[PulseStats],
    pairs: &[PairSpacing],
) -> CscanSummary {
    let per_line: Vec<CscanLine> = lines
        .iter()
        .zip(stats)
        .enumerate()
        .map(|(i, (f, s))| CscanLine {
            line: i,
            section: f.section,
            v_mm: f.v_mm,
            surface_length_mm: f.surface_length_mm,
            pulses: s.pulses,
            max_surface_speed_mm_s: s.max_surface_speed_mm_s,
            pulse_rate_hz: s.max_surface_speed_mm_s / cscan.pitch_mm,
            max_surface_speed_ratio: f.max_ratio,
            pulser_speed_scale: f.pulser_speed_scale,
        })
        .collect();
    let max_speed = stats
        .iter()
        .map(|s| s.max_surface_speed_mm_s)
        .fold(0.0, f64::max);
    let at = |p: &PairSpacing, d: f64, (u, x): (f64, nalgebra::Vector3<f64>)| SpacingAt {
        spacing_mm: d,
        lines: [p.line, p.line + 1],
        u_mm: u,
        point_mm: [x.x, x.y, x.z],
    };
    let mut spacing: Option<LineSpacing> = None;
    for p in pairs.iter().filter(|p| p.stations > 0) {
        let s = spacing.get_or_insert(LineSpacing {
            min: at(p, p.min_mm, p.min_at),
            max: at(p, p.max_mm, p.max_at),
            allowed_mm: cscan.max_spacing_mm(),
        });
        if p.min_mm < s.min.spacing_mm {
            s.min = at(p, p.min_mm, p.min_at);
        }
        if p.max_mm > s.max.spacing_mm {
            s.max = at(p, p.max_mm, p.max_at);
        }
    }
    let area: f64 = pairs.iter().map(|p| p.area_mm2).sum();
    let unseen: f64 = pairs.iter().map(|p| p.unseen_mm2).sum();
    CscanSummary {
        pitch_mm: cscan.pitch_mm,
        beam_diameter_mm: cscan.beam_diameter_mm,
        overlap: cscan.overlap,
        index_mm: cscan.index_mm,
        pulses: stats.iter().map(|s| s.pulses).sum(),
        pulses_per_line: stats.iter().map(|s| s.pulses).collect(),
        max_spacing_error_mm: stats
            .iter()
            .map(|s| s.max_spacing_error_mm)
            .fold(0.0, f64::max),
        // the surface speed is a difference of arc lengths: ε·U/T of round-off
        pulse_rate_hz: RateCheck::measured(max_speed / cscan.pitch_mm, cscan.max_prf_hz, 1e-9),
        max_surface_speed_mm_s: max_speed,
        line_spacing: spacing,
        covered_fraction: if area > 0.0 {
            (1.0 - unseen / area).clamp(0.0, 1.0)
        } else {
            1.0
        },
        gaps: pairs.iter().flat_map(|p| p.gaps.iter().copied()).collect(),
        measured_sections: lines.len(),
        interpolated_lines: Vec::new(),
        per_line,
    }
}

/// The warnings of the block: each gap, and the pulse rate over the pulser's limit.
pub fn warnings(s: &CscanSummary) -> Vec<String> {
    let mut w = Vec::new();
    let allowed = s.beam_diameter_mm * (1.0 - s.overlap);
    for g in &s.gaps {
        w.push(format!(
            "cscan: lines {} and {} are up to {:.4} mm further apart than beam_diameter_mm·(1 − overlap) = {allowed:.4} mm from u = {:.3} to {:.3} mm along line {}: a strip the beams do not cover with the overlap asked (give cscan.index_mm to add lines)",
            g.lines[0], g.lines[1], g.width_mm, g.u_mm[0], g.u_mm[1], g.lines[0]
        ));
    }
    if !s.pulse_rate_hz.within {
        if let Some(limit) = s.pulse_rate_hz.limit {
            w.push(format!(
                "cscan: the pulses need {:.3} Hz, over cscan.max_prf_hz = {limit} Hz",
                s.pulse_rate_hz.max
            ));
        }
    }
    for l in &s.per_line {
        if l.pulser_speed_scale < 1.0 {
            w.push(format!(
                "line {} (section {}): slowed for the pulser to {:.6} of the speed limit where the surface moves fastest under the beam ({:.4} times the tool's speed), so that the pulse rate over cscan.pitch_mm stays within cscan.max_prf_hz",
                l.line, l.section, l.pulser_speed_scale, l.max_surface_speed_ratio
            ));
        }
    }
    if s.pitch_mm > s.beam_diameter_mm {
        w.push(format!(
            "cscan: pitch_mm = {} is larger than beam_diameter_mm = {}: the footprints along a line do not touch",
            s.pitch_mm, s.beam_diameter_mm
        ));
    }
    w
}
