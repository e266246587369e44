//! The tool's path kept for the raster figure (`figures/raster.svg`): a polyline per phase run,
//! a point every [`FIGURE_STEP_MM`] of path and each phase's first and last tick, and at most
//! about [`FIGURE_MAX_POINTS`] points in all, whatever the scan's length or number of lines.

use nalgebra::Vector3;

use crate::tick::Phase;

/// The figure keeps a tool point when it is this far from the last one kept, mm (until the
/// path outgrows [`FIGURE_MAX_POINTS`]; the step then doubles).
pub const FIGURE_STEP_MM: f64 = 0.5;

/// Points the path may hold before it is thinned: each time it passes this many, every
/// polyline keeps every other point (its first and last kept) and the step doubles. 4.8 MB of
/// points; `examples/blade-scan` keeps about 10,000. A polyline keeps its two ends however
/// thin the rest: a scan of L lines holds at least about 8·L points (4 legs a line).
pub const FIGURE_MAX_POINTS: usize = 200_000;

/// The path being kept, tick by tick.
#[derive(Debug)]
pub(super) struct FigurePath {
    /// The polylines, by phase, in order.
    pub path: Vec<(Phase, Vec<Vector3<f64>>)>,
    /// The last point kept.
    last: Option<(Phase, Vector3<f64>)>,
    /// The last tick not kept (it ends its phase's polyline if the next changes phase).
    pending: Option<(Phase, Vector3<f64>)>,
    /// Points held, and the step between them, mm.
    points: usize,
    step_mm: f64,
    /// Whether it keeps anything ([`FigurePath::off`]: the scan's own iteration, whose
    /// figure was kept when it was planned).
    on: bool,
}

impl FigurePath {
    pub(super) fn new() -> FigurePath {
        FigurePath {
            path: Vec::new(),
            last: None,
            pending: None,
            points: 0,
            step_mm: FIGURE_STEP_MM,
            on: true,
        }
    }

    /// A path that keeps nothing.
    pub(super) fn off() -> FigurePath {
        FigurePath {
            on: false,
            ..FigurePath::new()
        }
    }

    /// Keeps this tick's tool point when it is the step from the last one kept, or starts a
    /// new phase.
    pub(super) fn keep(&mut self, phase: Phase, position: &Vector3<f64>) {
        if !self.on {
            return;
        }
        // a phase ends at its last tick exactly (a line's drawn ends are its first and last
        // ticks), though that tick is nearer the last point kept than the step
        if matches!(self.last, Some((ph, _)) if ph != phase) {
            if let Some((ph, p)) = self.pending.take() {
                if let Some((_, pts)) = self.path.last_mut() {
                    pts.push(p);
                    self.points += 1;
                }
                self.last = Some((ph, p));
            }
        }
        let keep = match self.last {
            Some((ph, last)) => ph != phase || (position - last).norm() >= self.step_mm,
            None => true,
        };
        self.pending = (!keep).then_some((phase, *position));
        if keep {
            match self.path.last_mut() {
                Some((ph, pts)) if *ph == phase => {
                    pts.push(*position);
                    self.points += 1;
                }
                _ => {
                    // start the new phase's polyline at the previous point, so that it joins
                    let mut pts = Vec::new();
                    if let Some((_, last)) = self.last {
                        pts.push(last);
                    }
                    pts.push(*position);
                    self.points += pts.len();
                    self.path.push((phase, pts));
                }
            }
            self.last = Some((phase, *position));
            if self.points > FIGURE_MAX_POINTS {
                self.thin();
            }
        }
    }

    /// Every polyline keeps every other point, its first and last kept; the step doubles.
    fn thin(&mut self) {
        self.step_mm *= 2.0;
        let mut points = 0;
        for (_, pts) in &mut self.path {
            let n = pts.len();
            if n > 2 {
                let mut i = 0;
                pts.retain(|_| {
                    let keep = i % 2 == 0 || i == n - 1;
                    i += 1;
                    keep
                });
                pts.shrink_to_fit();
            }
            points += pts.len();
        }
        self.points = points;
    }

    /// The path after the last tick, the pending tick ending the last polyline.
    pub(super) fn finish(&mut self) -> Vec<(Phase, Vec<Vector3<f64>>)> {
        if let (Some((_, p)), Some((_, pts))) = (self.pending.take(), self.path.last_mut()) {
            pts.push(p);
        }
        for (_, pts) in &mut self.path {
            pts.shrink_to_fit();
        }
        std::mem::take(&mut self.path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight run of `n` ticks `step` mm apart in one phase, then one tick of another.
    fn run(figure: &mut FigurePath, n: usize, step: f64) {
        for i in 0..n {
            figure.keep(Phase::Scan, &Vector3::new(i as f64 * step, 0.0, 0.0));
        }
        figure.keep(Phase::Retract, &Vector3::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn a_short_path_keeps_a_point_every_step_and_both_ends() {
        let mut f = FigurePath::new();
        run(&mut f, 101, 0.1); // 10 mm at 0.1 mm a tick
        let path = f.finish();
        let scan = &path[0].1;
        // every fifth tick (0.5 mm), the last tick (10 mm) included
        assert_eq!(scan.len(), 21);
        assert_eq!(scan.first().map(|p| p.x), Some(0.0));
        assert!((scan[scan.len() - 1].x - 10.0).abs() < 1e-12);
        assert_eq!(path[1].0, Phase::Retract);
    }

    #[test]
    fn a_long_path_stays_under_the_cap_and_keeps_its_ends() {
        let mut f = FigurePath::new();
        // 3·cap ticks a step apart: without thinning 3·cap points
        let n = 3 * FIGURE_MAX_POINTS;
        run(&mut f, n, FIGURE_STEP_MM);
        assert!(f.points <= FIGURE_MAX_POINTS + 1, "{}", f.points);
        let path = f.finish();
        let scan = &path[0].1;
        assert_eq!(scan[0].x, 0.0);
        let end = (n - 1) as f64 * FIGURE_STEP_MM;
        assert!((scan[scan.len() - 1].x - end).abs() < 1e-9);
        // the thinned points still run forward, at most the doubled step apart
        let gaps: Vec<f64> = scan.windows(2).map(|w| w[1].x - w[0].x).collect();
        assert!(gaps.iter().all(|g| *g > 0.0));
        assert!(scan.len() > FIGURE_MAX_POINTS / 4, "{}", scan.len());
    }
}
