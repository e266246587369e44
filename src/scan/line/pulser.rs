//! A line's speed cap for the pulser (`cscan.max_prf_hz`): the surface runs faster than the
//! probe on a convex face, so pulses at a fixed surface pitch come faster than the tool's speed
//! suggests; the caps keep the pulse rate within the pulser's ([`pulser_speed_cap_mm_s`],
//! [`pulser_cuts`]).

use super::geometry::LineGeometry;
use super::probe_table::ProbeTable;
use super::surface_arc::surface_rate;

/// The ratio of the beam's surface speed to the tool's speed along its path,
/// dU/ds = |C'(u)| / (ds/dv), at probe arc length `s_mm` of the line (clamped to the line).
/// On a convex surface of radius R under a standoff h it is R/(R + h); on a concave one, more
/// than 1. The pulse rate at tool speed ṡ is ṡ·ratio/pitch, so the tool speed the pulser
/// allows at s is [`pulser_speed_cap_mm_s`]: a speed-limit term v_max(s) of the path.
#[cfg_attr(not(test), allow(dead_code))] // the per-point ratio that the tests hold the maximum to
pub fn surface_speed_ratio(line: &LineGeometry<'_>, table: &ProbeTable, s_mm: f64) -> f64 {
    let mut hint = 0;
    let v = table.invert(s_mm, &mut hint);
    let (_, ds_dv) = table.arc_at(v, &mut hint);
    surface_rate(line, v) / ds_dv
}

/// The largest [`surface_speed_ratio`] over the probe table's nodes and panel middles, and
/// the probe arc length where it occurs, mm.
pub fn max_surface_speed_ratio(line: &LineGeometry<'_>, table: &ProbeTable) -> (f64, f64) {
    let mut best = (0.0f64, 0.0);
    let mut hint = 0;
    let mut at = |v: f64, best: &mut (f64, f64)| {
        let (s, ds_dv) = table.arc_at(v, &mut hint);
        let r = surface_rate(line, v) / ds_dv;
        if r > best.0 {
            *best = (r, s);
        }
    };
    for w in table.v.windows(2) {
        at(w[0], &mut best);
        at(0.5 * (w[0] + w[1]), &mut best);
    }
    at(table.v[table.v.len() - 1], &mut best);
    best
}

/// The fraction of the pulser's speed cap that the planner aims at, so that the ticks'
/// rounding keeps the pulse rate within `max_prf_hz`.
pub const PULSER_MARGIN: f64 = 1.0 - 1e-6;

/// The pulser's limit as a speed limit along the line (`slowdown = "local"`): on each panel of
/// the probe table the cap pitch·max_prf / ratio at the largest [`surface_speed_ratio`] of its
/// ends and middle (less 1e-6, so that the ticks keep it), collected on at most
/// [`crate::profile::MAX_INTERVALS`] bins; only the caps below nothing else are kept by the
/// caller's speed limit.
pub fn pulser_cuts(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    pitch_mm: f64,
    max_prf_hz: f64,
) -> Vec<crate::profile::Cut> {
    let mut bins = crate::profile::CapBins::new(table.length_mm(), table.v.len() as u64);
    let mut hint = 0;
    let mut ratio_at = |v: f64| {
        let (s, ds_dv) = table.arc_at(v, &mut hint);
        (s, surface_rate(line, v) / ds_dv)
    };
    let Some(&v0) = table.v.first() else {
        return Vec::new();
    };
    // each node's ratio once: a panel's end is the next one's start
    let (mut s0, mut r0) = ratio_at(v0);
    for w in table.v.windows(2) {
        let (_, rm) = ratio_at(0.5 * (w[0] + w[1]));
        let (s1, r1) = ratio_at(w[1]);
        let cap = pulser_speed_cap_mm_s(pitch_mm, max_prf_hz, r0.max(rm).max(r1)) * PULSER_MARGIN;
        bins.lower(s0, s1, cap, crate::profile::Binding::Pulser);
        (s0, r0) = (s1, r1);
    }
    bins.cuts()
}

/// The tool speed at which the pulses come at `max_prf_hz`: pitch·max_prf / ratio, mm/s
/// (ratio = [`surface_speed_ratio`]).
pub fn pulser_speed_cap_mm_s(pitch_mm: f64, max_prf_hz: f64, ratio: f64) -> f64 {
    pitch_mm * max_prf_hz / ratio
}
