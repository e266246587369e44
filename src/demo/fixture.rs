//! A synthetic plan for tests, benches and examples of the report: the paper's poses
//! (eqs. 31-32, the latter corrected), the demo's parabola z = κx² as the section, the three
//! methods planned on the quantised trapezoid, and — when asked — a made-up six-joint arm
//! whose joints follow the path fraction smoothly. Everything goes through the same
//! [`Recorder`] and [`Summary`] a real run fills, so the report drawn from it is a real one.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::analysis::{self, Comparison, Sample, Track};
use crate::demo;
use crate::io::summary::{FitSummary, PoseSummary, RequestedLimits, Summary};
use crate::orientation::{Method, Methods};
use crate::profile::{Limits, Profile};
use crate::report::PaperRow;
use crate::report::{JointLimitsForPlot, Recorder, ReportError, ReportInput, DEFAULT_COLUMNS};
use crate::robot::{RobotChecks, RobotReport};
use crate::{so3, tol};

/// What to plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticPlan {
    /// Arc length of the section, mm (centred on the parabola's vertex).
    pub length_mm: f64,
    /// Speed limit, mm/s.
    pub max_velocity_mm_s: f64,
    /// Acceleration limit, mm/s².
    pub max_acceleration_mm_s2: f64,
    /// Controller period, s.
    pub period_s: f64,
    /// Whether a (synthetic) robot follows the plan.
    pub robot: bool,
    /// Recorder bins.
    pub columns: usize,
}

impl SyntheticPlan {
    /// The paper's section 4: 1004.9 mm at 100 mm/s and 100 mm/s², T = 1 ms, so N = 11049
    /// (11,050 ticks), three methods, with the robot.
    pub fn demo() -> SyntheticPlan {
        SyntheticPlan {
            length_mm: demo::LENGTH_MM,
            max_velocity_mm_s: 100.0,
            max_acceleration_mm_s2: 100.0,
            period_s: 1e-3,
            robot: true,
            columns: DEFAULT_COLUMNS,
        }
    }
}

/// A planned, recorded synthetic run: everything a [`ReportInput`] borrows.
pub struct Fixture {
    /// The summary a real run of this plan would write to `summary.json`.
    pub summary: Summary,
    /// The report's series, recorded tick by tick as a real run records them.
    pub recorder: Recorder,
    /// "Measured" points on the parabola every 0.5 mm of arc (or 200 over a shorter section).
    pub points: Vec<Vector3<f64>>,
    /// The parabola sampled at 2001 points over the points' range.
    pub curve_samples: Vec<Vector3<f64>>,
    /// The demo's comparison with the paper, from this summary.
    pub paper_table: Vec<PaperRow>,
    /// File names a run would write beside the report.
    pub files: Vec<String>,
}

impl Fixture {
    /// The report input of this run.
    pub fn input(&self) -> ReportInput<'_> {
        ReportInput {
            summary: &self.summary,
            recorder: &self.recorder,
            points: &self.points,
            curve_samples: self.curve_samples.clone(),
            paper_table: Some(&self.paper_table),
            files: self.files.clone(),
            title: "lieplan report: synthetic plan on the paper's poses".to_string(),
            view: None,
        }
    }
}

/// Position limits of the synthetic arm, deg.
const LIMITS_DEG: [[f64; 2]; 6] = [
    [-170.0, 170.0],
    [-120.0, 120.0],
    [-150.0, 150.0],
    [-185.0, 185.0],
    [-125.0, 125.0],
    [-350.0, 350.0],
];
/// Speed limits, deg/s.
const SPEED_DEG_S: [f64; 6] = [156.0, 156.0, 176.0, 343.0, 362.0, 512.0];
/// Joints at l = 0 and their travel to l = 1, deg.
const Q0_DEG: [f64; 6] = [12.0, -24.0, 38.0, -6.0, 52.0, 4.0];
const TRAVEL_DEG: [f64; 6] = [26.0, 11.0, -17.0, 9.0, -14.0, 41.0];

fn parabola(s_from_vertex_mm: f64) -> Vector3<f64> {
    let x = demo::parabola_x_at_arc(s_from_vertex_mm);
    Vector3::new(x, 0.0, demo::KAPPA_PER_MM * x * x)
}

/// Plans and records `plan`. Fails only for limits the profile refuses.
pub fn synthetic(plan: &SyntheticPlan) -> Result<Fixture, ReportError> {
    let limits = Limits {
        period_s: plan.period_s,
        max_velocity_mm_s: plan.max_velocity_mm_s,
        max_acceleration_mm_s2: plan.max_acceleration_mm_s2,
        max_jerk_mm_s3: None,
    };
    let profile =
        Profile::new(plan.length_mm, &limits).map_err(|e| ReportError::Fixture(e.to_string()))?;
    let pose = |m: &[[f64; 3]; 3]| {
        so3::try_from_matrix(&demo::matrix(m), tol::USER_MATRIX_ORTHOGONALITY)
            .map_err(|e| ReportError::Fixture(e.to_string()))
    };
    let start = pose(&demo::A0)?;
    let end = pose(&demo::AN)?;
    let [primary, rivals @ ..] = Method::ALL;
    let methods = Methods::new(primary, rivals);
    let interpolators = methods.each(|m| m.interpolator(&start, &end));
    let n = profile.n();
    let period = profile.period_s;
    let joint_limits = JointLimitsForPlot {
        position_rad: LIMITS_DEG.map(|[a, b]| [a.to_radians(), b.to_radians()]),
        velocity_rad_s: SPEED_DEG_S.map(f64::to_radians),
        acceleration_rad_s2: None,
    };
    let mut recorder = Recorder::new(
        n,
        period,
        &methods,
        &start,
        &end,
        plan.robot.then_some(joint_limits),
    )
    .with_columns(plan.columns);
    let mut tracks = methods.each(|m| Track::new(m, period, &start, &end));
    // each rival against the primary
    let mut comparisons = vec![Comparison::new(); methods.rivals.len()];
    let half = 0.5 * plan.length_mm;
    let mut samples = methods.each(|_| Sample::at_rest(&start));
    let mut distances = vec![0.0; methods.rivals.len()];
    let mut q_prev: Option<[f64; 6]> = None;
    let (mut speed_ratio, mut speed_joint, mut speed_tick) = (0.0f64, None, None);
    let (mut min_q5, mut min_q5_tick) = (f64::INFINITY, None);
    for k in 0..=n {
        let s_mm = profile.distance_mm(k);
        let l = profile.fraction(k);
        let v = profile.speed_mm_s(k);
        let position = parabola(s_mm - half);
        samples.primary = tracks.primary.push(interpolators.primary.pose(l));
        for (i, interp) in interpolators.rivals.iter().enumerate() {
            let r = interp.pose(l);
            samples.rivals[i] = tracks.rivals[i].push(r);
            distances[i] = comparisons[i].push(k, &samples.primary.rotation, &r);
        }
        let joints = plan.robot.then(|| {
            let wobble = (std::f64::consts::TAU * 2.0 * l).sin();
            let q: [f64; 6] = std::array::from_fn(|j| {
                (Q0_DEG[j] + TRAVEL_DEG[j] * l + 0.8 * (j as f64 + 1.0) * wobble * l * (1.0 - l))
                    .to_radians()
            });
            let qd: [f64; 6] = match q_prev {
                Some(p) => std::array::from_fn(|j| (q[j] - p[j]) / period),
                None => [0.0; 6],
            };
            (q, qd)
        });
        if let Some((q, qd)) = &joints {
            for (j, (qd, limit)) in qd.iter().zip(&joint_limits.velocity_rad_s).enumerate() {
                let r = qd.abs() / limit;
                if r > speed_ratio {
                    speed_ratio = r;
                    speed_joint = Some(j + 1);
                    speed_tick = Some(k);
                }
            }
            let q5 = q[4].to_degrees().abs();
            let bend = q5.min(180.0 - q5);
            if bend < min_q5 {
                min_q5 = bend;
                min_q5_tick = Some(k);
            }
            q_prev = Some(*q);
        }
        recorder.push_tick(
            k,
            v,
            &position,
            &samples,
            &distances,
            joints.as_ref().map(|(q, qd)| (q, qd)),
        );
    }

    let geodesic = so3::distance(&start, &end);
    let analysis = tracks.map(|t| t.finish(geodesic));
    let coplanarity_residual = analysis.primary.coplanarity_residual;
    let analysis = analysis.into_vec();
    let mut warnings = analysis::warnings(&start, &end, &analysis);
    let step = if plan.length_mm >= 100.0 {
        demo::LASER_STEP_MM
    } else {
        plan.length_mm / 200.0
    };
    let count = (plan.length_mm / step).floor() as usize;
    let mut points: Vec<Vector3<f64>> = (0..=count)
        .map(|i| {
            // a laser's noise, deterministic: ±2 µm
            let noise = 0.002 * (i as f64 * 12.9898).sin();
            parabola(-half + i as f64 * step) + Vector3::new(0.0, 0.0, noise)
        })
        .collect();
    if half - (-half + count as f64 * step) > 1e-9 {
        points.push(parabola(half));
    }
    let (x0, x1) = (
        demo::parabola_x_at_arc(-half),
        demo::parabola_x_at_arc(half),
    );
    let curve_samples: Vec<Vector3<f64>> = (0..=2000)
        .map(|i| {
            let x = x0 + (x1 - x0) * i as f64 / 2000.0;
            Vector3::new(x, 0.0, demo::KAPPA_PER_MM * x * x)
        })
        .collect();
    let residuals: Vec<f64> = points
        .iter()
        .map(|p| (p.z - demo::KAPPA_PER_MM * p.x * p.x).abs())
        .collect();
    let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len().max(1) as f64).sqrt();
    let max_residual = residuals.iter().copied().fold(0.0, f64::max);
    let (p0, pn) = (parabola(-half), parabola(half));
    let robot = plan.robot.then(|| {
        warnings.push("synthetic robot: the joints are made up, not solved by IK".to_string());
        let mut robot = crate::robot::Robot::from_config(&crate::robot::demo_robot_config())
            .map_err(|e| ReportError::Fixture(e.to_string()))?
            .params_summary();
        robot.model = "synthetic six-axis arm (report fixture)".to_string();
        robot.limits_source = "config".to_string();
        robot.joint_limits_deg = LIMITS_DEG;
        robot.max_joint_velocity_deg_s = SPEED_DEG_S;
        robot.max_joint_acceleration_deg_s2 = None;
        robot.singularity_threshold_deg = 5.0;
        Ok::<_, ReportError>(RobotReport {
            robot,
            checks: RobotChecks {
                ticks: n + 1,
                max_joint_speed_ratio: speed_ratio,
                max_joint_speed_joint: speed_joint,
                max_joint_speed_tick: speed_tick,
                speed_scale: if speed_ratio > 1.0 {
                    1.0 / speed_ratio
                } else {
                    1.0
                },
                min_abs_q5_deg: min_q5.is_finite().then_some(min_q5),
                min_abs_q5_tick: min_q5_tick,
                ..RobotChecks::empty(5.0)
            },
            fk_coplanarity_residual: None,
        })
    });
    let robot = robot.transpose()?;
    let mut summary = Summary {
        schema_version: crate::io::summary::SCHEMA_VERSION,
        // computed from the other fields below
        verdict: crate::io::verdict::Verdict {
            kind: crate::io::verdict::VerdictKind::Pass,
            binding: String::new(),
        },
        n,
        n_accel: profile.n_accel,
        n_cruise: profile.n_cruise,
        period_s: period,
        length_mm: profile.length_mm,
        duration_s: profile.duration_s(),
        velocity_mm_s: profile.velocity_mm_s,
        acceleration_mm_s2: profile.acceleration_mm_s2,
        s_curve: None,
        slowdown: None,
        requested: RequestedLimits {
            period_s: plan.period_s,
            max_velocity_mm_s: plan.max_velocity_mm_s,
            max_acceleration_mm_s2: plan.max_acceleration_mm_s2,
            max_jerk_mm_s3: None,
            speed_scale: 1.0,
        },
        method: methods.primary,
        methods_planned: methods.all().collect(),
        start: PoseSummary::of(&start),
        end: PoseSummary::of(&end),
        geodesic_distance_rad: geodesic,
        coplanarity_residual,
        rotation_travelled_rad: analysis
            .iter()
            .map(|a| (a.method.to_string(), a.rotation_travelled_rad))
            .collect::<BTreeMap<_, _>>(),
        comparison: methods
            .rivals
            .iter()
            .zip(&comparisons)
            .map(|(m, c)| (m.name().to_string(), *c))
            .collect(),
        analysis,
        fit: Some(FitSummary {
            points: points.len(),
            quality: crate::io::summary::FitQuality {
                kind: crate::path::FitKind::Polynomial,
                degree: Some(2),
                closed: false,
                rms_mm: rms,
                max_mm: max_residual,
                points_read: points.len(),
                points_used: points.len(),
                points_rejected: 0,
                rejected_lines: Vec::new(),
                points_suspect: 0,
                suspect_lines: Vec::new(),
                outliers: None,
                smoothing: None,
            },
            curve_length_mm: plan.length_mm,
            length_mm: plan.length_mm,
            start_mm: [p0.x, p0.y, p0.z],
            end_mm: [pn.x, pn.y, pn.z],
        }),
        robot,
        warnings,
    };
    summary.verdict = summary.computed_verdict();
    let paper_table = demo::paper_table(&summary);
    let mut files: Vec<String> = methods
        .all()
        .map(|m| format!("trajectory-{}.csv", m.name()))
        .collect();
    if plan.robot {
        files.push("joints.csv".into());
    }
    files.push("summary.json".into());
    Ok(Fixture {
        summary,
        recorder,
        points,
        curve_samples,
        paper_table,
        files,
    })
}

#[cfg(test)]
mod examples {
    #[test]
    fn the_synthetic_plan_renders_a_report() {
        use crate::demo::fixture;
        use crate::report::render_report;
        let plan = fixture::SyntheticPlan {
            length_mm: 5.0,
            robot: true,
            ..fixture::SyntheticPlan::demo()
        };
        let f = fixture::synthetic(&plan).unwrap();
        let files = render_report(&f.input()).unwrap();
        assert_eq!(files.last().unwrap().name, "report.html");
    }
}
