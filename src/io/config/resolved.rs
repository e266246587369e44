//! The resolved config a run writes into its folder as `config.toml`: the parsed config with
//! every default filled in and every input path as lieplan opened it
//! ([`crate::input::opened_path`]: joined to the config's folder, made absolute), so that a
//! consumer of the folder reads what the plan knew without the original file, and `lieplan
//! plan OUT/config.toml` (or `scan`) plans the same thing from anywhere.
//!
//! Filled in: what a key's absence stands for and the config alone decides (`motion.profile`,
//! `motion.slowdown`, the fit keys of [`super::fit`], `robot.base`, `robot.tool`,
//! `robot.singularity_threshold_deg`, `orientation.compare`, `probe.orientation`,
//! `probe.x_axis`, the transitions' limits, `track.mode`, `rotary.mode` and, when linked,
//! `rotary.cone_deg`). Left as given: defaults computed from the data or the arm (a
//! polynomial's `axis`, the track's `reference_mm`, the rotary's `face_direction`, a preset's
//! or a URDF's joint limits and speeds): `summary.json` records what they came to, and where
//! from (`robot.limits_source`).

use std::path::Path;

use crate::input::opened_path;
use crate::robot::RobotConfig;

use super::axes::AxisMode;
use super::fit::{PLAN_DEFAULT_DEGREE, SCAN_DEFAULT_DEGREE};
use super::motion::ProfileKind;
use super::plan::Config;
use super::scan::ScanConfig;
use super::DEFAULT_CONE_DEG;

/// The name of the resolved config in a run's folder.
pub const CONFIG_FILE: &str = "config.toml";

impl Config {
    /// The config as planned, for `config.toml`: every default filled in, `path.points` and
    /// `robot.urdf` as opened from `base_dir` (the config's folder). A fixed point: resolving
    /// the result again (from any folder) gives it back.
    pub fn resolved(&self, base_dir: &Path) -> Config {
        let mut c = self.clone();
        c.motion.fill_motion_defaults();
        if let Some(points) = &c.path.points {
            c.path.points = Some(opened_path(base_dir, points));
            c.path.fill_fit_defaults(PLAN_DEFAULT_DEGREE);
        }
        c.robot = c.robot.as_ref().map(|r| resolved_robot(r, base_dir));
        c
    }
}

impl ScanConfig {
    /// The config as scanned, for `config.toml`: every default filled in,
    /// `sections.points` / `sections.files` and `robot.urdf` as opened from `base_dir` (the
    /// config's folder). A fixed point, as [`Config::resolved`].
    pub fn resolved(&self, base_dir: &Path) -> ScanConfig {
        let mut c = self.clone();
        c.motion.fill_motion_defaults();
        let s = &mut c.sections;
        s.points = s.points.as_ref().map(|p| opened_path(base_dir, p));
        s.files = s
            .files
            .as_ref()
            .map(|files| files.iter().map(|f| opened_path(base_dir, f)).collect());
        s.fill_fit_defaults(SCAN_DEFAULT_DEGREE);
        c.probe
            .orientation
            .get_or_insert_with(|| "surface-normal".to_string());
        c.probe.x_axis.get_or_insert_with(|| "travel".to_string());
        let t = &mut c.transitions;
        t.max_velocity_mm_s
            .get_or_insert(c.motion.max_velocity_mm_s);
        t.max_acceleration_mm_s2
            .get_or_insert(c.motion.max_acceleration_mm_s2);
        if c.motion.profile == Some(ProfileKind::SCurve) {
            if let Some(jerk) = c.motion.max_jerk_mm_s3 {
                t.max_jerk_mm_s3.get_or_insert(jerk);
            }
        }
        if let Some(track) = &mut c.track {
            track.mode.get_or_insert_with(AxisMode::default);
        }
        if let Some(rotary) = &mut c.rotary {
            let mode = *rotary.mode.get_or_insert_with(AxisMode::default);
            if mode == AxisMode::Linked {
                rotary.cone_deg.get_or_insert(DEFAULT_CONE_DEG);
            }
        }
        c.robot = c.robot.as_ref().map(|r| resolved_robot(r, base_dir));
        c
    }
}

/// `[robot]` with `urdf` as opened from `base_dir` and the defaults the config alone decides
/// filled in (identity `base` and `tool`, the singularity threshold).
fn resolved_robot(r: &RobotConfig, base_dir: &Path) -> RobotConfig {
    let mut r = r.clone();
    r.urdf = r.urdf.as_ref().map(|u| opened_path(base_dir, u));
    let identity = crate::robot::FrameConfig {
        position_mm: [0.0; 3],
        euler_xyz_deg: None,
        matrix: None,
        quaternion_wxyz: None,
    };
    r.base.get_or_insert(identity);
    r.tool.get_or_insert(identity);
    r.singularity_threshold_deg
        .get_or_insert(crate::robot::DEFAULT_SINGULARITY_THRESHOLD_DEG);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAN: &str = r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 100.0
[path]
points = "section.csv"
[orientation]
method = "lie-algebra"
start = { euler_xyz_deg = [180.0, 0.0, 0.0] }
end = { euler_xyz_deg = [180.0, 20.0, 0.0] }
[robot]
model = "irb2400_10"
initial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
"#;

    fn parse(text: &str) -> Config {
        Config::parse(text, Path::new("plan.toml")).expect("a plan config")
    }

    #[test]
    fn a_plans_defaults_absent_from_the_file_are_filled_in() {
        let text = toml::to_string(&parse(PLAN).resolved(Path::new("/data/blade"))).expect("toml");
        for line in [
            "profile = \"trapezoid\"",
            "slowdown = \"local\"",
            "points = \"/data/blade/section.csv\"",
            "fit = \"polynomial\"",
            "degree = 2",
            "outlier_threshold = 6.0",
            "max_rejected_fraction = 0.05",
            "closed = false",
            "compare = []",
            "auto_slow = false",
            "singularity_threshold_deg = 5.0",
            "[robot.base]",
            "[robot.tool]",
        ] {
            assert!(
                text.lines().any(|l| l == line),
                "{line} missing from\n{text}"
            );
        }
        // computed from the points or the arm: left as given
        assert!(!text.contains("axis ="), "{text}");
        assert!(!text.contains("joint_limits_deg"), "{text}");
    }

    #[test]
    fn resolving_a_resolved_config_gives_it_back_from_any_folder() {
        let once = parse(PLAN).resolved(Path::new("/data/blade"));
        let text = toml::to_string(&once).expect("toml");
        let again = parse(&text).resolved(Path::new("/elsewhere"));
        assert_eq!(again, once);
        assert_eq!(toml::to_string(&again).expect("toml"), text);
    }

    #[test]
    fn a_fits_defaults_are_filled_in_only_where_they_apply() {
        let spline = PLAN.replace(
            "points = \"section.csv\"",
            "points = \"section.csv\"\nfit = \"smoothing-spline\"\noutlier_threshold = \"off\"",
        );
        let c = parse(&spline).resolved(Path::new("/d"));
        assert_eq!(c.path.degree, None, "a degree is the polynomial's");
        assert_eq!(
            c.path.smoothing,
            Some(super::super::SmoothingConfig::Name("auto".into()))
        );
        assert_eq!(c.path.max_rejected_fraction, None, "refused with \"off\"");
        let noise = spline.replace(
            "fit = \"smoothing-spline\"",
            "fit = \"smoothing-spline\"\nnoise_mm = 0.005",
        );
        assert_eq!(parse(&noise).resolved(Path::new("/d")).path.smoothing, None);
        let line = PLAN.replace(
            "points = \"section.csv\"",
            "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }",
        );
        let c = parse(&line).resolved(Path::new("/d"));
        assert_eq!(
            (c.path.fit, c.path.closed),
            (None, None),
            "a line has no fit"
        );
    }
}
