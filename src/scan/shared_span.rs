//! Sections at one span position: a line that cannot be planned because its section and a
//! neighbour lie in one plane (every point of a blade file at one `x`, or a section copied
//! under the next id with one point changed) is blamed on the sections, not on
//! `probe.outside` or `sections.fit` (issue 35).
//!
//! The surface's span direction at a point of section i comes from where its neighbours cross
//! the normal plane there (`surface.rs`). When the neighbours lie in the plane of section i,
//! those crossings lie in that plane too: the "surface" is the plane itself, its normal the
//! plane's normal wherever the sections differ, and a round-off direction where they
//! coincide. The normals then lie across an outside direction in the plane, or swing by
//! nearly a step along the line. This is checked only once a line has failed so, since a
//! flat part scanned along rings that lie in one plane is a surface of its own.

use nalgebra::{SymmetricEigen, Vector3};

use super::error::{SharedPlane, SurfaceError};
use super::sections::MeasuredSection;

/// Curve samples of a section without its points (a line interpolated by `cscan.index_mm`).
const CURVE_SAMPLES: usize = 65;

/// A section's points spread less than this fraction of their extent off the second
/// principal axis are on a straight line: they lie in no one plane.
const STRAIGHT_REL: f64 = 1e-6;

/// A section whose points stand off its best plane by more than this fraction of their
/// extent is not a plane cut: it has no plane to share.
const FLAT_REL: f64 = 1e-3;

/// A neighbour lies in the plane when its points stand off it by at most twice the section's
/// own thickness plus this fraction of the extent (round-off of the plane).
const IN_PLANE_REL: f64 = 1e-9;

/// The plane of a section's points: a unit normal, the points' centroid, mm, and the largest
/// distance of a point from the plane and the points' extent (the standard deviation along
/// the principal axis), mm.
struct Plane {
    normal: Vector3<f64>,
    centroid: Vector3<f64>,
    thickness_mm: f64,
    extent_mm: f64,
}

/// The points a section is judged by: its measured points, or samples of its curve.
fn points_of(section: &MeasuredSection) -> Vec<Vector3<f64>> {
    if section.points.len() >= 3 {
        return section.points.clone();
    }
    let (a, b) = section.curve.domain();
    (0..CURVE_SAMPLES)
        .map(|k| {
            section
                .curve
                .point(a + (b - a) * k as f64 / (CURVE_SAMPLES - 1) as f64)
        })
        .collect()
}

/// The best plane of `points`, `None` when they are fewer than 3, not finite, on a straight
/// line or not flat.
fn plane_of(points: &[Vector3<f64>]) -> Option<Plane> {
    if points.len() < 3 || points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return None;
    }
    let centroid = super::sections::centroid(points);
    let cov = points.iter().fold(nalgebra::Matrix3::zeros(), |m, p| {
        let d = p - centroid;
        m + d * d.transpose()
    }) / points.len() as f64;
    let eig = SymmetricEigen::new(cov);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let extent_mm = eig.eigenvalues[order[0]].max(0.0).sqrt();
    let second = eig.eigenvalues[order[1]].max(0.0).sqrt();
    if extent_mm <= 0.0 || second <= STRAIGHT_REL * extent_mm {
        return None;
    }
    let normal = eig.eigenvectors.column(order[2]).into_owned().normalize();
    let thickness_mm = points
        .iter()
        .map(|p| (p - centroid).dot(&normal).abs())
        .fold(0.0, f64::max);
    (thickness_mm <= FLAT_REL * extent_mm).then_some(Plane {
        normal,
        centroid,
        thickness_mm,
        extent_mm,
    })
}

/// Whether every one of `points` lies in `plane`.
fn in_plane(plane: &Plane, points: &[Vector3<f64>]) -> bool {
    let tol = 2.0 * plane.thickness_mm + IN_PLANE_REL * plane.extent_mm;
    !points.is_empty()
        && points
            .iter()
            .all(|p| (p - plane.centroid).dot(&plane.normal).abs() <= tol)
}

/// [`SurfaceError::OnePlane`] when section `index` and a neighbour (the one before, else the
/// one after) lie in one plane; `effect` says what the line met there. `None` otherwise.
pub(crate) fn shared_span_position(
    sections: &[MeasuredSection],
    index: usize,
    effect: &'static str,
) -> Option<SurfaceError> {
    let plane = plane_of(&points_of(sections.get(index)?))?;
    let neighbour = [index.checked_sub(1), Some(index + 1)]
        .into_iter()
        .flatten()
        .filter(|&j| j < sections.len())
        .find(|&j| in_plane(&plane, &points_of(&sections[j])))?;
    let in_it = sections
        .iter()
        .filter(|s| in_plane(&plane, &points_of(s)))
        .count();
    // the normal's sign chosen so that its largest component is positive
    let big = plane.normal.iamax();
    let normal = plane.normal * plane.normal[big].signum();
    let (first, second) = (index.min(neighbour), index.max(neighbour));
    Some(SurfaceError::OnePlane(Box::new(SharedPlane {
        section: index,
        neighbour,
        sources: [
            sections[first].source.clone(),
            sections[second].source.clone(),
        ],
        normal: [normal.x, normal.y, normal.z],
        offset_mm: normal.dot(&plane.centroid),
        in_plane: in_it,
        sections: sections.len(),
        effect,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(r: f64, z: f64) -> Vec<Vector3<f64>> {
        (0..40)
            .map(|k| {
                let a = k as f64 * 0.1;
                Vector3::new(r * a.cos(), r * a.sin(), z)
            })
            .collect()
    }

    #[test]
    fn a_plane_needs_points_off_a_straight_line_and_flat() {
        assert!(plane_of(&ring(10.0, 0.0)).is_some());
        let line: Vec<_> = (0..10).map(|k| Vector3::new(k as f64, 0.0, 0.0)).collect();
        assert!(plane_of(&line).is_none());
        let helix: Vec<_> = ring(10.0, 0.0)
            .into_iter()
            .enumerate()
            .map(|(k, p)| p + Vector3::new(0.0, 0.0, k as f64))
            .collect();
        assert!(plane_of(&helix).is_none());
    }

    #[test]
    fn a_ring_in_the_plane_is_in_it_and_one_above_is_not() {
        let plane = plane_of(&ring(10.0, 0.0)).unwrap();
        assert!(in_plane(&plane, &ring(12.0, 0.0)));
        assert!(!in_plane(&plane, &ring(12.0, 1e-3)));
    }
}
