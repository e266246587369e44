//! [`PlanView`]: the 3D view's data of a plan (or the demo), sampled while the plan streams.

use nalgebra::Vector3;

use super::{
    push_arm_point, push_point, push_quaternion, repeat_last_arm, round, sampled, step,
    thin_points, Frames, ToolPath, ViewData, MAX_FRAMES, MAX_MEASURED_POINTS, MAX_PATH_POINTS,
};
use crate::analysis::Sample;
use crate::orientation::{Methods, PerMethod};
use crate::robot::{Robot, LINK_POINT_NAMES};

/// Samples a plan's ticks for the 3D view: feed every tick in order with [`PlanView::push`],
/// then [`PlanView::finish`].
#[derive(Debug)]
pub struct PlanView<'r> {
    ticks: u64,
    period_s: f64,
    methods: Methods,
    robot: Option<&'r Robot>,
    frame_step: u64,
    path_step: u64,
    frames: Frames,
    path: ToolPath,
    speed_max: f64,
}

impl<'r> PlanView<'r> {
    /// A view of ticks k = 0..=`n` of period `period_s` (s), for `methods`, with the arm drawn
    /// when `robot` follows the plan.
    pub fn new(n: u64, period_s: f64, methods: &Methods, robot: Option<&'r Robot>) -> Self {
        let ticks = n.saturating_add(1);
        let rivals = methods.rivals.len();
        PlanView {
            ticks,
            period_s,
            methods: methods.clone(),
            robot,
            frame_step: step(ticks, MAX_FRAMES),
            path_step: step(ticks, MAX_PATH_POINTS),
            frames: Frames {
                rivals_q_xyzw: vec![Vec::new(); rivals],
                joints_deg: robot.map(|_| Vec::new()),
                arm_mm: robot.map(|_| Vec::new()),
                ..Frames::default()
            },
            path: ToolPath::default(),
            speed_max: 0.0,
        }
    }

    /// Tick `k` (in order): speed `v_mm_s` (mm/s), the tool point (mm, platform frame), every
    /// method's sample (its orientation is drawn), and the joints (rad) when a
    /// robot follows.
    pub fn push(
        &mut self,
        k: u64,
        v_mm_s: f64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
        joints_rad: Option<&[f64; 6]>,
    ) {
        if v_mm_s.is_finite() {
            self.speed_max = self.speed_max.max(v_mm_s);
        }
        if sampled(k, self.path_step, self.ticks) {
            push_point(&mut self.path.p_mm, position_mm);
            self.path.v_mm_s.push(round(v_mm_s, 2));
        }
        if !sampled(k, self.frame_step, self.ticks) {
            return;
        }
        let f = &mut self.frames;
        f.k.push(k);
        f.t_s.push(round(k as f64 * self.period_s, 6));
        f.v_mm_s.push(round(v_mm_s, 2));
        push_point(&mut f.p_mm, position_mm);
        let own = samples.primary.rotation;
        push_quaternion(&mut f.q_xyzw, &own);
        for (i, column) in f.rivals_q_xyzw.iter_mut().enumerate() {
            let r = samples.rivals.get(i).map_or(own, |s| s.rotation);
            push_quaternion(column, &r);
        }
        if let (Some(robot), Some(joints), Some(arm)) =
            (self.robot, f.joints_deg.as_mut(), f.arm_mm.as_mut())
        {
            let q = joints_rad.copied().unwrap_or([f64::NAN; 6]);
            joints.extend(q.iter().map(|x| round(x.to_degrees(), 2)));
            match robot.link_points(&q) {
                Some(links) => links.points.iter().for_each(|p| push_arm_point(arm, p)),
                // a tick without joints: the arm stays where it was drawn last
                None => repeat_last_arm(arm),
            }
        }
    }

    /// The view, with the fitted curve's samples and the measured points (mm, platform
    /// frame).
    pub fn finish(self, curve: &[Vector3<f64>], measured: &[Vector3<f64>]) -> ViewData {
        ViewData {
            kind: "plan",
            period_s: self.period_s,
            ticks: self.ticks,
            methods: self.methods.all().map(|m| m.name().to_string()).collect(),
            method_colours: (0..self.methods.len())
                .map(crate::report::method_colour_hex)
                .collect(),
            phases: Vec::new(),
            frames: self.frames,
            path: self.path,
            curve_mm: thin_points(curve, 1000),
            points_mm: thin_points(measured, MAX_MEASURED_POINTS),
            surface: None,
            standoff_mm: None,
            speed_max_mm_s: round(self.speed_max, 2),
            arm_point_names: self.robot.map(|_| LINK_POINT_NAMES.to_vec()),
            rotary: None,
            track: None,
        }
    }
}
