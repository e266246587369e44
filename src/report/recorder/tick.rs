//! Recording one tick: [`Recorder::push_tick`] and its steps, each filling one part of the
//! bins: the speed and its ramps, each method's series and the poses at the rivals' maxima,
//! the joints and their limit counts, and the poses along the path.

use nalgebra::{Rotation3, Vector3};

use super::{PosesAtMax, Recorder, Triad, PER_METHOD, RAMP_TICKS};
use crate::analysis::Sample;
use crate::orientation::PerMethod;

impl Recorder {
    #[inline]
    fn record(&mut self, base: usize, series: usize, k: u64, v: f64) {
        if v.is_finite() {
            self.stats[base + series].push(k, v);
        } else {
            self.non_finite[series] += 1;
        }
    }

    /// Records tick k (in order, k = 0 first): the speed `v_mm_s` (mm/s, s_k/T; the path
    /// acceleration is its backward difference, 0 at the first tick), the tool point (mm,
    /// platform frame), the [`Sample`] of each method of [`Recorder::new`], the geodesic
    /// distance (rad, eq. 15) of each rival from the primary (in [`Methods::rivals`] order),
    /// and the joints (q in rad, q̇ in rad/s) when a robot follows the plan. Time is
    /// k·T with the period given to [`Recorder::new`].
    ///
    /// Samples or distances beyond the methods are ignored; missing ones are not drawn.
    ///
    /// [`Methods::rivals`]: crate::orientation::Methods::rivals
    pub fn push_tick(
        &mut self,
        k: u64,
        v_mm_s: f64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
        rival_distances_rad: &[f64],
        joints: Option<(&[f64; 6], &[f64; 6])>,
    ) {
        let bin = self.bin(k);
        let base = bin * self.series_count;

        self.record_speed(base, k, v_mm_s);

        let first_in_bin = self.axis_ticks[bin].is_none();
        self.record_methods(
            bin,
            first_in_bin,
            k,
            position_mm,
            samples,
            rival_distances_rad,
        );

        if let Some((q, qd)) = joints {
            self.record_joints(base, k, q, qd);
        }

        self.record_poses(bin, first_in_bin, k, position_mm, samples);
        self.ticks += 1;
    }

    /// The speed and the path acceleration (its backward difference) of tick k, kept whole
    /// among the first and the last [`RAMP_TICKS`] ticks.
    fn record_speed(&mut self, base: usize, k: u64, v_mm_s: f64) {
        let accel = match self.prev_speed {
            Some(prev) => (v_mm_s - prev) / self.period_s,
            None => 0.0,
        };
        self.prev_speed = Some(v_mm_s);
        if k < RAMP_TICKS {
            self.ramp_head.push((k, v_mm_s, accel));
        }
        if k.saturating_add(RAMP_TICKS) > self.n && self.ramp_tail.len() < RAMP_TICKS as usize {
            self.ramp_tail.push((k, v_mm_s, accel));
        }
        self.record(base, 0, k, v_mm_s);
        self.record(base, 1, k, accel);
    }

    /// Each method's series at tick k (the rivals' distances, the rates, the out-of-plane
    /// component of K̂), the rivals' running maxima, and the rotation vectors at the bin's
    /// first tick (`first_in_bin`).
    fn record_methods(
        &mut self,
        bin: usize,
        first_in_bin: bool,
        k: u64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
        rival_distances_rad: &[f64],
    ) {
        let base = bin * self.series_count;
        let methods = self.methods.len();
        for (i, s) in samples.all().take(methods).enumerate() {
            let b = 2 + PER_METHOD * i;
            if i > 0 {
                let d = rival_distances_rad.get(i - 1).copied().unwrap_or(f64::NAN);
                self.record(base, b, k, d);
                self.note_maximum(i, d, k, position_mm, samples);
            }
            for a in 0..3 {
                self.record(base, b + 1 + a, k, s.paper_rate[a]);
                self.record(base, b + 4 + a, k, s.angular_velocity[a]);
                self.record(base, b + 7 + a, k, s.angular_acceleration[a]);
            }
            let theta = s.rotation_vector.norm();
            if let Some(n) = self.plane_normal {
                if theta > 0.0 {
                    self.record(base, b + 10, k, s.rotation_vector.dot(&n) / theta);
                }
            }
            if first_in_bin {
                self.axis_omegas[bin * methods + i] = s.rotation_vector;
            }
        }
    }

    /// Every method's pose at tick k when rival `i`'s distance `d` (rad) beats its running
    /// maximum.
    fn note_maximum(
        &mut self,
        i: usize,
        d: f64,
        k: u64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
    ) {
        let better = match &self.maxima[i] {
            None => d.is_finite(),
            Some(m) => d > m.distance_rad,
        };
        if better {
            let at = |r: &mut Rotation3<f64>, s: &Sample| *r = s.rotation;
            match &mut self.maxima[i] {
                Some(entry) => {
                    entry.distance_rad = d;
                    entry.k = k;
                    entry.position_mm = *position_mm;
                    at(&mut entry.rotations.primary, &samples.primary);
                    let rivals = entry.rotations.rivals.iter_mut();
                    rivals.zip(&samples.rivals).for_each(|(r, s)| at(r, s));
                }
                None => {
                    self.maxima[i] = Some(PosesAtMax {
                        distance_rad: d,
                        k,
                        position_mm: *position_mm,
                        rotations: samples.map(|s| s.rotation),
                    })
                }
            }
        }
    }

    /// The joints at tick k: q (rad), q̇ (rad/s), q̈ (rad/s², the backward difference of q̇),
    /// and the ticks beyond each limit.
    fn record_joints(&mut self, base: usize, k: u64, q: &[f64; 6], qd: &[f64; 6]) {
        self.has_joints = true;
        let jb = 2 + PER_METHOD * self.methods.len();
        for j in 0..6 {
            let qdd = if self.has_joints_before(k) {
                (qd[j] - self.prev_qd[j]) / self.period_s
            } else {
                0.0
            };
            self.prev_qd[j] = qd[j];
            self.record(base, jb + j, k, q[j]);
            self.record(base, jb + 6 + j, k, qd[j]);
            self.record(base, jb + 12 + j, k, qdd);
            if let Some(lim) = &self.joint_limits {
                let [lo, hi] = lim.position_rad[j];
                if q[j] < lo || q[j] > hi {
                    self.limit_counts.position[j] += 1;
                }
                if qd[j].abs() > lim.velocity_rad_s[j] {
                    self.limit_counts.velocity[j] += 1;
                }
                if matches!(lim.acceleration_rad_s2, Some(a) if qdd.abs() > a[j]) {
                    self.limit_counts.acceleration[j] += 1;
                }
            }
        }
    }

    /// Whether a tick before k carried joints (q̈ is then a difference, else 0).
    fn has_joints_before(&self, k: u64) -> bool {
        k > 0 && self.ticks > 0
    }

    /// The poses of tick k: the tool point at the bin's first tick, a triad every
    /// ⌈N/[`super::TRIADS`]⌉ ticks, and the last tick's triad and rotation vectors.
    fn record_poses(
        &mut self,
        bin: usize,
        first_in_bin: bool,
        k: u64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
    ) {
        let methods = self.methods.len();
        let triad = Triad {
            k,
            position_mm: *position_mm,
            rotation: samples.primary.rotation,
        };
        if first_in_bin {
            self.axis_ticks[bin] = Some(k);
            self.path[bin] = Some((k, *position_mm));
        }
        if k % self.triad_step == 0 {
            self.triads.push(triad);
        }
        match &mut self.last {
            Some((t, omegas)) => {
                *t = triad;
                omegas.clear();
                omegas.extend(samples.all().take(methods).map(|s| s.rotation_vector));
            }
            None => {
                self.last = Some((
                    triad,
                    samples
                        .all()
                        .take(methods)
                        .map(|s| s.rotation_vector)
                        .collect(),
                ))
            }
        }
    }
}
