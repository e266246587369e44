//! The panel's inverse against closed forms (a linear panel, the cube roots of a panel whose
//! σ is 0 at one end) and on the 160 panels of the parabolic cylinder's table, counting the
//! rounds: the answer alone cannot tell a safeguard that works from one that sends every
//! root to the bisection, or a start or slope that costs rounds, since all end at the same
//! root; the rounds are the cost of every tick of every line.

use super::*;
use crate::scan::line::tests::{over, parabolas, X0, X1};
use crate::scan::line::ProbeTable;

#[test]
fn the_stopping_residual_is_1e_14_of_the_arc_length_plus_1e_14_mm() {
    for (s, want) in [(0.0, 1e-14), (1.0, 2e-14), (0.5, 1.5e-14), (999.0, 1e-11)] {
        let got = stopping_residual_mm(s);
        assert!((got - want).abs() <= 1e-15 * want, "{s}: {got:e}");
    }
}

#[test]
fn a_linear_panel_is_inverted_by_its_start() {
    // m0 = m1 = ds: H(τ) = ds·τ up to round-off, so the start target/ds is the root
    let p = HermitePanel {
        ds_mm: 2.5,
        m0_mm: 2.5,
        m1_mm: 2.5,
    };
    for t in [0.0, 1e-9, 0.3, 1.25, 2.0, 2.5 - 1e-12, 2.5] {
        let r = p.root(t, stopping_residual_mm(t));
        assert_eq!(
            r,
            PanelRoot {
                tau: t / 2.5,
                rounds: 0
            },
            "{t}"
        );
    }
}

#[test]
fn newton_takes_at_most_two_rounds_on_the_parabolas_table() {
    // the table's panels are 0.25 mm: the linear start is within h²·|σ′| of the root, and
    // Newton's quadratic convergence takes it to 1e-14 in at most two steps (measured: 321
    // of the 16,160 targets below in 0 rounds, 2016 in 1, 13,823 in 2). A wrong slope, a
    // wrong start or a step refused by the bracket costs a round or more (each refusal a
    // bisection round before Newton resumes)
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let mut counts = [0usize; 3];
    for j in 0..table.panels() {
        let p = table.panel(j);
        for k in 0..=100 {
            let t = p.ds_mm * (f64::from(k) / 100.0);
            let tol = stopping_residual_mm(table.s[j] + t);
            let r = p.root(t, tol);
            assert!(r.rounds <= 2, "panel {j}, {k}%: {} rounds", r.rounds);
            counts[r.rounds as usize] += 1;
            assert!((0.0..=1.0).contains(&r.tau));
            assert!(p.residual_mm(r.tau, t).abs() <= tol, "panel {j}, {k}%");
            // the ends are the start's: τ = 0 and 1 exactly
            if k == 0 || k == 100 {
                assert_eq!(
                    r,
                    PanelRoot {
                        tau: f64::from(k / 100),
                        rounds: 0
                    }
                );
            }
        }
    }
    // each count is reached: 1 and 2 rounds are Newton's, not the bisection's
    assert_eq!(counts, [321, 2016, 13823]);
}

#[test]
fn where_the_slope_vanishes_the_bracket_finds_the_cube_root() {
    // σ = (0, 3): H = τ³; σ = (3, 0): H = 1 − (1 − τ)³. Newton's step from τ = s is thrown
    // out of the bracket near the end whose slope vanishes; the bisection takes over and
    // Newton finishes once inside the bracket's good side. The rounds are those measured,
    // fewer than the bisection's up to 51 alone
    let cube = HermitePanel {
        ds_mm: 1.0,
        m0_mm: 0.0,
        m1_mm: 3.0,
    };
    let mirrored = HermitePanel {
        ds_mm: 1.0,
        m0_mm: 3.0,
        m1_mm: 0.0,
    };
    let cases = [
        (1e-12, 24, 1),
        (1e-6, 15, 2),
        (0.001, 9, 3),
        (0.05, 6, 4),
        (0.3, 5, 5),
        (0.5, 5, 5),
        (0.9, 4, 6),
        (0.999, 3, 9),
        (1.0 - 1e-9, 1, 20),
    ];
    for (s, cube_rounds, mirrored_rounds) in cases {
        let tol = stopping_residual_mm(s);
        let r = cube.root(s, tol);
        let tau = r.tau;
        assert!((tau * tau * tau - s).abs() <= tol, "τ³ = {s}: {tau}");
        assert!(
            (tau - s.cbrt()).abs() <= 2.0 * tol / (3.0 * tau * tau),
            "{s}"
        );
        assert_eq!(r.rounds, cube_rounds, "τ³ = {s}");
        let r = mirrored.root(s, tol);
        let w = 1.0 - r.tau;
        assert!(((1.0 - w * w * w) - s).abs() <= tol, "1 − (1 − τ)³ = {s}");
        assert_eq!(r.rounds, mirrored_rounds, "1 − (1 − τ)³ = {s}");
    }
}

#[test]
fn without_a_tolerance_the_bracket_stops_within_4_epsilon() {
    // a tolerance that no residual meets (a zero one is met where H rounds to the target
    // exactly, as at s = 0.3 after 5 rounds): only the bracket, closing on the cube root from
    // both sides to 4ε (absolute: 8 ulps of a root in [0.5, 1), many more of a small one),
    // stops the iteration, in the rounds measured, far below the cap
    let p = HermitePanel {
        ds_mm: 1.0,
        m0_mm: 0.0,
        m1_mm: 3.0,
    };
    let cases = [
        (1e-12, 29),
        (1e-6, 17),
        (0.001, 13),
        (0.05, 8),
        (0.3, 15),
        (0.5, 7),
        (0.9, 6),
        (0.999, 13),
    ];
    for (s, rounds) in cases {
        let r = p.root(s, -1.0);
        assert!(
            (r.tau - s.cbrt()).abs() <= 4.0 * f64::EPSILON,
            "{s}: {}",
            r.tau
        );
        assert_eq!(r.rounds, rounds, "{s}");
    }
    assert_eq!(p.root(0.3, 0.0).rounds, 5);
}
