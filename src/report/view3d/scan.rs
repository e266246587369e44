//! [`ScanView`]: the 3D view's data of a whole-blade scan, sampled while `scan.csv` is
//! written. Poses are in the part frame (the blade's); the viewer turns the blade, its path
//! and the tool with the rotary, and draws the arm in the cell frame, its base carried by the
//! track (`scan/axes.rs` has the frames).

use nalgebra::Vector3;

use super::{
    every_nth, push_arm_point, push_point, repeat_last_arm, round, sampled, step, thin_points,
    Frames, RotaryView, SurfaceGrid, ToolPath, TrackView, ViewData, MAX_FRAMES,
    MAX_MEASURED_POINTS, MAX_PATH_POINTS,
};
use crate::robot::LINK_POINT_NAMES;
use crate::scan::ScanSetup;
use crate::tick::{Phase, ScanTick};

/// Samples per section of the blade surface.
const SURFACE_COLUMNS: usize = 60;

/// Samples a scan's ticks for the 3D view: feed every tick in order with
/// [`ScanView::push`], then [`ScanView::finish`].
#[derive(Debug)]
pub struct ScanView<'s> {
    setup: &'s ScanSetup,
    ticks: u64,
    frame_step: u64,
    path_step: u64,
    frames: Frames,
    path: ToolPath,
    previous: Option<(Vector3<f64>, Phase)>,
    line: u32,
    lines_started: u32,
    speed_max: f64,
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl<'s> ScanView<'s> {
    /// A view of a scan of `ticks` ticks planned from `setup`.
    pub fn new(setup: &'s ScanSetup, ticks: u64) -> Self {
        let robot = setup.robot.is_some();
        ScanView {
            setup,
            ticks,
            frame_step: step(ticks, MAX_FRAMES),
            path_step: step(ticks, MAX_PATH_POINTS),
            frames: Frames {
                joints_deg: robot.then(Vec::new),
                arm_mm: robot.then(Vec::new),
                phase: Some(Vec::new()),
                section: Some(Vec::new()),
                line: Some(Vec::new()),
                track_mm: setup.track.as_ref().map(|_| Vec::new()),
                rotary_deg: setup.rotary.as_ref().map(|_| Vec::new()),
                ..Frames::default()
            },
            path: ToolPath::default(),
            previous: None,
            line: 0,
            lines_started: 0,
            speed_max: 0.0,
        }
    }

    /// The next tick of the scan.
    pub fn push(&mut self, tick: &ScanTick) {
        let p = v3(&tick.position_mm);
        let period = self.setup.limits.period_s;
        let v = match self.previous {
            Some((prev, _)) => (p - prev).norm() / period,
            None => 0.0,
        };
        let entering_line =
            tick.phase == Phase::Scan && self.previous.is_none_or(|(_, ph)| ph != Phase::Scan);
        if entering_line {
            self.line = self.lines_started;
            self.lines_started += 1;
        }
        self.previous = Some((p, tick.phase));
        if v.is_finite() {
            self.speed_max = self.speed_max.max(v);
        }
        let k = tick.k;
        if sampled(k, self.path_step, self.ticks) {
            push_point(&mut self.path.p_mm, &p);
            self.path.v_mm_s.push(round(v, 2));
        }
        if !sampled(k, self.frame_step, self.ticks) {
            return;
        }
        let f = &mut self.frames;
        f.k.push(k);
        f.t_s.push(round(tick.t_s, 6));
        f.v_mm_s.push(round(v, 2));
        push_point(&mut f.p_mm, &p);
        let q = tick.quaternion_wxyz;
        f.q_xyzw
            .extend([q[1], q[2], q[3], q[0]].map(|x| round(x, 4)));
        if let Some(c) = f.phase.as_mut() {
            c.push(tick.phase as u8);
        }
        if let Some(c) = f.section.as_mut() {
            c.push(tick.section);
        }
        if let Some(c) = f.line.as_mut() {
            c.push(self.line);
        }
        if let Some(c) = f.track_mm.as_mut() {
            c.push(round(tick.track_mm, 2));
        }
        if let Some(c) = f.rotary_deg.as_mut() {
            c.push(round(tick.rotary_deg, 3));
        }
        if let (Some(robot), Some(joints), Some(arm)) = (
            self.setup.robot.as_ref(),
            f.joints_deg.as_mut(),
            f.arm_mm.as_mut(),
        ) {
            let q = tick.joints_rad.unwrap_or([f64::NAN; 6]);
            joints.extend(q.iter().map(|x| round(x.to_degrees(), 2)));
            // the robot's platform is the cell frame with the track at 0: carry it along
            let shift = self.setup.track.as_ref().map_or(Vector3::zeros(), |t| {
                t.direction.into_inner() * tick.track_mm
            });
            match robot.link_points(&q) {
                Some(links) => links
                    .points
                    .iter()
                    .for_each(|p| push_arm_point(arm, &(p + shift))),
                None => repeat_last_arm(arm),
            }
        }
    }

    /// The view, with the blade surface from the fitted sections and the measured points.
    pub fn finish(self) -> ViewData {
        let setup = self.setup;
        let mut surface = Vec::with_capacity(3 * SURFACE_COLUMNS * setup.sections.len());
        for s in &setup.sections {
            let (u0, u1) = s.curve.domain();
            for i in 0..SURFACE_COLUMNS {
                let u = u0 + (u1 - u0) * i as f64 / (SURFACE_COLUMNS - 1) as f64;
                push_point(&mut surface, &s.curve.point(u));
            }
        }
        // what thin_points keeps of all the sections' points, without a copy of them all
        let measured = every_nth(
            setup.sections.iter().map(|s| s.points.as_slice()),
            MAX_MEASURED_POINTS,
        );
        ViewData {
            kind: "scan",
            period_s: setup.limits.period_s,
            ticks: self.ticks,
            methods: vec!["scan".to_string()],
            method_colours: vec![crate::report::method_colour_hex(0)],
            phases: Phase::ALL.iter().map(|p| p.name()).collect(),
            frames: self.frames,
            path: self.path,
            curve_mm: Vec::new(),
            points_mm: thin_points(&measured, MAX_MEASURED_POINTS),
            surface: Some(SurfaceGrid {
                rows: setup.sections.len(),
                columns: SURFACE_COLUMNS,
                p_mm: surface,
            }),
            standoff_mm: Some(setup.probe.standoff_mm),
            speed_max_mm_s: round(self.speed_max, 2),
            arm_point_names: setup.robot.as_ref().map(|_| LINK_POINT_NAMES.to_vec()),
            rotary: setup.rotary.as_ref().map(|r| RotaryView {
                point_mm: [r.point_mm.x, r.point_mm.y, r.point_mm.z].map(|x| round(x, 3)),
                axis: [r.direction.x, r.direction.y, r.direction.z].map(|x| round(x, 6)),
            }),
            track: setup.track.as_ref().map(|t| TrackView {
                direction: [t.direction.x, t.direction.y, t.direction.z].map(|x| round(x, 6)),
                limits_mm: t.limits_mm,
            }),
        }
    }
}
