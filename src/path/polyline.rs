//! Straight segments through points in the given order, parametrised by arc length.

use nalgebra::Vector3;

use super::{check_finite_points, drop_consecutive_duplicates, PathError};

/// The points as given, joined by straight segments. u is the arc length from the first point
/// (mm), so arc lengths are exact. Points within [`super::DUPLICATE_MM`] of the previous one
/// are dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    points: Vec<Vector3<f64>>,
    /// knots[i] = arc length from points[0] to points[i].
    knots: Vec<f64>,
    input_points: usize,
    /// A closed profile: the last vertex is the first again (the closing segment).
    closed: bool,
}

impl Polyline {
    /// Refuses non-finite points and fewer than two distinct consecutive points.
    pub fn through(points: &[Vector3<f64>]) -> Result<Polyline, PathError> {
        check_finite_points(points)?;
        let kept = drop_consecutive_duplicates(points);
        if kept.len() < 2 {
            return Err(PathError::TooFewPoints {
                kind: "polyline".into(),
                needed: 2,
                got: points.len(),
                distinct: kept.len(),
            });
        }
        let mut knots = Vec::with_capacity(kept.len());
        let mut total = 0.0;
        knots.push(0.0);
        for w in kept.windows(2) {
            total += (w[1] - w[0]).norm();
            knots.push(total);
        }
        if !total.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the polyline's length ({total} mm)"),
            });
        }
        Ok(Polyline {
            points: kept,
            knots,
            input_points: points.len(),
            closed: false,
        })
    }

    /// The closed polyline through `points`: the segments through them and the closing one
    /// back to the first. A last point within [`super::DUPLICATE_MM`] of the first is that
    /// first point again (dropped, not a zero-length segment). Refuses non-finite points and
    /// fewer than three distinct consecutive points (two make no closed profile).
    pub fn closed_through(points: &[Vector3<f64>]) -> Result<Polyline, PathError> {
        check_finite_points(points)?;
        let kept = super::closed::seam_distinct(points);
        if kept.len() < 3 {
            return Err(PathError::TooFewPoints {
                kind: "closed polyline".into(),
                needed: 3,
                got: points.len(),
                distinct: kept.len(),
            });
        }
        let mut round: Vec<Vector3<f64>> = kept.iter().map(|&i| points[i]).collect();
        round.push(round[0]);
        let mut line = Polyline::through(&round)?;
        line.input_points = points.len();
        line.closed = true;
        Ok(line)
    }

    /// Whether the polyline is closed ([`Polyline::closed_through`]).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The vertices kept (consecutive duplicates dropped), mm.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Arc length at each vertex, mm.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Points given to [`Polyline::through`].
    pub fn input_points(&self) -> usize {
        self.input_points
    }

    /// Points the polyline passes through: the input less consecutive duplicates (closed:
    /// the first point counted once).
    pub fn used_points(&self) -> usize {
        self.points.len() - usize::from(self.closed)
    }

    /// [0, total length].
    pub fn domain(&self) -> (f64, f64) {
        (0.0, self.knots[self.knots.len() - 1])
    }

    /// Segment i with knots[i] ≤ u < knots[i+1], clamped to the first and last segments.
    fn segment(&self, u: f64) -> usize {
        let last = self.knots.len() - 2;
        self.knots
            .partition_point(|&k| k <= u)
            .saturating_sub(1)
            .min(last)
    }

    /// The segment a scan in direction `dir` (±1) follows from u: at a vertex, the one ahead.
    pub(crate) fn segment_towards(&self, u: f64, dir: f64) -> usize {
        let i = self.segment(u);
        if dir < 0.0 && i > 0 && u <= self.knots[i] {
            i - 1
        } else {
            i
        }
    }

    /// X(u); the vertices are returned exactly at their knots, beyond the ends the end segments
    /// are extended.
    pub fn point(&self, u: f64) -> Vector3<f64> {
        let u = self.wrap(u);
        let i = self.segment(u);
        self.point_on(i, u)
    }

    pub(crate) fn point_on(&self, i: usize, u: f64) -> Vector3<f64> {
        let (k0, k1) = (self.knots[i], self.knots[i + 1]);
        if u == k1 {
            return self.points[i + 1];
        }
        let f = (u - k0) / (k1 - k0);
        self.points[i] + (self.points[i + 1] - self.points[i]) * f
    }

    /// Unit direction of segment i.
    pub(crate) fn direction_of(&self, i: usize) -> Vector3<f64> {
        (self.points[i + 1] - self.points[i]) / (self.knots[i + 1] - self.knots[i])
    }

    /// dX/du: the unit direction of the segment containing u (at a vertex, the one starting there).
    pub fn derivative(&self, u: f64) -> Vector3<f64> {
        self.direction_of(self.segment(self.wrap(u)))
    }

    /// u taken round into the domain when closed (beyond the ends of an open polyline the end
    /// segments extend).
    fn wrap(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if self.closed && (u < a || u > b) && u.is_finite() {
            a + (u - a).rem_euclid(b - a)
        } else {
            u
        }
    }

    /// Nearest point over all segments (exact projection on each).
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for i in 0..self.points.len() - 1 {
            let (k0, k1) = (self.knots[i], self.knots[i + 1]);
            let d = self.direction_of(i);
            let t = (p - self.points[i]).dot(&d).clamp(0.0, k1 - k0);
            let q = self.points[i] + d * t;
            let dist = (p - q).norm_squared();
            if dist < best.0 {
                best = (dist, (k0 + t).min(k1));
            }
        }
        best.1
    }
}
