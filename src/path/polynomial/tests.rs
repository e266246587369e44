//! Tests of the polynomial fit: its arc-length round-off and pieces, the streamed QR and the
//! principal direction.

use super::*;

/// The round-off estimate that decides the "terms cancel" warning (`run::round_off_warning`):
/// far below the 1e-9 mm of placement on the demo's quadratic over its whole domain, far
/// above it on the fuzzer's quintic over the 1.9 mm of u its plan covers.
#[test]
fn arc_round_off_separates_a_sound_fit_from_a_wild_one() {
    let demo = PolynomialFit::fit(&crate::demo::laser_points(), 2, Some(Vector3::x())).unwrap();
    let (a, b) = demo.domain;
    let sound = demo.arc_round_off_mm(a, b);
    assert!(sound < 1e-12, "{sound:e}");
    let wild = PolynomialFit::fit(&WILD.map(Vector3::from), 5, None).unwrap();
    let e = wild.arc_round_off_mm(301.9689492980111, 303.8422438794132);
    assert!(e > 1e-7, "{e:e}");
}

const WILD: [[f64; 3]; 7] = [
    [300.9329, 90.5000, 50.0902],
    [297.8441, 124.5000, 50.6003],
    [301.3672, 37.5000, 53.9062],
    [297.8765, 124.0000, 50.5760],
    [301.5602, 83.5000, 50.2722],
    [299.2902, 108.0000, 50.0640],
    [499.9000, 101.0000, 50.0005],
];

/// Finding 8 (docs/hardening.md): a degree-5 fit through the fuzzer's 7 scattered points,
/// whose terms in dX/du are 10⁶ times its speed. With the quadrature's tolerance at 1e-13 of
/// the integral alone, round-off kept every panel from converging: the domain was cut into
/// the 200 000-panel cap (100 015 pieces, 25 of them never validated), and every tick
/// re-ran that. With the noise floor, few validated pieces tile the domain.
#[test]
fn a_fit_whose_terms_cancel_is_cut_into_few_validated_pieces() {
    let points = WILD.map(Vector3::from);
    let fit = PolynomialFit::fit(&points, 5, None).unwrap();
    let terms: f64 = fit.first.iter().map(|c| c.norm()).sum();
    assert!(terms > 1e6 * fit.speed(fit.domain.0), "the terms cancel");
    let pieces = &fit.pieces;
    // 67 measured; 100 015 before the fix
    assert!(pieces.start.len() < 1000, "{} pieces", pieces.start.len());
    assert!(pieces.panel.iter().all(|&p| p > 0.0), "all validated");
    assert_eq!(pieces.start[0], fit.domain.0);
    assert!(pieces.start.windows(2).all(|w| w[0] < w[1]));
    assert!(pieces.cumulative.windows(2).all(|w| w[0] < w[1]));
}

/// The streamed QR reproduces a direct least-squares solution (checked against nalgebra's
/// dense SVD solve) on a small over-determined system.
#[test]
fn streaming_qr_matches_dense_least_squares() {
    let rows = [
        [1.0, 0.5, 2.0],
        [1.0, -0.3, 1.0],
        [1.0, 0.9, -1.0],
        [1.0, 0.1, 0.5],
    ];
    let mut qr = StreamingQr::new(2, 3);
    for r in &rows {
        let mut row = [0.0; MAX_COLS];
        row[..3].copy_from_slice(r);
        qr.push(row);
    }
    let r = DMatrix::from_fn(2, 2, |i, j| if j >= i { qr.r[i][j] } else { 0.0 });
    let z = DMatrix::from_fn(2, 1, |i, _| qr.r[i][2]);
    let ours = r.solve_upper_triangular(&z).unwrap();
    let a = DMatrix::from_fn(4, 2, |i, j| rows[i][j]);
    let b = DMatrix::from_fn(4, 1, |i, _| rows[i][2]);
    let dense = a.svd(true, true).solve(&b, 0.0).unwrap();
    assert!((ours - dense).norm() < 1e-14);
}

#[test]
fn principal_direction_of_points_along_a_diagonal() {
    let pts: Vec<_> = (0..5)
        .map(|i| Vector3::new(1.0, 1.0, 0.0) * f64::from(-i))
        .collect();
    let c = pts.iter().sum::<Vector3<f64>>() / 5.0;
    let a = principal_direction(&pts, &c).unwrap();
    // From the first point (0,0,0) to the last (-4,-4,0): u increases along -(1,1,0).
    let expected = -Vector3::new(1.0, 1.0, 0.0).normalize();
    assert!((a - expected).norm() < 1e-15);
}
