//! Closed-form OPW inverse kinematics in mm, for the per-tick fast path, and the arm's
//! configuration (branch) indicators.
//!
//! The equations are those of Brandstötter, Angerer and Hofbaur (2014), as implemented in
//! rs-opw-kinematics' `arm_branches` / `wrist_branch`, written here without allocation and
//! without the roundoff bookkeeping rs-opw needs at the boundaries: [`Geometry::solve_near`]
//! only answers when the pose is clearly regular and otherwise declines, leaving the case to
//! rs-opw's `inverse_continuing` (see `follower.rs`). Every answer is verified by rs-opw's
//! forward kinematics before it is used.
//!
//! Angles: `theta` are model angles (the OPW paper's), `q` user joints of the preset,
//! q = (θ + offset)·sign and θ = q·sign − offset.

use nalgebra::{Matrix3, Vector3};
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// Below this wrist bend |sin θ5| the fast path declines: J4 and J6 are then ill-determined
/// (their error grows like ε/|sin θ5|), and rs-opw resolves them near the previous joints.
pub(crate) const WRIST_POLE_SIN: f64 = 1e-6;

/// Relative to the robot's size (sum of |OPW lengths|): below this distance of the wrist centre
/// from the J1 axis, or of the wrist centre from J2, the fast path declines (a free J1 or J2).
pub(crate) const ARM_SINGULAR_REL: f64 = 1e-6;

/// Cosine-domain band treated as roundoff at the edge of reach: |cos| in (1, 1 + this] makes the
/// fast path decline (rs-opw decides, with its own roundoff bounds); beyond it, that shoulder's
/// arm is out of reach.
pub(crate) const REACH_EDGE_BAND: f64 = 1e-9;

/// The arm's configuration: which of the up-to-8 OPW solutions a joint vector is.
///
/// Each indicator is +1 or −1 (0 when the joints sit exactly on the boundary):
/// - `shoulder`: +1 when the wrist centre is in front of the J1 axis (x > 0 in the frame turned
///   by θ1; the OPW paper's θ1,i), −1 behind it (θ1,ii, reaching back over the base).
///   Changes only through the shoulder singularity (wrist centre on the J1 axis).
/// - `elbow`: sign of sin(θ3 + ψ3), ψ3 = atan2(a2, c3); θ3 + ψ3 is the angle between the upper
///   arm and the line from J3 to the wrist centre, 0 at full stretch. Changes through the elbow
///   singularity (arm stretched or folded).
/// - `wrist`: sign of sin θ5. Changes through the wrist singularity (θ5 = 0 or ±π), where the
///   flip θ4 → θ4 + π, θ5 → −θ5, θ6 → θ6 − π turns into the other solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Configuration {
    /// +1 front, −1 back.
    pub shoulder: i8,
    /// Sign of sin(θ3 + ψ3).
    pub elbow: i8,
    /// Sign of sin θ5.
    pub wrist: i8,
}

impl Configuration {
    /// True when some indicator is +1 in one and −1 in the other (0 matches anything).
    pub fn differs_from(&self, other: &Configuration) -> bool {
        let flip = |a: i8, b: i8| i16::from(a) * i16::from(b) < 0;
        flip(self.shoulder, other.shoulder)
            || flip(self.elbow, other.elbow)
            || flip(self.wrist, other.wrist)
    }

    /// This configuration with each undetermined (0) indicator taken from `earlier`: the last
    /// determined side, so that passing exactly through a boundary (+1, 0, −1) still counts as
    /// a change.
    pub fn or_earlier(&self, earlier: &Configuration) -> Configuration {
        let pick = |a: i8, b: i8| if a == 0 { b } else { a };
        Configuration {
            shoulder: pick(self.shoulder, earlier.shoulder),
            elbow: pick(self.elbow, earlier.elbow),
            wrist: pick(self.wrist, earlier.wrist),
        }
    }
}

/// OPW geometry in mm and rad, with derived constants.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    a1: f64,
    b: f64,
    c1: f64,
    c2: f64,
    c4: f64,
    kappa: f64,
    psi3: f64,
    offsets: [f64; 6],
    signs: [f64; 6],
    /// Sum of |lengths|, mm: the scale of roundoff.
    scale: f64,
}

/// A solution chosen by the fast path.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NearSolution {
    /// User joints, each within π of the previous joint, rad.
    pub q: [f64; 6],
    pub config: Configuration,
}

/// Smallest signed equivalent of an angle difference, in [−π, π].
#[inline]
pub(crate) fn wrap(x: f64) -> f64 {
    x - TAU * (x / TAU).round()
}

fn sign_of(x: f64, tiny: f64) -> i8 {
    if x > tiny {
        1
    } else if x < -tiny {
        -1
    } else {
        0
    }
}

impl Geometry {
    /// From rs-opw parameters (m, rad).
    pub(crate) fn from_parameters_m(p: &Parameters) -> Self {
        let [a1, a2, b, c1, c2, c3, c4] =
            [p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4].map(|v| v * 1000.0);
        Geometry {
            a1,
            b,
            c1,
            c2,
            c4,
            kappa: a2.hypot(c3),
            psi3: a2.atan2(c3),
            offsets: p.offsets,
            signs: p.sign_corrections.map(f64::from),
            scale: a1.abs() + a2.abs() + b.abs() + c1.abs() + c2.abs() + c3.abs() + c4.abs(),
        }
    }

    /// An upper bound on the flange's distance from the base origin, mm, at any joints: J2
    /// lies √(a1² + b² + c1²) from it, the wrist centre at most |c2| + κ from J2, the
    /// flange c4 beyond (the triangle inequality, link by link).
    pub(crate) fn flange_reach_mm(&self) -> f64 {
        (self.a1 * self.a1 + self.b * self.b + self.c1 * self.c1).sqrt()
            + self.c2.abs()
            + self.kappa
            + self.c4.abs()
    }

    /// Model angle θ_j from user joint q_j.
    #[inline]
    pub(crate) fn theta(&self, j: usize, q: f64) -> f64 {
        q * self.signs[j] - self.offsets[j]
    }

    /// User joint q_j from model angle θ_j.
    #[inline]
    fn user(&self, j: usize, theta: f64) -> f64 {
        (theta + self.offsets[j]) * self.signs[j]
    }

    /// Distance of the wrist bend from the singularity, rad: min(|θ5|, π − |θ5|) with θ5
    /// wrapped to [−π, π].
    pub(crate) fn wrist_bend(&self, q5: f64) -> f64 {
        let t = wrap(self.theta(4, q5)).abs();
        t.min(PI - t)
    }

    /// The configuration of user joints `q`.
    pub(crate) fn configuration(&self, q: &[f64; 6]) -> Configuration {
        let t2 = self.theta(1, q[1]);
        let t3 = self.theta(2, q[2]);
        let t5 = self.theta(4, q[4]);
        let elbow_angle = t3 + self.psi3;
        // Wrist centre x in the frame turned by θ1 (FK, as in rs-opw's `try_forward`).
        let cx1 = self.c2 * t2.sin() + self.kappa * (t2 + elbow_angle).sin() + self.a1;
        let tiny = 64.0 * f64::EPSILON;
        Configuration {
            shoulder: sign_of(cx1, tiny * self.scale),
            elbow: sign_of(elbow_angle.sin(), tiny),
            wrist: sign_of(t5.sin(), tiny),
        }
    }

    /// The wrist centre (mm, base frame) of a flange pose, and its distance from J2 on the
    /// front and back shoulder, for the unreachable message.
    pub(crate) fn reach_detail(&self, r: &Matrix3<f64>, p: &Vector3<f64>) -> String {
        let c = p - self.c4 * r.column(2);
        let radial = (c.x * c.x + c.y * c.y - self.b * self.b).max(0.0).sqrt();
        let dz = c.z - self.c1;
        let front = (radial - self.a1).hypot(dz);
        let back = (radial + self.a1).hypot(dz);
        format!(
            "the wrist centre ({:.3}, {:.3}, {:.3}) mm in the base frame is {:.3} mm from J2 \
             (front) and {:.3} mm (back); the arm reaches from {:.3} to {:.3} mm",
            c.x,
            c.y,
            c.z,
            front,
            back,
            (self.c2 - self.kappa).abs(),
            self.c2 + self.kappa
        )
    }

    /// The IK solution nearest `prev` (L1 distance in user joints, each joint taken within π of
    /// its previous value, as rs-opw's `inverse_continuing` ranks them), for the flange pose
    /// (`r`, `p` in mm) in the base frame. `None` when the pose is not clearly regular (near a
    /// singularity or the edge of reach): the caller then asks rs-opw.
    ///
    /// Exact pruning: a candidate's distance is at least that of its arm joints (J1-J3), so a
    /// shoulder or elbow whose J1-J3 distance already exceeds the best total is skipped; on a
    /// smooth path only one arm branch's wrist is evaluated.
    pub(crate) fn solve_near(
        &self,
        r: &Matrix3<f64>,
        p: &Vector3<f64>,
        prev: &[f64; 6],
    ) -> Option<NearSolution> {
        let singular = ARM_SINGULAR_REL * self.scale;
        let z = r.column(2);
        let cx = p.x - self.c4 * z.x;
        let cy = p.y - self.c4 * z.y;
        let cz = p.z - self.c4 * z.z;
        let radial2 = cx * cx + cy * cy - self.b * self.b;
        // `partial_cmp` so that NaN declines too.
        if radial2.partial_cmp(&(singular * singular)) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let radial = radial2.sqrt();
        let phi = cy.atan2(cx);
        let beta = if self.b == 0.0 {
            0.0
        } else {
            self.b.atan2(radial)
        };
        let theta1 = [phi - beta, phi + beta - PI];
        let dz = cz - self.c1;
        let kappa2 = self.kappa * self.kappa;
        let c2sq = self.c2 * self.c2;

        let lower = |s: usize| (wrap(self.user(0, theta1[s]) - prev[0])).abs();
        let order = if lower(0) <= lower(1) { [0, 1] } else { [1, 0] };

        let mut best = f64::INFINITY;
        let mut found: Option<NearSolution> = None;
        let mut best_sin5 = 0.0;
        for s in order {
            if lower(s) >= best {
                continue;
            }
            // Triangle J2 - J3 - wrist centre for this shoulder.
            let x = if s == 0 {
                radial - self.a1
            } else {
                radial + self.a1
            };
            let d2 = x * x + dz * dz;
            let d = d2.sqrt();
            if d.partial_cmp(&singular) != Some(std::cmp::Ordering::Greater) {
                return None; // wrist centre on J2 (or NaN): J2 is free
            }
            // Elbow angle φ = θ3 + ψ3 (0 at full stretch) from the law of cosines; the
            // shoulder angle then follows from φ itself, so that the direction to the wrist
            // centre stays exact when φ is ill-conditioned near full stretch (an independent
            // second acos would leave a first-order position error of ~√ε there).
            let cos_b = (d2 - c2sq - kappa2) / (2.0 * self.c2 * self.kappa);
            if cos_b.abs() > 1.0 {
                if cos_b.abs() <= 1.0 + REACH_EDGE_BAND {
                    return None;
                }
                continue; // This shoulder's arm is out of reach.
            }
            let angle_b = cos_b.acos();
            let (sin_b, cos_b) = angle_b.sin_cos();
            let angle_a = (self.kappa * sin_b).atan2(self.c2 + self.kappa * cos_b);
            let lean = x.atan2(dz);
            let shoulder = if s == 0 { 1 } else { -1 };
            // (θ2, θ3, elbow label) for the two elbows of this shoulder.
            let arms = if s == 0 {
                [
                    (lean - angle_a, angle_b - self.psi3, 1i8),
                    (lean + angle_a, -angle_b - self.psi3, -1i8),
                ]
            } else {
                [
                    (-angle_a - lean, angle_b - self.psi3, 1i8),
                    (angle_a - lean, -angle_b - self.psi3, -1i8),
                ]
            };
            let t1 = theta1[s];
            let q0 = prev[0] + wrap(self.user(0, t1) - prev[0]);
            let d0 = (q0 - prev[0]).abs();
            let mut arm_q = [[0.0; 3]; 2];
            let mut arm_d = [0.0; 2];
            for (e, (t2, t3, _)) in arms.iter().enumerate() {
                let q1 = prev[1] + wrap(self.user(1, *t2) - prev[1]);
                let q2 = prev[2] + wrap(self.user(2, *t3) - prev[2]);
                arm_q[e] = [q0, q1, q2];
                arm_d[e] = d0 + (q1 - prev[1]).abs() + (q2 - prev[2]).abs();
            }
            let elbows = if arm_d[0] <= arm_d[1] { [0, 1] } else { [1, 0] };
            let (s1, c1) = t1.sin_cos();
            for e in elbows {
                if arm_d[e] >= best {
                    continue;
                }
                let (t2, t3, elbow) = arms[e];
                let (s23, c23) = (t2 + t3).sin_cos();
                let m = r[(0, 2)] * s23 * c1 + r[(1, 2)] * s23 * s1 + r[(2, 2)] * c23;
                let q4_y = r[(1, 2)] * c1 - r[(0, 2)] * s1;
                let q4_x = r[(0, 2)] * c23 * c1 + r[(1, 2)] * c23 * s1 - r[(2, 2)] * s23;
                let q6_y = r[(0, 1)] * s23 * c1 + r[(1, 1)] * s23 * s1 + r[(2, 1)] * c23;
                let q6_x = -r[(0, 0)] * s23 * c1 - r[(1, 0)] * s23 * s1 - r[(2, 0)] * c23;
                let sin5 = q4_x.hypot(q4_y);
                let t5 = sin5.atan2(m);
                let t4 = q4_y.atan2(q4_x);
                let t6 = q6_y.atan2(q6_x);
                for (w4, w5, w6, wrist) in [(t4, t5, t6, 1i8), (t4 + PI, -t5, t6 - PI, -1i8)] {
                    let q3 = prev[3] + wrap(self.user(3, w4) - prev[3]);
                    let q4 = prev[4] + wrap(self.user(4, w5) - prev[4]);
                    let q5 = prev[5] + wrap(self.user(5, w6) - prev[5]);
                    let total = arm_d[e]
                        + (q3 - prev[3]).abs()
                        + (q4 - prev[4]).abs()
                        + (q5 - prev[5]).abs();
                    if total < best {
                        best = total;
                        best_sin5 = sin5;
                        let [a, b, c] = arm_q[e];
                        found = Some(NearSolution {
                            q: [a, b, c, q3, q4, q5],
                            config: Configuration {
                                shoulder,
                                elbow,
                                wrist,
                            },
                        });
                    }
                }
            }
        }
        // A wrist pole, or NaN from a pose rs-opw must judge.
        let clear_of_pole =
            best_sin5.partial_cmp(&WRIST_POLE_SIN) == Some(std::cmp::Ordering::Greater);
        if !clear_of_pole || !best.is_finite() {
            return None;
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rs_opw_kinematics::glam::{DMat3, DQuat, DVec3};
    use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose};
    use rs_opw_kinematics::kinematics_impl::OPWKinematics;

    /// A small deterministic generator (SplitMix64), so the unit tests need no rand crate.
    struct Rng(u64);
    impl Rng {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next_f64()
        }
    }

    fn flange_pose_mm(pose: &Pose) -> (Matrix3<f64>, Vector3<f64>) {
        let m = DMat3::from_quat(pose.rotation);
        let r = Matrix3::new(
            m.x_axis.x, m.y_axis.x, m.z_axis.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, m.x_axis.z,
            m.y_axis.z, m.z_axis.z,
        );
        let t = pose.translation * 1000.0;
        (r, Vector3::new(t.x, t.y, t.z))
    }

    fn l1(a: &[f64; 6], b: &[f64; 6]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
    }

    /// Soak: the fast path agrees with rs-opw's `inverse_continuing` (its nearest solution) on
    /// random poses of several presets, each reached from a perturbed reference: same joints to
    /// 1e-9 rad (both are closed forms of the same equations; the tolerance covers the
    /// ε/|sin θ5| amplification near the wrist pole). Poses the fast path declines are skipped.
    /// Count per preset: 2000, or `LIEPLAN_ROBOT_SOAK`; seed `LIEPLAN_ROBOT_SEED`.
    #[test]
    fn fast_path_matches_rs_opw_nearest() {
        let count: usize = std::env::var("LIEPLAN_ROBOT_SOAK")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(2000);
        let seed: u64 = std::env::var("LIEPLAN_ROBOT_SEED")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0x5EED_0001);
        println!("fast_path_matches_rs_opw_nearest: {count} poses per preset, seed {seed}");
        let mut rng = Rng(seed);
        let mut compared = 0;
        let mut declined = 0;
        let mut ill_conditioned = 0;
        let mut worst = (0.0f64, 0.0f64);
        for params in [
            Parameters::irb2400_10(),
            Parameters::kuka_kr6_r700_sixx(),
            Parameters::staubli_tx40(),
            Parameters::fanuc_m20ia(),
            Parameters::staubli_tx2_160(),
        ] {
            let geometry = Geometry::from_parameters_m(&params);
            let kin = OPWKinematics::new(params);
            for _ in 0..count {
                let q: [f64; 6] = std::array::from_fn(|_| rng.range(-3.0, 3.0));
                let pose = kin.forward(&q);
                let prev: [f64; 6] = std::array::from_fn(|j| q[j] + rng.range(-0.05, 0.05));
                let (r, p) = flange_pose_mm(&pose);
                let Some(fast) = geometry.solve_near(&r, &p, &prev) else {
                    declined += 1;
                    continue;
                };
                let reference = kin.inverse_continuing(&pose, &prev);
                let nearest = reference.first().expect("a pose from FK is reachable");
                let gap = (0..6)
                    .map(|j| (fast.q[j] - nearest[j]).abs())
                    .fold(0.0, f64::max);
                if gap > 1e-9 {
                    // Where the pose hardly depends on some joints (arm nearly stretched or
                    // folded, wrist near its pole) the two closed forms may split the angles
                    // differently by more than 1e-9. Accept it only on the same branch (and the
                    // fast answer must still reproduce the pose, below). Near full stretch
                    // rs-opw's own answer can be off by ~4e-7 mm: its two independent acos leave
                    // a first-order position error that the fast path avoids.
                    assert!(gap < 1e-6, "gap {gap:e}: {:?} vs {:?}", fast.q, nearest);
                    assert_eq!(fast.config, geometry.configuration(nearest));
                    ill_conditioned += 1;
                }
                // Every fast answer reproduces the pose (FK by rs-opw) within the follower's FK
                // tolerances (1e-6 mm, 1e-9 rad); the largest errors are printed.
                let (rb, pb) = flange_pose_mm(&kin.forward(&fast.q));
                let dp = (pb - p).norm();
                let dr = crate::so3::angle_between(
                    &nalgebra::Rotation3::from_matrix_unchecked(rb),
                    &nalgebra::Rotation3::from_matrix_unchecked(r),
                );
                assert!(
                    dp < crate::robot::FK_POSITION_TOLERANCE_MM
                        && dr < crate::robot::FK_ROTATION_TOLERANCE_RAD,
                    "{dp:e} mm, {dr:e} rad: {:?} vs {:?}",
                    fast.q,
                    nearest
                );
                worst = (worst.0.max(dp), worst.1.max(dr));
                assert_eq!(fast.config, geometry.configuration(&fast.q));
                compared += 1;
            }
        }
        println!(
            "compared {compared}, declined {declined}, ill-conditioned {ill_conditioned}, \
             largest FK error {:.2e} mm, {:.2e} rad",
            worst.0, worst.1
        );
        assert!(
            compared * 10 > count * 5 * 9,
            "only {compared} poses compared"
        );
    }

    /// All 8 closed-form branches: from a reference near each rs-opw solution, the fast path
    /// returns that solution, with its own configuration label.
    #[test]
    fn fast_path_finds_every_branch() {
        let params = Parameters::irb2400_10();
        let geometry = Geometry::from_parameters_m(&params);
        let kin = OPWKinematics::new(params);
        let pose = Pose::from_parts(
            DVec3::new(0.9, 0.2, 0.8),
            DQuat::from_euler(rs_opw_kinematics::glam::EulerRot::XYZ, 0.3, 2.5, -0.4),
        );
        let all = kin.inverse(&pose);
        assert_eq!(all.len(), 8);
        let (r, p) = flange_pose_mm(&pose);
        let mut configs = Vec::new();
        for s in &all {
            let fast = geometry.solve_near(&r, &p, s).expect("regular pose");
            assert!(l1(&fast.q, s) < 1e-9, "{:?} vs {:?}", fast.q, s);
            assert_eq!(fast.config, geometry.configuration(s));
            configs.push(fast.config);
        }
        configs.sort_by_key(|c| (c.shoulder, c.elbow, c.wrist));
        configs.dedup();
        assert_eq!(configs.len(), 8, "8 distinct configurations");
    }

    #[test]
    fn wrap_is_smallest_difference() {
        assert_eq!(wrap(0.0), 0.0);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(-7.0 * TAU + 0.25) - 0.25).abs() < 1e-12);
        assert!(wrap(PI).abs() <= PI);
    }

    #[test]
    fn configuration_flip_detection() {
        let a = Configuration {
            shoulder: 1,
            elbow: 1,
            wrist: 1,
        };
        let b = Configuration {
            shoulder: 1,
            elbow: 1,
            wrist: -1,
        };
        let c = Configuration {
            shoulder: 1,
            elbow: 0,
            wrist: 1,
        };
        assert!(a.differs_from(&b));
        assert!(
            !a.differs_from(&c),
            "0 (on the boundary) matches either side"
        );
        assert!(!a.differs_from(&a));
        // +1, 0, -1: the 0 inherits +1, so the -1 that follows is a change.
        let through = c.or_earlier(&a);
        assert_eq!(through, a);
        let d = Configuration {
            shoulder: 1,
            elbow: -1,
            wrist: 1,
        };
        assert!(d.differs_from(&through));
    }
}
