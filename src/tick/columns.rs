//! The columns of every table a run writes, described once: name, type, unit and meaning, in
//! file order. The CSV headers (`io/csv.rs`), the Parquet schema and column types
//! (`io/parquet.rs`), the Python binding's arrays and the README's column lists
//! (checked by `tests/columns.rs`) all come from these tables.
//!
//! The tables describe; they do not fill. A tick fills its row through the row arrays next to
//! it ([`super::Tick::trajectory_floats`], [`super::Tick::joint_floats`],
//! [`super::ScanTick::scan_floats`], [`super::Trigger::trigger_floats`]): the [`ColumnType::F64`]
//! columns of a table, in order, are exactly the floats of its row array (their lengths are the
//! tables' counts, so a column added here without its value does not compile, and the tests
//! below check each value's place by name). The sinks then write whole arrays, with no
//! per-cell lookup in the hot loop.
//!
//! Units: mm, s, rad; deg where the name says so; `""` for a count or a dimensionless value.

/// How a column's values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColumnType {
    /// A count or index ≥ 0 (`k`, `i`, `line`); int64 in Parquet.
    U64,
    /// A signed integer (`section`); int64 in Parquet.
    I64,
    /// A float; ryu's shortest round-trip text in CSV, float64 in Parquet.
    F64,
    /// A name from a small set (`phase`: [`super::Phase::name`]); a dictionary-encoded UTF-8
    /// string in Parquet.
    Str,
}

/// One column of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The name in the CSV header, the Parquet schema and the Python dict.
    pub name: &'static str,
    /// How its values are stored.
    pub ty: ColumnType,
    /// Its unit: `"mm"`, `"s"`, `"mm/s"`, `"rad"`, `"rad/s"`, `"rad/s²"`, `"deg"`, `"deg/s"`, or
    /// `""` (a count, an index, a name or a dimensionless value).
    pub unit: &'static str,
    /// What it holds (shared by the columns of one group, e.g. `r11..r33`).
    pub doc: &'static str,
}

/// The columns of one table, in file order, and their names as CSV header text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table {
    /// The columns, in file order.
    pub columns: &'static [Column],
    /// The names joined by commas: the header line without its newline.
    pub header: &'static str,
    /// The same with its newline.
    pub header_line: &'static str,
    /// A comma, then the names: the columns as appended to another table's header (the
    /// joints of `scan.csv`).
    pub appended: &'static str,
}

impl Table {
    /// How many columns are of type `ty`: the length of the row array that fills them.
    pub const fn count(&self, ty: ColumnType) -> usize {
        let mut n = 0;
        let mut i = 0;
        while i < self.columns.len() {
            if self.columns[i].ty as u8 == ty as u8 {
                n += 1;
            }
            i += 1;
        }
        n
    }

    /// The column names, in order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + Clone {
        self.columns.iter().map(|c| c.name)
    }

    /// The bytes of a row of the table as CSV, about, commas and newline included: 18 a
    /// float column (ryu's shortest round-trip text of a full-precision value is mostly 17-20
    /// characters; examples/blade-section's `trajectory.csv` averages 18.1 bytes a column, its
    /// `joints.csv` 19.3), 8 an integer or a name. For a refusal by size before anything is
    /// written.
    pub fn csv_row_bytes(&self) -> f64 {
        self.columns
            .iter()
            .map(|c| match c.ty {
                ColumnType::F64 => 18.0,
                _ => 8.0,
            })
            .sum()
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&'static Column> {
        self.columns.iter().find(|c| c.name == name)
    }
}

/// Declares a [`Table`] from groups of columns sharing a type, a unit and a meaning:
/// `[names] TYPE "unit" "doc";`. The header strings are `concat!`s of the same names (a
/// `const` `&str` cannot be joined from the slice on the crate's minimum Rust, 1.85).
macro_rules! table {
    (
        $(#[$meta:meta])*
        $id:ident =
        [$first:literal $(, $more:literal)* $(,)?] $ty:ident $unit:literal $doc:literal
        $(; [$($name:literal),+ $(,)?] $ty2:ident $unit2:literal $doc2:literal)* $(;)?
    ) => {
        $(#[$meta])*
        pub const $id: Table = Table {
            columns: &[
                Column { name: $first, ty: ColumnType::$ty, unit: $unit, doc: $doc },
                $(Column { name: $more, ty: ColumnType::$ty, unit: $unit, doc: $doc },)*
                $($(Column { name: $name, ty: ColumnType::$ty2, unit: $unit2, doc: $doc2 },)+)*
            ],
            header: concat!($first $(, ",", $more)* $($(, ",", $name)+)*),
            header_line: concat!($first $(, ",", $more)* $($(, ",", $name)+)*, "\n"),
            appended: concat!(",", $first $(, ",", $more)* $($(, ",", $name)+)*),
        };
    };
}

table! {
    /// `trajectory.csv` and `trajectory-<method>.csv`: one row per tick of a plan (every
    /// method's, the rivals' too).
    TRAJECTORY =
    ["k"] U64 "" "tick, 0..N";
    ["t"] F64 "s" "time kT";
    ["s"] F64 "mm" "arc length travelled so far, S_k = s_1 + … + s_k (eq. 19 summed)";
    ["v"] F64 "mm/s" "speed during tick k, s_k/T (0 at k = 0)";
    ["l"] F64 "" "l_k = S_k / L (eq. 21); exactly 0 and 1 at the ends";
    ["x", "y", "z"] F64 "mm" "tool point X_k in the platform frame, on the curve at arc length S_k";
    ["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"] F64 ""
        "the pose A_k, row by row";
    ["qw", "qx", "qy", "qz"] F64 "" "A_k as a unit quaternion with qw ≥ 0";
    ["rx", "ry", "rz"] F64 "rad" "the principal rotation vector log(A_k), |r| ≤ π (eq. 12)";
    ["wx", "wy", "wz"] F64 "rad/s"
        "physical angular velocity vee(log(A_k A_{k-1}ᵀ))/T in the platform frame (0 at k = 0)";
}

table! {
    /// `joints.csv`: one row per tick of the plan's own method, when a robot follows it.
    JOINTS =
    ["k"] U64 "" "tick, 0..N";
    ["t"] F64 "s" "time kT";
    ["q1", "q2", "q3", "q4", "q5", "q6"] F64 "rad" "joint angles (multi-turn)";
    ["qd1", "qd2", "qd3", "qd4", "qd5", "qd6"] F64 "rad/s"
        "joint speeds, backward differences (q_k − q_{k−1})/T (0 at k = 0)";
    ["qdd1", "qdd2", "qdd3", "qdd4", "qdd5", "qdd6"] F64 "rad/s²"
        "joint accelerations, backward differences of the speeds (0 at k = 0)";
}

table! {
    /// `scan.csv`: one row per tick of a whole-blade scan, the pose in the part frame; with a
    /// robot [`SCAN_JOINTS`] follow.
    SCAN =
    ["k"] U64 "" "global tick, 0..N, +1 per row";
    ["t"] F64 "s" "kT";
    ["section"] I64 ""
        "the measured section of the line being scanned (for retract the line just left; for \
         transit and approach the line about to be scanned)";
    ["phase"] Str "" "scan, retract, transit or approach";
    ["x", "y", "z"] F64 "mm" "tool point (the probe), part frame";
    ["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"] F64 ""
        "tool orientation in the part frame, row by row";
    ["qw", "qx", "qy", "qz"] F64 "" "the same as a unit quaternion, qw ≥ 0";
    ["track_mm"] F64 "mm" "track position (0 without a track)";
    ["track_mm_s"] F64 "mm/s" "track speed, backward difference (0 at k = 0)";
    ["rotary_deg"] F64 "deg" "rotary angle (0 without a rotary)";
    ["rotary_deg_s"] F64 "deg/s" "rotary speed, backward difference (0 at k = 0)";
}

table! {
    /// The columns `scan.csv` appends to [`SCAN`] when a robot follows the scan.
    SCAN_JOINTS =
    ["q1", "q2", "q3", "q4", "q5", "q6"] F64 "rad"
        "joint angles (multi-turn, continued from tick to tick)";
}

table! {
    /// `triggers.csv`: one row per pulse of a C-scan, the point and pose in the part frame.
    TRIGGERS =
    ["line", "i"] U64 "" "the scan line (0-based in scan order) and the pulse on it (0-based)";
    ["u_mm"] F64 "mm" "i·pitch: the surface arc length of the beam's path from the line's start";
    ["v_mm"] F64 "mm" "the line's place across the part";
    ["t"] F64 "s" "the time the beam's surface point reaches u_mm (between ticks)";
    ["k"] U64 "" "the tick at or before t (a row of scan.csv)";
    ["x", "y", "z"] F64 "mm" "where the beam meets the part";
    ["nx", "ny", "nz"] F64 "" "the outward unit normal there";
    ["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"] F64 ""
        "the tool orientation at t, row by row";
    ["track_mm"] F64 "mm" "track position at t (0 without a track)";
    ["rotary_deg"] F64 "deg" "rotary angle at t (0 without a rotary)";
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::tick::{Phase, ScanTick, Tick, Trigger};

    /// A tick whose every value is distinct: 1, 2, 3, … in field order.
    pub(crate) fn distinct_tick() -> Tick {
        let mut next = 0.0;
        let mut f = || {
            next += 1.0;
            next
        };
        Tick {
            k: 1000,
            t_s: f(),
            s_mm: f(),
            v_mm_s: f(),
            l: f(),
            position_mm: [f(), f(), f()],
            rotation: [[f(), f(), f()], [f(), f(), f()], [f(), f(), f()]],
            angular_velocity_rad_s: [f(), f(), f()],
            quaternion_wxyz: [f(), f(), f(), f()],
            rotation_vector_rad: [f(), f(), f()],
            joints_rad: Some([f(), f(), f(), f(), f(), f()]),
            joint_velocities_rad_s: Some([f(), f(), f(), f(), f(), f()]),
            joint_accelerations_rad_s2: Some([f(), f(), f(), f(), f(), f()]),
        }
    }

    pub(crate) fn distinct_scan_tick() -> ScanTick {
        let mut next = 100.0;
        let mut f = || {
            next += 1.0;
            next
        };
        ScanTick {
            k: 2000,
            t_s: f(),
            section: -7,
            phase: Phase::Transit,
            position_mm: [f(), f(), f()],
            rotation: [[f(), f(), f()], [f(), f(), f()], [f(), f(), f()]],
            quaternion_wxyz: [f(), f(), f(), f()],
            track_mm: f(),
            track_mm_s: f(),
            rotary_deg: f(),
            rotary_deg_s: f(),
            joints_rad: Some([f(), f(), f(), f(), f(), f()]),
        }
    }

    pub(crate) fn distinct_trigger() -> Trigger {
        let mut next = 200.0;
        let mut f = || {
            next += 1.0;
            next
        };
        Trigger {
            line: 3,
            i: 4,
            u_mm: f(),
            v_mm: f(),
            t_s: f(),
            k: 3000,
            surface_mm: [f(), f(), f()],
            normal: [f(), f(), f()],
            rotation: [[f(), f(), f()], [f(), f(), f()], [f(), f(), f()]],
            track_mm: f(),
            rotary_deg: f(),
        }
    }

    /// The value of a matrix column `rIJ` (row I, column J, 1-based).
    fn matrix(name: &str, r: &[[f64; 3]; 3]) -> Option<f64> {
        let b = name.strip_prefix('r')?.as_bytes();
        match b {
            [i @ b'1'..=b'3', j @ b'1'..=b'3'] => {
                Some(r[usize::from(i - b'1')][usize::from(j - b'1')])
            }
            _ => None,
        }
    }

    fn xyz(name: &str, prefix: &str, v: &[f64; 3]) -> Option<f64> {
        match name.strip_prefix(prefix)? {
            "x" => Some(v[0]),
            "y" => Some(v[1]),
            "z" => Some(v[2]),
            _ => None,
        }
    }

    fn quaternion(name: &str, q: &[f64; 4]) -> Option<f64> {
        ["qw", "qx", "qy", "qz"]
            .iter()
            .position(|n| *n == name)
            .map(|i| q[i])
    }

    /// `name` followed by a joint number 1..=6 in `v`.
    fn joint(name: &str, prefix: &str, v: &Option<[f64; 6]>) -> Option<f64> {
        let i: usize = name.strip_prefix(prefix)?.parse().ok()?;
        (1..=6).contains(&i).then(|| v.map(|v| v[i - 1]))?
    }

    /// The value a trajectory or joints column holds, named field by field, independently of
    /// the row arrays.
    pub(crate) fn tick_value(t: &Tick, name: &str) -> f64 {
        let v = match name {
            "k" => Some(t.k as f64),
            "t" => Some(t.t_s),
            "s" => Some(t.s_mm),
            "v" => Some(t.v_mm_s),
            "l" => Some(t.l),
            _ => None,
        };
        v.or_else(|| xyz(name, "", &t.position_mm))
            .or_else(|| matrix(name, &t.rotation))
            .or_else(|| quaternion(name, &t.quaternion_wxyz))
            .or_else(|| xyz(name, "r", &t.rotation_vector_rad))
            .or_else(|| xyz(name, "w", &t.angular_velocity_rad_s))
            .or_else(|| joint(name, "qdd", &t.joint_accelerations_rad_s2))
            .or_else(|| joint(name, "qd", &t.joint_velocities_rad_s))
            .or_else(|| joint(name, "q", &t.joints_rad))
            .unwrap_or_else(|| panic!("no field for the column {name}"))
    }

    /// The text a `scan.csv` column holds for `t`, from its fields.
    pub(crate) fn scan_value(t: &ScanTick, name: &str) -> String {
        let v = match name {
            "k" => return t.k.to_string(),
            "section" => return t.section.to_string(),
            "phase" => return t.phase.name().to_string(),
            "t" => Some(t.t_s),
            "track_mm" => Some(t.track_mm),
            "track_mm_s" => Some(t.track_mm_s),
            "rotary_deg" => Some(t.rotary_deg),
            "rotary_deg_s" => Some(t.rotary_deg_s),
            _ => None,
        };
        v.or_else(|| xyz(name, "", &t.position_mm))
            .or_else(|| matrix(name, &t.rotation))
            .or_else(|| quaternion(name, &t.quaternion_wxyz))
            .or_else(|| joint(name, "q", &t.joints_rad))
            .unwrap_or_else(|| panic!("no field for the column {name}"))
            .to_string()
    }

    /// The text a `triggers.csv` column holds for `t`, from its fields.
    pub(crate) fn trigger_value(t: &Trigger, name: &str) -> String {
        let v = match name {
            "line" => return t.line.to_string(),
            "i" => return t.i.to_string(),
            "k" => return t.k.to_string(),
            "u_mm" => Some(t.u_mm),
            "v_mm" => Some(t.v_mm),
            "t" => Some(t.t_s),
            "track_mm" => Some(t.track_mm),
            "rotary_deg" => Some(t.rotary_deg),
            _ => None,
        };
        v.or_else(|| xyz(name, "", &t.surface_mm))
            .or_else(|| xyz(name, "n", &t.normal))
            .or_else(|| matrix(name, &t.rotation))
            .unwrap_or_else(|| panic!("no field for the column {name}"))
            .to_string()
    }

    fn float_names(table: &Table) -> Vec<&'static str> {
        table
            .columns
            .iter()
            .filter(|c| c.ty == ColumnType::F64)
            .map(|c| c.name)
            .collect()
    }

    #[test]
    fn the_trajectory_floats_are_the_tables_float_columns_in_order() {
        let t = distinct_tick();
        let want: Vec<f64> = float_names(&TRAJECTORY)
            .iter()
            .map(|n| tick_value(&t, n))
            .collect();
        assert_eq!(t.trajectory_floats().to_vec(), want);
    }

    #[test]
    fn the_joint_floats_are_the_tables_float_columns_in_order() {
        let t = distinct_tick();
        let want: Vec<f64> = float_names(&JOINTS)
            .iter()
            .map(|n| tick_value(&t, n))
            .collect();
        assert_eq!(t.joint_floats().map(|f| f.to_vec()), Some(want));
        let no_robot = Tick {
            joints_rad: None,
            ..t
        };
        assert_eq!(no_robot.joint_floats(), None);
    }

    #[test]
    fn the_scan_floats_are_the_tables_float_columns_in_order() {
        let t = distinct_scan_tick();
        let want: Vec<String> = float_names(&SCAN)
            .iter()
            .map(|n| scan_value(&t, n))
            .collect();
        let got: Vec<String> = t.scan_floats().iter().map(|v| v.to_string()).collect();
        assert_eq!(got, want);
        let joints: Vec<String> = float_names(&SCAN_JOINTS)
            .iter()
            .map(|n| scan_value(&t, n))
            .collect();
        let q: Vec<String> = t
            .joints_rad
            .iter()
            .flatten()
            .map(|v| v.to_string())
            .collect();
        assert_eq!(q, joints);
    }

    #[test]
    fn the_trigger_floats_are_the_tables_float_columns_in_order() {
        let t = distinct_trigger();
        let want: Vec<String> = float_names(&TRIGGERS)
            .iter()
            .map(|n| trigger_value(&t, n))
            .collect();
        let got: Vec<String> = t.trigger_floats().iter().map(|v| v.to_string()).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn every_table_has_unique_names_and_its_headers_join_them() {
        for table in [TRAJECTORY, JOINTS, SCAN, SCAN_JOINTS, TRIGGERS] {
            let names: Vec<&str> = table.names().collect();
            let mut unique = names.clone();
            unique.sort_unstable();
            unique.dedup();
            assert_eq!(unique.len(), names.len(), "{}", table.header);
            assert_eq!(table.header, names.join(","));
            assert_eq!(table.header_line, format!("{}\n", table.header));
            assert_eq!(table.appended, format!(",{}", table.header));
            for c in table.columns {
                assert!(!c.doc.is_empty(), "{}", c.name);
            }
        }
        assert_eq!(TRAJECTORY.column("v").map(|c| c.unit), Some("mm/s"));
        assert_eq!(SCAN.column("phase").map(|c| c.ty), Some(ColumnType::Str));
    }
}
