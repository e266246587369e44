//! The data of the report's interactive 3D view: a compact, typed JSON of at most
//! [`MAX_FRAMES`] frames sampled from the ticks (tool pose, speed, every method's orientation,
//! joints, the arm's link points from forward kinematics, track and rotary, phase and section)
//! and the scene (fitted curve, measured points, a scan's blade surface between neighbouring
//! sections), embedded in `report.html` and drawn by `web/view.js` with three.js.
//!
//! The viewer does no kinematics: the arm is drawn as cylinders between the link points
//! computed here ([`crate::robot::Robot::link_points`]).
//!
//! Units: mm, s, deg; quaternions (x, y, z, w) as three.js takes them. Lengths are rounded to
//! 0.01 mm (the arm's points to 0.1 mm), angles to 0.01 deg, quaternions to 1e-4: the view's
//! resolution, not the plan's.
//!
//! Files: `plan.rs` (the sampler of a plan), `scan.rs` (the sampler of a scan), `page.rs` (the
//! HTML and the inlined scripts, with the `report` feature only).

#[cfg(feature = "report")]
mod page;
mod plan;
mod scan;

#[cfg(feature = "report")]
pub use page::section_html;
pub use plan::PlanView;
pub use scan::ScanView;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use serde::Serialize;

/// Most frames a view holds (sampled evenly from the ticks, the last tick always kept).
pub const MAX_FRAMES: u64 = 2000;

/// Most points of the tool path (coloured by speed), sampled evenly from the ticks.
pub const MAX_PATH_POINTS: u64 = 4000;

/// Most measured points drawn.
pub const MAX_MEASURED_POINTS: usize = 5000;

/// The frames of the view, column by column (frame i is entry i of each column; a vector
/// column holds 3, 4, 6 or 8×3 numbers per frame).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Frames {
    /// Tick index k.
    pub k: Vec<u64>,
    /// Time kT, s.
    pub t_s: Vec<f64>,
    /// Tool speed, mm/s (a plan's s_k/T; a scan's probe speed relative to the part).
    pub v_mm_s: Vec<f64>,
    /// Tool point, mm, x y z per frame (platform frame; a scan's part frame).
    pub p_mm: Vec<f64>,
    /// Tool orientation of the plan's method, quaternion x y z w per frame.
    pub q_xyzw: Vec<f64>,
    /// Each rival method's orientation (in [`ViewData::methods`] order after the first),
    /// x y z w per frame.
    pub rivals_q_xyzw: Vec<Vec<f64>>,
    /// Joint angles, deg, 6 per frame (with a robot).
    pub joints_deg: Option<Vec<f64>>,
    /// The arm's [`crate::robot::LINK_POINT_NAMES`] points, mm, 8 × 3 per frame, in the cell
    /// frame (a plan's platform frame) with the track where it is at that tick.
    pub arm_mm: Option<Vec<f64>>,
    /// Phase of each frame, an index into [`ViewData::phases`] (a scan).
    pub phase: Option<Vec<u8>>,
    /// Section id of each frame (a scan).
    pub section: Option<Vec<i64>>,
    /// Scan line of each frame, 0-based (a scan).
    pub line: Option<Vec<u32>>,
    /// Track position, mm (a scan with a track).
    pub track_mm: Option<Vec<f64>>,
    /// Rotary angle, deg (a scan with a rotary).
    pub rotary_deg: Option<Vec<f64>>,
}

/// The tool path, denser than the frames, coloured by speed.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ToolPath {
    /// Points, mm, x y z each (the frame of [`Frames::p_mm`]).
    pub p_mm: Vec<f64>,
    /// Speed at each point, mm/s.
    pub v_mm_s: Vec<f64>,
}

/// A scan's blade surface: the fitted sections, each sampled at `columns` points over its
/// curve's domain, in scan order; neighbouring rows make a triangle strip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceGrid {
    /// Sections.
    pub rows: usize,
    /// Samples per section.
    pub columns: usize,
    /// rows × columns points, mm, x y z each, part frame.
    pub p_mm: Vec<f64>,
}

/// The rotary axis of a scan, cell frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotaryView {
    /// A point on the axis, mm.
    pub point_mm: [f64; 3],
    /// Unit direction.
    pub axis: [f64; 3],
}

/// The track of a scan, cell frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackView {
    /// Unit direction.
    pub direction: [f64; 3],
    /// `[lower, upper]`, mm.
    pub limits_mm: [f64; 2],
}

/// Everything the 3D view draws; `report.html` embeds it as JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewData {
    /// `plan` or `scan`.
    pub kind: &'static str,
    /// Controller period T, s.
    pub period_s: f64,
    /// Ticks of the run (the frames are sampled from them).
    pub ticks: u64,
    /// Method names, the plan's own first.
    pub methods: Vec<String>,
    /// Each method's colour (`#RRGGBB`), as the SVG figures draw it.
    pub method_colours: Vec<String>,
    /// Phase names (a scan's `scan`, `retract`, `transit`, `approach`).
    pub phases: Vec<&'static str>,
    /// The sampled frames.
    pub frames: Frames,
    /// The tool path coloured by speed.
    pub path: ToolPath,
    /// The fitted curve, mm, x y z each (a plan).
    pub curve_mm: Vec<f64>,
    /// Measured points, mm, x y z each (at most [`MAX_MEASURED_POINTS`]).
    pub points_mm: Vec<f64>,
    /// The blade surface (a scan).
    pub surface: Option<SurfaceGrid>,
    /// Probe standoff, mm: the beam is drawn that far along the tool's z (a scan).
    pub standoff_mm: Option<f64>,
    /// Largest speed of the path, mm/s (the top of the colour scale).
    pub speed_max_mm_s: f64,
    /// Names of the arm's points (with a robot).
    pub arm_point_names: Option<Vec<&'static str>>,
    /// The rotary (a scan with one).
    pub rotary: Option<RotaryView>,
    /// The track (a scan with one).
    pub track: Option<TrackView>,
}

impl ViewData {
    /// The JSON text, safe to put inside a `<script>` element (`</` is written `<\/`).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self)
            .unwrap_or_else(|_| "null".to_string())
            .replace("</", "<\\/")
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.frames.k.len()
    }
}

/// `x` rounded to `decimals` decimals (its shortest text is then short).
pub(crate) fn round(x: f64, decimals: i32) -> f64 {
    let s = 10f64.powi(decimals);
    let r = (x * s).round() / s;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// Pushes a point rounded to 0.01 mm.
pub(crate) fn push_point(out: &mut Vec<f64>, p: &Vector3<f64>) {
    out.extend(p.iter().map(|x| round(*x, 2)));
}

/// Pushes an arm point rounded to 0.1 mm (the arm is drawn, not measured).
pub(crate) fn push_arm_point(out: &mut Vec<f64>, p: &Vector3<f64>) {
    out.extend(p.iter().map(|x| round(*x, 1)));
}

/// Pushes the arm of a tick without joints: the arm stays where it was drawn last (its 24
/// values, eight points x y z; zeros before any arm was drawn).
pub(crate) fn repeat_last_arm(out: &mut Vec<f64>) {
    let last: Vec<f64> = if out.len() >= 24 {
        out[out.len() - 24..].to_vec()
    } else {
        vec![0.0; 24]
    };
    out.extend(last);
}

/// Pushes a rotation as a quaternion x y z w rounded to 1e-4 (0.01° or so).
pub(crate) fn push_quaternion(out: &mut Vec<f64>, r: &Rotation3<f64>) {
    let q = UnitQuaternion::from_rotation_matrix(r);
    let q = q.as_ref();
    out.extend([q.i, q.j, q.k, q.w].map(|x| round(x, 4)));
}

/// The tick sampling step for at most `max` samples of `ticks` ticks (≥ 1).
pub(crate) fn step(ticks: u64, max: u64) -> u64 {
    ticks.div_ceil(max.max(1)).max(1)
}

/// Whether tick `k` of `ticks` is sampled with `step` (the last tick always is).
pub(crate) fn sampled(k: u64, step: u64, ticks: u64) -> bool {
    k % step == 0 || k + 1 == ticks
}

/// Every `len / max`-th point of `points`, flattened and rounded.
pub(crate) fn thin_points(points: &[Vector3<f64>], max: usize) -> Vec<f64> {
    let every = points.len().div_ceil(max.max(1)).max(1);
    let mut out = Vec::with_capacity(3 * points.len().min(max));
    for p in points.iter().step_by(every) {
        push_point(&mut out, p);
    }
    out
}

/// The points `p_0, p_s, p_2s, …` of the concatenation of `parts`, s = ⌈n/max⌉ (at least 1)
/// for n points in all: what `iter().step_by(s)` keeps of the whole, without the whole (a
/// scan of 45,000 interpolated lines has 20 million points). At most `max` points.
pub(crate) fn every_nth<'a>(
    parts: impl Iterator<Item = &'a [Vector3<f64>]> + Clone,
    max: usize,
) -> Vec<Vector3<f64>> {
    let total: usize = parts.clone().map(<[_]>::len).sum();
    let stride = total.div_ceil(max.max(1)).max(1);
    let mut out = Vec::with_capacity(total.div_ceil(stride));
    let mut offset = 0; // the index in the whole of each part's first point
    for part in parts {
        let first = (stride - offset % stride) % stride;
        out.extend(part.iter().skip(first).step_by(stride).copied());
        offset += part.len();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_nth_keeps_what_step_by_keeps_of_the_whole() {
        let point = |i: usize| Vector3::new(i as f64, 0.0, 0.0);
        for sizes in [
            vec![0usize],
            vec![5],
            vec![3, 0, 7, 1, 9],
            vec![1000, 1, 250, 17],
        ] {
            let mut next = 0;
            let parts: Vec<Vec<Vector3<f64>>> = sizes
                .iter()
                .map(|&n| {
                    let p = (next..next + n).map(point).collect();
                    next += n;
                    p
                })
                .collect();
            let whole: Vec<Vector3<f64>> = parts.iter().flatten().copied().collect();
            for max in [1usize, 2, 3, 7, 100, 5000] {
                let stride = whole.len().div_ceil(max).max(1);
                let want: Vec<Vector3<f64>> = whole.iter().step_by(stride).copied().collect();
                let got = every_nth(parts.iter().map(Vec::as_slice), max);
                assert_eq!(got, want, "sizes {sizes:?}, max {max}");
                assert!(got.len() <= max.max(1) || whole.is_empty());
            }
        }
    }

    #[test]
    fn sampling_keeps_at_most_max_frames_and_the_last_tick() {
        for ticks in [1u64, 2, 1999, 2000, 2001, 100_001, 1_000_000] {
            let s = step(ticks, MAX_FRAMES);
            let kept: Vec<u64> = (0..ticks).filter(|k| sampled(*k, s, ticks)).collect();
            assert!(
                kept.len() as u64 <= MAX_FRAMES + 1,
                "{ticks}: {}",
                kept.len()
            );
            assert_eq!(kept.first(), Some(&0));
            assert_eq!(kept.last(), Some(&(ticks - 1)));
        }
    }

    #[test]
    fn json_cannot_close_its_script() {
        let mut v = ViewData {
            kind: "plan",
            period_s: 0.001,
            ticks: 1,
            methods: vec!["</script><b>".into()],
            method_colours: vec![],
            phases: vec![],
            frames: Frames::default(),
            path: ToolPath::default(),
            curve_mm: vec![],
            points_mm: vec![],
            surface: None,
            standoff_mm: None,
            speed_max_mm_s: 0.0,
            arm_point_names: None,
            rotary: None,
            track: None,
        };
        assert!(!v.to_json().contains("</"));
        v.methods.clear();
        assert!(v.to_json().starts_with("{\"kind\":\"plan\""));
    }
}
