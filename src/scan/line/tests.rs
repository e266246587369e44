//! Unit tests of one scan line against closed forms worked out by hand: the probe path over a
//! parabolic cylinder (the offset curve's arc length, speed and turning), the nodes' contract
//! at the knots, the table's interpolant and its inverse, and the poses (the slowdown is in
//! `plan_tests.rs`).

use nalgebra::Vector3;

use super::geometry::tool_pose;
use super::probe_table::{MAX_PANELS, PANEL_MM};
use super::*;
use crate::io::config::{Outside, Probe, XAxis};
use crate::path::{fit_polynomial, fit_spline, line, Curve};
use crate::scan::surface::{Surface, Warm};

/// Two straight sections along y in the plane z = 0, at x = 0 and x = 10, `length_mm` long:
/// the normal T × S = (0, 1, 0) × (1, 0, 0) = −z (a line over them flips it with
/// `normal_sign = −1` to face +z), the same on every point.
pub(in crate::scan) fn plane(length_mm: f64) -> [Curve; 2] {
    [0.0, 10.0].map(|x| line(Vector3::new(x, 0.0, 0.0), Vector3::new(x, length_mm, 0.0)).unwrap())
}

#[test]
fn on_a_plane_the_probe_path_is_the_section_lifted_and_inverts_exactly() {
    // the probe runs 20 mm above the plane, parallel, so its arc length is the parameter
    let c = plane(50.0);
    let curves = [&c[0], &c[1]];
    let geometry = LineGeometry {
        surface: Surface::new(&curves),
        index: 0,
        u_start: 50.0,
        u_end: 0.0,
        normal_sign: -1.0, // (0,1,0) × (1,0,0) = −z: flip to face +z
        x_sense: -1.0,
        probe: Probe {
            standoff_mm: 20.0,
            tilt_rad: 0.0,
            outside: Outside::Direction(Vector3::z()),
            x_axis: XAxis::Travel,
        },
    };
    let table = ProbeTable::build(&geometry).unwrap();
    assert!((table.length_mm() - 50.0).abs() < 1e-9);
    // the tool's orientation is the same matrix at every node: no turn, named at the start
    assert_eq!((table.max_turn_rad_mm, table.max_turn_at_mm), (0.0, 0.0));
    let mut hint = 0;
    for s in [0.0, 0.1, 12.345, 49.99, 50.0] {
        let v = table.invert(s, &mut hint);
        assert!((v - s).abs() < 1e-9, "{s} -> {v}");
    }
    let mut cursor = LineCursor::new(geometry, &table);
    let p = cursor.at(10.0).unwrap();
    assert!((p.position - Vector3::new(0.0, 40.0, 20.0)).norm() < 1e-9);
    assert!((p.rotation * Vector3::x() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
}

/// Radius of curvature at the vertex of the parabola y = x²/(2R), mm.
pub(in crate::scan) const R: f64 = 20.0;
/// Standoff of the parabola's probe, mm.
pub(in crate::scan) const H: f64 = 5.0;

fn probe(standoff_mm: f64, tilt_rad: f64) -> Probe {
    Probe {
        standoff_mm,
        tilt_rad,
        outside: Outside::Direction(-Vector3::y()),
        x_axis: XAxis::Travel,
    }
}

/// The parabola y = x²/(2R) for x in [`x0`, `x1`] in the plane z = 0 and its copy 10 mm
/// along z: a parabolic cylinder. The quadratic fitted along x is X(u) = (u, u²/(2R), z)
/// to round-off, u = x; the span direction is +z exactly, the normal T × z = (t, −1)/√(1+t²)
/// (t = x/R) faces away from the centre of curvature (0, R): the probe, at X + H·n, runs on
/// the convex side, on the offset curve of radius ρ + H.
pub(in crate::scan) fn parabolas(x0: f64, x1: f64) -> [Curve; 2] {
    [0.0, 10.0].map(|z| {
        let points: Vec<_> = (0..=40)
            .map(|j| {
                let x = x0 + (x1 - x0) * f64::from(j) / 40.0;
                Vector3::new(x, x * x / (2.0 * R), z)
            })
            .collect();
        fit_polynomial(&points, 2, Some(Vector3::x())).unwrap()
    })
}

pub(in crate::scan) fn over<'a>(
    curves: &'a [&'a Curve],
    u_start: f64,
    u_end: f64,
) -> LineGeometry<'a> {
    LineGeometry {
        surface: Surface::new(curves),
        index: 0,
        u_start,
        u_end,
        normal_sign: 1.0,
        x_sense: 1.0,
        probe: probe(H, 0.0),
    }
}

/// Arc length of the parabola from its vertex to x: (R/2)(t√(1+t²) + asinh t).
fn arc(x: f64) -> f64 {
    let t = x / R;
    0.5 * R * (t * (1.0 + t * t).sqrt() + t.asinh())
}

/// Tangent angle of the parabola at x; the tool turns by its change, about z.
fn phi(x: f64) -> f64 {
    (x / R).atan()
}

/// Length of the probe path from x0 to x1: on the offset curve ds = |X'|dx + H·dφ.
pub(in crate::scan) fn probe_arc(x0: f64, x1: f64) -> f64 {
    arc(x1) - arc(x0) + H * (phi(x1) - phi(x0))
}

/// ds/dx of the probe path: √(1+t²) + H·dφ/dx, dφ/dx = 1/(R(1+t²)).
fn probe_speed(x: f64) -> f64 {
    let t = x / R;
    (1.0 + t * t).sqrt() + H / (R * (1.0 + t * t))
}

/// Relative error allowed on the table's s and σ: the central difference's ~1e-10 (the
/// constants' doc) and Simpson's h⁴ term (~1e-14 per panel), with a factor 10 of room.
const TABLE_REL: f64 = 1e-9;

/// x from −10.125 to 29.875: V = 40 mm in 160 panels of exactly 0.25 mm, the vertex at the
/// middle of the panel from 10 to 10.25 mm.
pub(in crate::scan) const X0: f64 = -10.125;
pub(in crate::scan) const X1: f64 = 29.875;

#[test]
fn over_a_parabola_the_table_is_the_offset_curve_in_closed_form() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    assert_eq!(table.panels(), 160);
    for (j, (&v, (&s, &sigma))) in table
        .v
        .iter()
        .zip(table.s.iter().zip(&table.sigma))
        .enumerate()
    {
        assert_eq!(v, 0.25 * j as f64);
        let want = probe_arc(X0, X0 + v);
        assert!(
            (s - want).abs() <= TABLE_REL * want.max(1.0),
            "s[{j}] {s} vs {want}"
        );
        let want = probe_speed(X0 + v);
        assert!(
            (sigma - want).abs() <= TABLE_REL * want,
            "σ[{j}] {sigma} vs {want}"
        );
    }
    let length = probe_arc(X0, X1);
    assert!((table.length_mm() - length).abs() <= TABLE_REL * length);
    let surface = arc(X1) - arc(X0);
    assert!((table.surface_length_mm - surface).abs() <= TABLE_REL * surface);
    // the largest turn per mm is over the panel centred on the vertex (the curvature
    // 1/(R(1+t²))^{3/2} falls off on both sides, by ~1e-4 relative over a panel): its angle
    // over its probe arc, and its middle is the vertex
    let turn = 2.0 * phi(0.125) / probe_arc(-0.125, 0.125);
    assert!(
        (table.max_turn_rad_mm - turn).abs() <= 1e-8 * turn,
        "{} vs {turn}",
        table.max_turn_rad_mm
    );
    assert!((table.max_turn_at_mm - probe_arc(X0, 0.0)).abs() <= 1e-8);
    // ∫ n ds over the probe path: n|X'|dx = (t, −1)dx and n·H dφ, n = (sin φ, −cos φ)
    let sum = Vector3::new(
        (X1 * X1 - X0 * X0) / (2.0 * R) - H * (phi(X1).cos() - phi(X0).cos()),
        -(X1 - X0) - H * (phi(X1).sin() - phi(X0).sin()),
        0.0,
    );
    // the table sums it by the trapezoid rule: an error of at most V·h²/12·|n''|max per mm,
    // h = 0.3 mm of probe path, |n''| ≤ 1/ρ² ≤ 1/R²: 1e-3 of the 40 mm, so below 3e-5 of
    // the sum's length (> 40)
    let got = table.mean_normal;
    assert!((got.norm() - 1.0).abs() < 1e-15);
    assert!(
        (got - sum.normalize()).norm() < 3e-5,
        "{got} vs {}",
        sum.normalize()
    );
}

#[test]
fn the_table_run_backwards_is_the_mirror_of_the_table_run_forwards() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let forwards = ProbeTable::build(&over(&curves, X0, X1)).unwrap();
    let backwards = ProbeTable::build(&over(&curves, X1, X0)).unwrap();
    let m = forwards.panels();
    assert_eq!(backwards.panels(), m);
    let length = forwards.length_mm();
    for j in 0..=m {
        assert_eq!(backwards.v[j], 0.25 * j as f64);
        let mirrored = length - forwards.s[m - j];
        assert!(
            (backwards.s[j] - mirrored).abs() <= TABLE_REL * length,
            "{j}"
        );
        assert!((backwards.sigma[j] - forwards.sigma[m - j]).abs() <= TABLE_REL * 2.0);
    }
    assert!((backwards.max_turn_at_mm - (length - forwards.max_turn_at_mm)).abs() < 1e-8);
    assert!((backwards.mean_normal - forwards.mean_normal).norm() < 1e-12);
}

/// Sections along y whose first is a spline through (0, y, 0) for the y in `knots`: a
/// straight line whose knots are those y (chord lengths from the first point).
fn knotted(knots: &[f64]) -> [Curve; 2] {
    let points: Vec<_> = knots.iter().map(|&y| Vector3::new(0.0, y, 0.0)).collect();
    let last = knots[knots.len() - 1];
    [
        fit_spline(&points).unwrap(),
        line(Vector3::new(10.0, 0.0, 0.0), Vector3::new(10.0, last, 0.0)).unwrap(),
    ]
}

/// The nodes' contract: 0 and V at the ends, every break (knot) among them, each gap between
/// breaks cut into the fewest equal panels of at most `panel`.
fn check_nodes(nodes: &[f64], breaks: &[f64], big_v: f64, panel: f64) {
    assert_eq!(nodes[0], 0.0);
    assert_eq!(nodes[nodes.len() - 1], big_v);
    let mut from = 0;
    for &b in breaks.iter().chain([&big_v]) {
        let to = nodes.iter().position(|&v| v == b).unwrap_or_else(|| {
            panic!("break {b} not among the nodes {nodes:?}");
        });
        let count = to - from;
        let gap = nodes[to] - nodes[from];
        let h = gap / count as f64;
        for k in from..to {
            let step = nodes[k + 1] - nodes[k];
            // equal panels, to the round-off of from + h·k (coordinates below 20 mm)
            assert!((step - h).abs() < 1e-14, "step {step} vs {h}");
        }
        assert!(h <= panel * (1.0 + 1e-15), "{h} > {panel}");
        assert!(
            count == 1 || gap / (count - 1) as f64 > panel,
            "not the fewest panels"
        );
        from = to;
    }
    assert_eq!(from, nodes.len() - 1);
}

#[test]
fn the_nodes_hold_every_knot_inside_the_line_in_either_direction() {
    // knots at y = 0, 3, 7.1, 10, 15; the line from u = 1 to 12.4 (V = 11.4 mm, panels of at
    // most V/64 = 0.178125 mm), and back
    let c = knotted(&[0.0, 3.0, 7.1, 10.0, 15.0]);
    let curves = [&c[0], &c[1]];
    let big_v: f64 = 12.4 - 1.0;
    let panel = big_v / 64.0;
    let nodes = ProbeTable::nodes(&over(&curves, 1.0, 12.4));
    check_nodes(&nodes, &[3.0 - 1.0, 7.1 - 1.0, 10.0 - 1.0], big_v, panel);
    let nodes = ProbeTable::nodes(&over(&curves, 12.4, 1.0));
    check_nodes(&nodes, &[12.4 - 10.0, 12.4 - 7.1, 12.4 - 3.0], big_v, panel);
    // a line ending on a knot and starting on one: those are its ends, not breaks
    let nodes = ProbeTable::nodes(&over(&curves, 3.0, 10.0));
    check_nodes(&nodes, &[7.1 - 3.0], 7.0, 7.0 / 64.0);
    // a long line: panels of PANEL_MM
    let nodes = ProbeTable::nodes(&over(&curves, 0.0, 15.0 + 5.0));
    // panels per gap: ⌈3/0.25⌉ + ⌈4.1/0.25⌉ + ⌈2.9/0.25⌉ + ⌈5/0.25⌉ + ⌈5/0.25⌉ = 12 + 17
    // + 12 + 20 + 20
    assert_eq!(nodes.len(), 81 + 1);
    check_nodes(&nodes, &[3.0, 7.1, 10.0, 15.0], 20.0, PANEL_MM);
}

#[test]
fn a_knot_that_rounds_onto_the_end_is_not_a_break() {
    // the knot 1 − 2⁻⁵³ lies inside (−0.75, 1), but 1 − 2⁻⁵³ + 0.75 rounds (to even) onto
    // 1.75 = V: as a break it would make a panel of length 0 (ds = 0, a turn of 0/0 per mm)
    let k = 1.0 - f64::EPSILON / 2.0;
    assert_eq!(k + 0.75, 1.75);
    let c = knotted(&[0.0, k, 2.0, 3.0]);
    assert_eq!(c[0].knots_between(-0.75, 1.0), &[0.0, k]);
    let curves = [&c[0], &c[1]];
    let nodes = ProbeTable::nodes(&over(&curves, -0.75, 1.0));
    check_nodes(&nodes, &[0.75], 1.75, 1.75 / 64.0);
    // ⌈0.75/(1.75/64)⌉ + ⌈1/(1.75/64)⌉ = 28 + 37 panels
    assert_eq!(nodes.len(), 65 + 1);
}

#[test]
fn a_huge_line_has_at_most_max_panels() {
    // 2 km: panels of 2e6/4e6 = 0.5 mm, not 0.25
    let c = plane(2e6);
    let curves = [&c[0], &c[1]];
    let nodes = ProbeTable::nodes(&over(&curves, 0.0, 2e6));
    assert_eq!(nodes.len(), MAX_PANELS + 1);
    assert_eq!(nodes[1], 0.5);
    assert_eq!(nodes[MAX_PANELS], 2e6);
}

#[test]
fn arc_at_interpolates_the_closed_form_and_invert_is_its_inverse() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let m = table.panels();
    let big_v = table.v[m];
    let length = table.length_mm();
    // at the nodes the interpolant is the table (τ = 0; the last node τ = 1), to an ulp
    for j in [0, 1, 40, 41, 159, 160] {
        let (s, d) = table.arc_at(table.v[j], &mut 0);
        assert!(
            (s - table.s[j]).abs() <= 4.0 * f64::EPSILON * table.s[j],
            "{j}"
        );
        assert!(
            (d - table.sigma[j]).abs() <= 4.0 * f64::EPSILON * table.sigma[j],
            "{j}"
        );
    }
    // between them: a cubic Hermite's error ≤ h⁴/384·|s⁽⁴⁾| ≈ 1e-5·1e-4 on s and
    // ≈ h³/24·|s⁽⁴⁾| ≈ 1e-7 on σ here, plus the table's 1e-9
    let mut hint = m + 7; // past the end: clamped, then searched down
    for v in [39.9, 0.1, 10.125, 3.3, 27.77, 39.99, 0.01] {
        let (s, d) = table.arc_at(v, &mut hint);
        let want = probe_arc(X0, X0 + v);
        assert!((s - want).abs() < 1e-8, "s({v}) {s} vs {want}");
        let want = probe_speed(X0 + v);
        assert!((d - want).abs() < 2e-7, "σ({v}) {d} vs {want}");
        assert!(
            table.v[hint] <= v && v < table.v[hint + 1],
            "{v}: panel {hint}"
        );
    }
    // outside [0, V] the ends
    assert_eq!(
        table.arc_at(-1.0, &mut 3),
        (0.0, table.arc_at(0.0, &mut 0).1)
    );
    let end = table.arc_at(big_v + 1.0, &mut 0);
    assert_eq!(end, table.arc_at(big_v, &mut 0));
    assert!((end.0 - length).abs() <= 4.0 * f64::EPSILON * length);
    assert_eq!(
        table.arc_at(big_v, &mut 0).0,
        table.arc_at(big_v, &mut m.clone()).0
    );

    // invert: s(invert(s)) = s to the Newton's stopping residual, 1e-14·(1 + s) (and its
    // round-off); the v against the closed form's inverse to the table's error over σ ≥ 1
    let mut hint = 150;
    for s in [
        1e-9,
        0.3,
        44.0,
        13.0,
        13.0 + 1e-12,
        20.0,
        length * (1.0 - 1e-15),
        7.5,
    ] {
        let v = table.invert(s, &mut hint);
        let (back, _) = table.arc_at(v, &mut 0);
        assert!((back - s).abs() <= 4e-14 * (1.0 + s), "{s}: {back}");
        assert!(
            table.v[hint] <= v && v <= table.v[hint + 1],
            "{s}: panel {hint}"
        );
        let want = probe_arc(X0, X0 + v);
        assert!(
            (want - s).abs() < 1e-8,
            "{s}: the closed form {want} at {v}"
        );
    }
    let mut hint = 77;
    assert_eq!(table.invert(0.0, &mut hint), 0.0);
    assert_eq!(hint, 0);
    assert_eq!(table.invert(-1.0, &mut hint), 0.0);
    hint = 77;
    assert_eq!(table.invert(length, &mut hint), big_v);
    assert_eq!(hint, m - 1);
    assert_eq!(table.invert(length + 1.0, &mut 0), big_v);
    // a hint past the last panel is clamped to it, then searched down
    let mut hint = m + 7;
    let v = table.invert(20.0, &mut hint);
    assert!((table.arc_at(v, &mut 0).0 - 20.0).abs() <= 4e-14 * 21.0);
    assert!(table.v[hint] <= v && v <= table.v[hint + 1]);
}

#[test]
fn invert_returns_the_end_exactly_where_the_last_panel_does_not_add_up() {
    // nodes from + h·k: the last panel's v[m−1] + (v[m] − v[m−1]) need not round to v[m]
    let c = knotted(&[0.0, 3.0, 7.1, 10.0, 15.0]);
    let curves = [&c[0], &c[1]];
    for (a, b) in [(1.0, 12.4), (0.3, 14.1), (12.4, 1.0), (0.7, 9.9)] {
        let table = ProbeTable::build(&over(&curves, a, b)).unwrap();
        let m = table.panels();
        let length = table.length_mm();
        assert_eq!(table.invert(length, &mut 0), table.v[m], "{a}..{b}");
        // straight sections: the probe path is the parameter, σ = 1 (the difference
        // quotient's round-off, ~1e-12 for coordinates of 15 mm)
        assert!((length - (b - a).abs()).abs() < 1e-9);
        let mut hint = 0;
        for s in [0.05, 2.0, 5.0, length - 0.01] {
            assert!((table.invert(s, &mut hint) - s).abs() < 1e-9);
        }
    }
}

#[test]
fn the_cursor_is_the_line_at_the_inverted_arc() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X1, X0);
    let table = ProbeTable::build(&line).unwrap();
    let mut cursor = LineCursor::new(line, &table);
    for s in [0.0, 3.0, 22.5, table.length_mm()] {
        let got = cursor.at(s).unwrap();
        let v = table.invert(s, &mut 0);
        // the same point; the cursor's warm starts may differ from a fresh one's by an ulp
        let want = line.at(v, &mut Warm::default()).unwrap();
        assert!((got.surface.u - want.surface.u).abs() < 1e-14);
        assert!((got.rotation.matrix() - want.rotation.matrix()).norm() < 1e-14);
        // the probe stands H off the surface along the normal, which faces −y at the vertex
        let x = X1 - v;
        let n = Vector3::new(x / R, -1.0, 0.0).normalize();
        let want = Vector3::new(x, x * x / (2.0 * R), 0.0) + n * H;
        assert!(
            (got.position - want).norm() < 1e-12,
            "{s}: {}",
            got.position
        );
    }
}

#[test]
fn the_tilted_pose_turns_the_beam_about_the_tool_y() {
    // a floor facing up, x_dir not orthogonal to the normal: x is its projection
    let (p, r) = tool_pose(
        &Vector3::new(1.0, 2.0, 3.0),
        &Vector3::z(),
        &Vector3::new(2.0, 0.0, 5.0),
        &probe(20.0, 0.3),
    );
    // R0 = [x, y, z] = [(1,0,0), (0,−1,0), (0,0,−1)], then R_y(0.3): the tool x is
    // cos·x0 − sin·z0, the beam sin·x0 + cos·z0
    let (s, c) = 0.3f64.sin_cos();
    let tol = 4.0 * f64::EPSILON;
    assert!((r * Vector3::x() - Vector3::new(c, 0.0, s)).norm() < tol);
    assert!((r * Vector3::y() - Vector3::new(0.0, -1.0, 0.0)).norm() < tol);
    let beam = Vector3::new(s, 0.0, -c);
    assert!((r * Vector3::z() - beam).norm() < tol);
    assert!((p - (Vector3::new(1.0, 2.0, 3.0) - 20.0 * beam)).norm() < 20.0 * tol);
    // untilted, the same x_dir
    let (p, r) = tool_pose(
        &Vector3::new(1.0, 2.0, 3.0),
        &Vector3::z(),
        &Vector3::new(2.0, 0.0, 5.0),
        &probe(20.0, 0.0),
    );
    assert_eq!(r * Vector3::x(), Vector3::x());
    assert_eq!(p, Vector3::new(1.0, 2.0, 23.0));
}

#[test]
fn the_direction_the_length_and_the_senses_of_a_line() {
    let a = line(Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 50.0, 0.0)).unwrap();
    let b = line(Vector3::new(10.0, 0.0, 0.0), Vector3::new(10.0, 50.0, 0.0)).unwrap();
    let curves = [&a, &b];
    let mut g = over(&curves, 10.0, 35.0);
    assert_eq!((g.direction(), g.parameter_length()), (1.0, 25.0));
    g.u_end = 10.0;
    assert_eq!((g.direction(), g.parameter_length()), (1.0, 0.0));
    g.u_end = 4.0;
    assert_eq!((g.direction(), g.parameter_length()), (-1.0, 6.0));
    // backwards from u = 10: v = 2 is u = 8; the normal T × S = (0,1,0) × (1,0,0) = −z,
    // flipped by normal_sign; the tool x along ∓tangent by x_sense
    let mut warm = Warm::default();
    for (normal_sign, x_sense) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        g.normal_sign = normal_sign;
        g.x_sense = x_sense;
        let p = g.at(2.0, &mut warm).unwrap();
        assert_eq!(p.surface.u, 8.0);
        assert_eq!(p.surface.normal, Vector3::new(0.0, 0.0, -normal_sign));
        let want = Vector3::new(0.0, 8.0, -5.0 * normal_sign);
        assert!((p.position - want).norm() < 1e-14);
        let x = p.rotation * Vector3::x();
        assert!((x - Vector3::new(0.0, x_sense, 0.0)).norm() < 1e-15);
    }
}

#[test]
fn the_x_sense_follows_the_travel_or_the_reference() {
    assert_eq!(x_sense(XAxis::Travel, -1.0, 0.5), -1.0);
    assert_eq!(x_sense(XAxis::Travel, 1.0, -0.5), 1.0);
    assert_eq!(x_sense(XAxis::Line, -1.0, 0.5), 1.0);
    assert_eq!(x_sense(XAxis::Line, 1.0, 0.0), 1.0);
    assert_eq!(x_sense(XAxis::Line, 1.0, -1e-300), -1.0);
}

/// A table of one panel [0, 1] whose σ is 0 at one end: the interpolant is τ³ (σ = 0, 3) or
/// 1 − (1 − τ)³ (σ = 3, 0), whose inverses are cube roots. Newton's step from τ = s is thrown
/// far outside the panel where the slope vanishes, so the bracket and its bisection find the
/// root: to the stopping residual 1e-14·(1 + s) in s, and through the cube root's slope in v.
#[test]
fn invert_brackets_the_root_where_newton_is_thrown_out() {
    let table = |sigma: [f64; 2]| ProbeTable {
        v: vec![0.0, 1.0],
        s: vec![0.0, 1.0],
        sigma: sigma.to_vec(),
        max_turn_rad_mm: 0.0,
        max_turn_at_mm: 0.0,
        total_turn_rad: 0.0,
        mean_normal: Vector3::z(),
        surface_length_mm: 1.0,
    };
    let cube = table([0.0, 3.0]);
    let mirrored = table([3.0, 0.0]);
    for s in [1e-12, 1e-6, 0.001, 0.05, 0.3, 0.5, 0.9, 0.999, 1.0 - 1e-9] {
        let residual = 1e-14 * (1.0 + s);
        let v = cube.invert(s, &mut 0);
        assert!((v * v * v - s).abs() <= 2.0 * residual, "τ³ = {s}: {v}");
        assert!((cube.arc_at(v, &mut 0).0 - s).abs() <= 2.0 * residual);
        let v = mirrored.invert(s, &mut 0);
        let w = 1.0 - v;
        assert!(
            ((1.0 - w * w * w) - s).abs() <= 2.0 * residual,
            "1 − (1 − τ)³ = {s}: {v}"
        );
        assert!((mirrored.arc_at(v, &mut 0).0 - s).abs() <= 2.0 * residual);
        assert!((0.0..=1.0).contains(&v));
    }
}
