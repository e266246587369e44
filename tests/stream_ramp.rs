//! The stop ramp (`stream::ramp`) from ticks all along a planned run and a linked scan:
//! continuous with what was commanded, keeping every rate limit the folder states (differenced
//! here, independently of the ramp's own check), ending at rest.

mod common;

use std::path::Path;

use lieplan::stream::ramp::{RampKind, Ramps, Rates, RunLimits};
use lieplan::stream::setpoints::{Setpoint, Setpoints};
use lieplan::RunFolder;

/// Every commanded value of one axis, with its limits.
fn check_axis(name: &str, values: &[f64], rates: Rates, dt: f64, from: usize) {
    let scale = values.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    let eps = f64::EPSILON * scale;
    for i in from.max(3)..values.len() {
        let d1 = (values[i] - values[i - 1]) / dt;
        let d2 = (values[i] - 2.0 * values[i - 1] + values[i - 2]) / (dt * dt);
        let d3 =
            (values[i] - 3.0 * values[i - 1] + 3.0 * values[i - 2] - values[i - 3]) / dt.powi(3);
        for (what, d, limit, round_off) in [
            ("speed", d1, rates.velocity, 4.0 * eps / dt),
            (
                "acceleration",
                d2,
                rates.acceleration,
                8.0 * eps / (dt * dt),
            ),
            ("jerk", d3, rates.jerk, 16.0 * eps / dt.powi(3)),
        ] {
            if let Some(l) = limit {
                assert!(
                    d.abs() <= l * (1.0 + 2e-9) + round_off,
                    "{name}: {what} {d} above {l} at command {i} of {}",
                    values.len()
                );
            }
        }
    }
}

fn ramps_of(dir: &Path) -> (Ramps, RunLimits, Setpoints) {
    let folder = RunFolder::open(dir).expect("a run");
    let setpoints = Setpoints::of_folder(&folder).expect("setpoints");
    let limits = RunLimits::of_folder(&folder).expect("limits");
    (Ramps::new(&setpoints, &limits), limits, setpoints)
}

fn stop_everywhere(dir: &Path, every: usize) -> [usize; 4] {
    let (ramps, limits, setpoints) = ramps_of(dir);
    let dt = setpoints.period_s;
    let n = setpoints.ticks.len();
    let mut kinds = [0usize; 4];
    for last in (0..n).step_by(every).chain([n - 2, n - 1]) {
        let ramp = ramps.stop(last);
        match ramp.kind {
            RampKind::AtRest => kinds[0] += 1,
            RampKind::Scaled { after_ticks: 0, .. } => kinds[1] += 1,
            RampKind::Scaled { .. } => kinds[2] += 1,
            RampKind::RunToRest { rest } => {
                kinds[3] += 1;
                eprintln!("run to rest from {last} to {rest}");
            }
        }
        let history: Vec<f64> = (0..3).map(|i| last.saturating_sub(2 - i) as f64).collect();
        let rest = ramp.rest(last);
        let times: Vec<f64> = history
            .iter()
            .chain(&ramp.times)
            .copied()
            .chain([rest; 3])
            .collect();
        assert!(
            times.windows(2).all(|w| w[0] <= w[1]),
            "the ramp from {last} goes back: {:?} {:?}",
            ramp.kind,
            &times[..times.len().min(8)]
        );
        let commanded: Vec<Setpoint> = times.iter().map(|&t| ramps.setpoint(t)).collect();
        // continuous with the run: the history is the run's own ticks
        for i in 0..3 {
            assert_eq!(commanded[i], setpoints.ticks[history[i] as usize]);
        }
        for j in 0..6 {
            let q: Vec<f64> = commanded.iter().map(|s| s.joints_deg[j]).collect();
            check_axis(
                &format!("J{} from tick {last} ({:?})", j + 1, ramp.kind),
                &q,
                limits.joints[j],
                dt,
                3,
            );
        }
        if setpoints.ticks[0].track_mm.is_some() {
            let v: Vec<f64> = commanded
                .iter()
                .map(|s| s.track_mm.unwrap_or(f64::NAN))
                .collect();
            check_axis(&format!("track from tick {last}"), &v, limits.track, dt, 3);
            let v: Vec<f64> = commanded
                .iter()
                .map(|s| s.rotary_deg.unwrap_or(f64::NAN))
                .collect();
            check_axis(
                &format!("rotary from tick {last}"),
                &v,
                limits.rotary,
                dt,
                3,
            );
        }
        // the path, under the limits of the phase of each commanded time
        let path: Vec<f64> = times.iter().map(|&t| ramps.path_mm(t)).collect();
        for i in 3..path.len() {
            // a difference across a phase boundary is held to the larger of the two limits
            let on: Vec<bool> = times[i - 3..=i]
                .iter()
                .map(|&t| setpoints.on_line[t as usize])
                .collect();
            let rates = match (on.iter().all(|&o| o), on.iter().all(|&o| !o)) {
                (true, _) => limits.path_line,
                (_, true) => limits.path_other,
                _ => {
                    let max = |a: Option<f64>, b: Option<f64>| Some(a?.max(b?));
                    Rates {
                        velocity: max(limits.path_line.velocity, limits.path_other.velocity),
                        acceleration: max(
                            limits.path_line.acceleration,
                            limits.path_other.acceleration,
                        ),
                        jerk: max(limits.path_line.jerk, limits.path_other.jerk),
                    }
                }
            };
            check_axis(
                &format!("path from tick {last} ({:?})", ramp.kind),
                &path[i - 3..=i],
                rates,
                dt,
                3,
            );
        }
        // at rest: the ramp's last commands repeat (held), and the rest is no further than the run
        assert!(rest <= (n - 1) as f64);
    }
    kinds
}

#[test]
fn a_plan_stops_anywhere_within_its_limits() {
    let out = common::scratch("stream_ramp_plan", common::Scratch::Absent);
    common::lieplan_ok(&[
        "plan",
        "examples/blade-section/blade-section.toml",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let kinds = stop_everywhere(&out, 97);
    eprintln!("plan: at rest, scaled at once, scaled later, run to rest: {kinds:?}");
    assert!(kinds[1] > 0, "most stops re-time at once: {kinds:?}");
}

#[test]
fn a_linked_scan_stops_anywhere_within_its_limits() {
    let out = common::scratch("stream_ramp_scan", common::Scratch::Absent);
    common::lieplan_ok(&[
        "scan",
        "examples/blade-wrap/blade-wrap.toml",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let kinds = stop_everywhere(&out, 13);
    eprintln!("scan: at rest, scaled at once, scaled later, run to rest: {kinds:?}");
    assert!(kinds[1] > 0, "most stops re-time at once: {kinds:?}");
}
