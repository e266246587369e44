//! lieplan as a library: plan a straight pass from TOML text, iterate its ticks, print the
//! first and the last. Run with `cargo run --release --example library`.

use lieplan::{Plan, PlanConfig};

const CONFIG: &str = r#"
[motion]
period_s = 0.001                # controller period T, s
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 500.0

[path]
line = { from_mm = [0.0, 0.0, 0.0], to_mm = [120.0, 0.0, 0.0] }

[orientation]
method = "lie-algebra"          # Algorithm 1
start = { euler_xyz_deg = [150.0, 0.0, 0.0] }
end = { euler_xyz_deg = [160.0, 30.0, 10.0] }
compare = ["geodesic"]
"#;

fn main() -> Result<(), lieplan::Error> {
    let plan = Plan::new(&PlanConfig::from_toml_str(CONFIG, ".")?)?;
    let s = plan.summary();
    println!(
        "{} ticks (N = {}), {:.3} s, {:.1} mm at up to {:.1} mm/s",
        plan.len(),
        s.n,
        s.duration_s,
        s.length_mm,
        s.velocity_mm_s
    );
    let mut ticks = plan.ticks();
    let first = ticks.next();
    let last = ticks.last();
    for t in [first, last].into_iter().flatten() {
        println!(
            "k = {:>5}  t = {:.3} s  x = {:?} mm  q = {:?}",
            t.k, t.t_s, t.position_mm, t.quaternion_wxyz
        );
    }
    let geodesic = &s.comparison["geodesic"];
    println!(
        "largest distance to the geodesic: {:.2e} rad at k = {}",
        geodesic.max_distance_rad, geodesic.at
    );
    Ok(())
}
