//! The dry run's figures and caps over the parabolic cylinder of `line/tests.rs`, whose
//! probe path turns 1/ρ(x) rad per mm, ρ(x) = R(1 + (x/R)²)^{3/2} + H (the parabola's
//! radius of curvature and the standoff): its caps are ω_max·ρ(x) in closed form.

use super::*;
use crate::profile::Cut;
use crate::scan::line::plan_tests::{chord_error, limits};
use crate::scan::line::tests::{over, parabolas, plane, probe_arc, H, R, X0, X1};

/// The radius of the probe path over the point x of the parabola.
fn radius(x: f64) -> f64 {
    let t = x / R;
    R * (1.0 + t * t).powf(1.5) + H
}

/// The first k with S_k ≥ s, by a linear search.
fn first_tick_reaching(profile: &Profile, s: f64) -> u64 {
    (1..=profile.n())
        .find(|&k| profile.distance_mm(k) >= s)
        .unwrap_or(profile.n())
}

#[test]
fn the_speed_at_an_arc_length_is_that_of_the_first_tick_reaching_it() {
    for length in [45.0, 0.7] {
        let profile = Profile::new(length, &limits()).unwrap();
        let n = profile.n();
        let mut at = vec![-1.0, 0.0, length, length + 1.0];
        for k in [1, 2, n / 3, n / 2, n - 1, n] {
            let s = profile.distance_mm(k);
            at.extend([s, s - 1e-9, s + 1e-9]);
        }
        for s in at {
            let k = first_tick_reaching(&profile, s);
            assert_eq!(
                speed_at_mm(&profile, s),
                profile.speed_mm_s(k),
                "{length}: {s}"
            );
        }
    }
}

#[test]
fn the_dry_run_measures_the_vertex_and_caps_by_the_turning() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let length = table.length_mm();
    let full = Profile::new(length, &limits()).unwrap();
    let v = full.velocity_mm_s;
    let tick = v * full.period_s;
    let rho = radius(0.0);
    let s_vertex = probe_arc(X0, 0.0);
    let run = |w_max: f64, bins: Option<&mut CapBins>, from_geometry: bool, min_cut: f64| {
        dry_run(
            &line,
            &table,
            &full,
            w_max,
            bins,
            from_geometry,
            min_cut,
            None,
        )
        .unwrap()
    };
    // the worst tick straddles the vertex (see line/tests.rs for the tolerances)
    let m = run(f64::INFINITY, None, false, 0.0);
    assert!(m.axes_within);
    assert!((m.max_w - v / rho).abs() < 1e-3 * v / rho);
    assert!(m.at_mm >= s_vertex && m.at_mm <= s_vertex + tick);
    assert!((m.v_at_mm_s - v).abs() < 1e-9 * v, "{}", m.v_at_mm_s);
    let err = chord_error(tick, rho);
    assert!((m.max_step_error_mm - err).abs() < 1e-3 * err);

    // a bin's cap is the lowest of the ticks meeting it, each ω_max over the tick's mean
    // rate: between ω_max·ρ at its extremes over the bin widened by a tick on each side
    // (ρ is least at the vertex, monotone on either side); less the margin 1e-6
    let x_at = |s: f64| X0 + table.invert(s, &mut 0);
    let bracket = |from: f64, to: f64| {
        let (a, b) = (x_at(from - tick), x_at(to + tick));
        let lo = if a <= 0.0 && b >= 0.0 {
            radius(0.0)
        } else {
            radius(a).min(radius(b))
        };
        (lo * (1.0 - 2e-6), radius(a).max(radius(b)) * (1.0 + 1e-9))
    };
    // the plateau, where every tick runs at v
    let plateau = |cut: &Cut| cut.from_mm > 6.0 && cut.to_mm < length - 6.0;
    let n_bins = full.n();
    // from the geometry, every tick caps its interval; not below min_cut of its speed
    // (at ω_max = 1 every plateau tick is above ω_max, whose own cap is the same;
    // at ω_max = 2 the ticks beyond x = 16.9 mm, where ρ > 50 mm, are not)
    for (w_max, min_cut) in [(1.0, 0.0), (2.0, 0.0), (0.002, 1.0 / 16.0)] {
        let mut bins = CapBins::new(length, n_bins);
        let m = run(w_max, Some(&mut bins), true, min_cut);
        assert!(m.max_w > w_max);
        let cuts = bins.cuts();
        assert_eq!(cuts.len() as u64, n_bins);
        for cut in cuts.iter().filter(|c| plateau(c)) {
            assert_eq!(cut.binding, Binding::AngularSpeed);
            let (lo, hi) = bracket(cut.from_mm, cut.to_mm);
            let floor = v * min_cut * (1.0 + 1e-12);
            let (lo, hi) = (
                (w_max * lo).max(floor * (1.0 - 2e-12)),
                (w_max * hi).max(floor),
            );
            let cap = cut.cap_mm_s;
            assert!(cap >= lo && cap <= hi, "{w_max}: {cut:?} not in {lo}..{hi}");
        }
    }
    // from the ticks only: a tick above ω_max caps at v·ω_max/ω = ω_max·ρ, not below
    // min_cut of v; elsewhere nothing (ρ > v = 100 mm beyond x = 27 mm)
    for min_cut in [0.0, 0.5] {
        let mut bins = CapBins::new(length, n_bins);
        run(1.0, Some(&mut bins), false, min_cut);
        let cuts = bins.cuts();
        assert!(cuts.len() > 50, "{}", cuts.len());
        for cut in &cuts {
            // some tick meeting the bin had its mean ρ below its speed ≤ v
            assert!(bracket(cut.from_mm, cut.to_mm).0 < v, "{cut:?}");
        }
        for cut in cuts.iter().filter(|c| plateau(c)) {
            let (lo, hi) = bracket(cut.from_mm, cut.to_mm);
            let floor = v * min_cut;
            let (lo, hi) = (lo.max(floor * (1.0 - 1e-12)), hi.max(floor * (1.0 + 1e-12)));
            let cap = cut.cap_mm_s;
            assert!(
                cap >= lo && cap <= hi,
                "{min_cut}: {cut:?} not in {lo}..{hi}"
            );
        }
    }
}

#[test]
fn the_robot_cuts_slow_a_line_within_the_angular_limit() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let limits = limits();
    let full = Profile::new(table.length_mm(), &limits).unwrap();
    let cut = Cut {
        from_mm: 25.0,
        to_mm: 35.0,
        cap_mm_s: 20.0,
        binding: Binding::JointSpeed(3),
    };
    let plan =
        plan_line_local(&line, &table, &limits, 10.0, &[cut], 1.0 / 16.0, 0.75, None).unwrap();
    assert!(matches!(
        plan.profile.shape,
        crate::profile::Shape::Local(_)
    ));
    // the slowest stretch is the cut's, over the full speed, times the local profile's
    // time scale σ = t_c/(N·T) ∈ [(N − 1)/N, 1]
    let n = plan.profile.n() as f64;
    let slowest = plan.speed_scale * full.velocity_mm_s;
    assert!(
        slowest <= 20.0 && slowest >= 20.0 * (n - 1.0) / n,
        "{slowest}"
    );
    for k in 1..=plan.profile.n() {
        // the ticks within the cut
        let s = plan.profile.distance_mm(k - 1);
        if s >= 25.0 && plan.profile.distance_mm(k) <= 35.0 {
            assert!(
                plan.profile.speed_mm_s(k) <= 20.0 * (1.0 + 1e-9),
                "{k} at {s}"
            );
        }
    }
    assert!(plan.angular_rad_s <= 10.0);
    // without cuts, the full-speed profile
    let plan = plan_line_local(&line, &table, &limits, 10.0, &[], 1.0 / 16.0, 0.75, None).unwrap();
    assert_eq!(plan.profile, full);
}

/// A probe crawling at 1 mm/s: ticks of 4 µm, over which the probe path's radius about the
/// vertex is R + H to 3e-7 relative (ρ − (R + H) ≈ 1.5·x²/R, |x| ≤ 0.01 mm for the ticks
/// meeting the vertex's bin), so that the cap there tells the 1e-6 margin apart.
fn crawl() -> Limits {
    Limits::trapezoid(0.004, 1.0, 500.0)
}

#[test]
fn at_the_vertex_a_cap_is_the_limit_times_the_radius_less_the_margin() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, -1.0, 1.0);
    let table = ProbeTable::build(&line).unwrap();
    let length = table.length_mm();
    let full = Profile::new(length, &crawl()).unwrap();
    let v = full.velocity_mm_s;
    assert!(v <= 1.0 && v > 0.99, "{v}");
    let s_vertex = probe_arc(-1.0, 0.0);
    // ω at the vertex, rad/s
    let w_vertex = v / (R + H);
    for (w_max, from_geometry, min_cut) in [
        // above the limit: both caps, each ω_max·Δs/angle (the geometry's written so, the
        // tick's as v·ω_max/ω)
        (0.5 * w_vertex, true, 0.0),
        (0.5 * w_vertex, false, 0.0),
        // below it: the geometry's alone, above the tick's speed by 1 %, above the floor of
        // 1/16 of it
        (1.01 * w_vertex, true, 1.0 / 16.0),
    ] {
        let mut bins = CapBins::new(length, full.n());
        let m = dry_run(
            &line,
            &table,
            &full,
            w_max,
            Some(&mut bins),
            from_geometry,
            min_cut,
            None,
        )
        .unwrap();
        assert!((m.max_w - w_vertex).abs() < 1e-6 * w_vertex);
        let cut = bins
            .cuts()
            .into_iter()
            .find(|c| c.from_mm <= s_vertex && c.to_mm >= s_vertex)
            .unwrap();
        assert_eq!(cut.binding, Binding::AngularSpeed);
        // the margin written out: CAP_MARGIN itself would move with a mutant of it
        let margin = 1.0 - 1e-6;
        let ratio = cut.cap_mm_s / (w_max * (R + H));
        assert!(
            ratio >= margin * (1.0 - 1e-9) && ratio <= margin * (1.0 + 3e-7),
            "{w_max} {from_geometry}: {} = {ratio} of ω_max·(R + H)",
            cut.cap_mm_s
        );
    }
}

#[test]
fn a_line_that_does_not_turn_reports_its_start_and_caps_nothing() {
    // a plane: the tool's orientation is the same on every tick, every angle exactly 0
    let c = plane(50.0);
    let curves = [&c[0], &c[1]];
    let mut line = over(&curves, 0.0, 50.0);
    line.normal_sign = -1.0;
    let table = ProbeTable::build(&line).unwrap();
    let full = Profile::new(table.length_mm(), &limits()).unwrap();
    let mut bins = CapBins::new(table.length_mm(), full.n());
    let m = dry_run(&line, &table, &full, 1.0, Some(&mut bins), true, 0.0, None).unwrap();
    assert_eq!((m.max_w, m.at_mm, m.v_at_mm_s), (0.0, 0.0, 0.0));
    assert!(m.axes_within && m.max_step_error_mm < 1e-9);
    assert!(bins.cuts().is_empty());
}

#[test]
fn a_linked_axis_over_its_speed_caps_the_ticks_by_its_ratio() {
    // θ(s) = c·s about x over the parabola's line: on every tick of speed v the rotary turns
    // at c·v rad/s; over its limit ω_r it caps the tick at v·(M / (c·v/ω_r)) = M·ω_r/c
    // (M = 1 − 1e-6, the margin), not below `min_cut` of v. ω_max = ∞ leaves the angular caps out
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let length = table.length_mm();
    let full = Profile::new(length, &limits()).unwrap();
    let v = full.velocity_mm_s;
    let rate = 0.01; // rad/mm: 1 rad/s at 100 mm/s
    let axes = LinkedAxes::turning_for_tests(length, rate, (0.5, None));
    for (min_cut, want) in [(0.0, (1.0 - 1e-6) * 0.5 / rate), (0.75, 0.75 * v)] {
        let mut bins = CapBins::new(length, full.n());
        let m = dry_run(
            &line,
            &table,
            &full,
            f64::INFINITY,
            Some(&mut bins),
            true,
            min_cut,
            Some(&axes),
        )
        .unwrap();
        assert!(!m.axes_within);
        let cuts = bins.cuts();
        // every tick faster than ω_r/c = 50 mm/s is capped: the plateau and most of the ramps
        let capped: f64 = cuts.iter().map(|c| c.to_mm - c.from_mm).sum();
        assert!(capped > 0.8 * length, "{capped} of {length}");
        for cut in cuts
            .iter()
            .filter(|c| c.from_mm > 6.0 && c.to_mm < length - 6.0)
        {
            assert_eq!(cut.binding, Binding::Rotary);
            assert!(
                (cut.cap_mm_s - want).abs() <= 1e-9 * want,
                "{min_cut}: {cut:?} vs {want}"
            );
        }
    }
    // within its limit, nothing
    let axes = LinkedAxes::turning_for_tests(length, rate, (1.01 * rate * v, None));
    let mut bins = CapBins::new(length, full.n());
    let m = dry_run(
        &line,
        &table,
        &full,
        f64::INFINITY,
        Some(&mut bins),
        true,
        0.0,
        Some(&axes),
    )
    .unwrap();
    assert!(m.axes_within && bins.cuts().is_empty());
}
