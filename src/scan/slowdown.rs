//! `robot.auto_slow = true` in a scan: the lines on which a joint would break its speed or
//! acceleration limit are slowed, locally (`motion.slowdown = "local"`, the default: the
//! ticks that broke a limit cap the line's speed there by the factor they ask for) or as a
//! whole (`"whole-line"`: that line's speed limit scaled by it, its acceleration by its
//! square), and the scan is planned again, until every joint keeps its limits.
//!
//! The joints are followed over the whole stitched scan (lines and legs, one continuous arm
//! motion), so a dry run of the scan's ticks finds the violations: qd_k = (q_k − q_{k−1})/T
//! and qdd_k = (qd_k − qd_{k−1})/T, the follower's own backward differences
//! ([`JointDifferences`]). The caps a violation asks for and the whole-line factor are the
//! plans' own ([`lower_for_violation`], [`joint_speed_scale`]). A violation on a
//! transition leg is not slowed (the transitions have their own limits,
//! `[transitions] max_velocity_mm_s` and `max_acceleration_mm_s2`): the scan is refused,
//! naming it, as without auto_slow.

use std::collections::HashMap;

use crate::io::config::SlowdownKind;
use crate::planner::{lower_for_violation, CAP_MARGIN};
use crate::profile::{CapBins, Cut, SpeedLimit, MAX_INTERVALS};
use crate::robot::{joint_speed_scale, JointDifferences, Robot};
use crate::tick::Phase;

use super::error::ScanError;
use super::legs::Leg;
use super::line::LineSlowing;
use super::setup::ScanSetup;
use super::ticks::{self, LineRef};

/// Rounds of replanning the scan before the last violation is reported as it is.
pub(crate) const ROBOT_ROUNDS: usize = 16;

/// A dry run of the stitched scan through the robot; for every line with a tick beyond a
/// joint's speed or acceleration limit, adds to `slowing` what removes it. Returns true when
/// some line was slowed further (false: nothing to slow, or only legs or positions break a
/// limit, which the verdict then refuses).
pub(crate) fn slow_for_robot(
    setup: &ScanSetup,
    robot: &Robot,
    lines: Vec<LineRef<'_>>,
    legs: &[Leg],
    slowing: &mut [LineSlowing],
    round: usize,
) -> Result<bool, ScanError> {
    let period = setup.limits.period_s;
    let line_of: HashMap<i64, usize> = setup
        .sections
        .iter()
        .enumerate()
        .map(|(i, s)| (s.id, i))
        .collect();
    let profiles: Vec<_> = lines.iter().map(|l| l.profile.clone()).collect();
    // one bin grid per line whatever the round (the table's panels), so that the caps of
    // successive rounds share their nodes
    let bin_counts: Vec<u64> = lines
        .iter()
        .map(|l| (l.table.facts.panels as u64).max(64))
        .collect();
    let mut bins: Vec<Option<CapBins>> = vec![None; lines.len()];
    let mut scales = vec![1.0f64; lines.len()];
    let mut ticks = ticks::ticks(setup, Some(robot), lines, legs)?;
    let mut differences = JointDifferences::new(period);
    let (mut line, mut j) = (None::<usize>, 0u64);
    for tick in ticks.by_ref() {
        let Some(q) = tick.joints_rad else { break };
        if tick.phase == Phase::Scan {
            let here = line_of.get(&tick.section).copied();
            if line != here || j == 0 && line.is_none() {
                line = here;
                j = 0;
            }
        } else {
            line = None;
            j = 0;
        }
        let joints = differences.push(q);
        if let (Some(i), true) = (line, j >= 1) {
            let p = &profiles[i];
            let (s0, s1) = (p.distance_mm(j - 1), p.distance_mm(j));
            let s_before = p.distance_mm(j.saturating_sub(2));
            let v_tick = (s1 - s0) / period;
            for jt in 0..6 {
                let (rv, ra) = joints.ratios(robot, jt);
                if rv <= 1.0 && ra.is_none_or(|ra| ra <= 1.0) {
                    continue;
                }
                scales[i] = scales[i].min(joint_speed_scale(rv, ra) * CAP_MARGIN);
                let b = bins[i].get_or_insert_with(|| CapBins::new(p.length_mm, bin_counts[i]));
                lower_for_violation(b, jt, v_tick, [s_before, s0, s1], (rv, ra));
            }
        }
        if tick.phase == Phase::Scan {
            j += 1;
        }
    }
    if ticks.error().is_some() {
        // the scan's own pass meets the same error and reports it
        return Ok(false);
    }
    let mut changed = false;
    for (i, s) in slowing.iter_mut().enumerate() {
        match setup.slowdown {
            SlowdownKind::Local => {
                if let Some(b) = &bins[i] {
                    s.cuts = compact(&s.cuts, &b.cuts(), profiles[i].length_mm);
                    changed = true;
                }
                // caps only move a joint acceleration that the path's own acceleration
                // causes: after half the rounds, the line's speed limit is scaled too
                if round >= ROBOT_ROUNDS / 2 && scales[i] < 1.0 {
                    s.scale *= scales[i];
                    changed = true;
                }
            }
            SlowdownKind::WholeLine => {
                if scales[i] < 1.0 {
                    // relative to the speed v' actually planned (≤ the scaled limit, and lower
                    // still where the angular limit slowed the line): the new limit falls below
                    // v', so the quantised profile gains a tick rather than staying as it was
                    let planned = profiles[i].velocity_mm_s / setup.limits.max_velocity_mm_s;
                    s.scale = s.scale.min(planned) * scales[i];
                    changed = true;
                }
            }
        }
    }
    Ok(changed)
}

/// The cuts `old` and `new` as one speed limit over [0, `length_mm`], merged and coarsened to
/// at most [`MAX_INTERVALS`] intervals (each keeping its lowest cap), as cuts: the rounds'
/// caps stay bounded in memory and can only slow the line.
fn compact(old: &[Cut], new: &[Cut], length_mm: f64) -> Vec<Cut> {
    const OPEN: f64 = f64::MAX;
    let Ok(free) = SpeedLimit::uniform(length_mm, OPEN) else {
        return old.iter().chain(new).copied().collect();
    };
    let limit = free
        .lowered(old)
        .lowered(new)
        .merged()
        .coarsened(MAX_INTERVALS);
    limit
        .nodes_mm()
        .windows(2)
        .zip(limit.caps_mm_s().iter().zip(limit.bindings()))
        .filter(|(_, (&c, _))| c < OPEN)
        .map(|(w, (&c, &b))| Cut {
            from_mm: w[0],
            to_mm: w[1],
            cap_mm_s: c,
            binding: b,
        })
        .collect()
}
