//! Trajectory and joint CSV rows, formatted by hand with ryu: the rows are the hot loop of a
//! large plan (ryu formats a float about 3× faster than `{}`, measured in DEPENDENCIES.md) and
//! every number round-trips to the same f64.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use crate::tick::{columns, pose_floats, ScanTick, Tick, Trigger};

/// The header of `trajectory*.csv`, with its newline ([`columns::TRAJECTORY`]).
pub const TRAJECTORY_HEADER: &str = columns::TRAJECTORY.header_line;

/// The header of `joints.csv`, with its newline ([`columns::JOINTS`]).
pub const JOINTS_HEADER: &str = columns::JOINTS.header_line;

/// One row of a trajectory file. Units: t s, s mm, v mm/s, position mm, rotation vector rad,
/// angular velocity rad/s in the platform frame.
#[derive(Debug, Clone, Copy)]
pub struct TrajectoryRow<'a> {
    /// Tick index k.
    pub k: u64,
    /// Time kT, s.
    pub t_s: f64,
    /// Arc length travelled so far S_k, mm.
    pub s_mm: f64,
    /// Speed during tick k, mm/s.
    pub v_mm_s: f64,
    /// l_k = S_k/L, 0 to 1.
    pub l: f64,
    /// Tool point, mm.
    pub position_mm: &'a Vector3<f64>,
    /// Tool orientation.
    pub rotation: &'a Rotation3<f64>,
    /// Tool orientation as a unit quaternion.
    pub quaternion: &'a UnitQuaternion<f64>,
    /// Tool orientation as a rotation vector, rad.
    pub rotation_vector: &'a Vector3<f64>,
    /// Angular velocity, rad/s, platform frame.
    pub angular_velocity: &'a Vector3<f64>,
}

/// Appends floats and integers to a line buffer.
pub struct RowWriter {
    buf: Vec<u8>,
    ryu: ryu::Buffer,
}

impl Default for RowWriter {
    fn default() -> Self {
        RowWriter::new()
    }
}

impl RowWriter {
    /// An empty line buffer.
    pub fn new() -> RowWriter {
        RowWriter {
            buf: Vec::with_capacity(640),
            ryu: ryu::Buffer::new(),
        }
    }

    /// The bytes of the row built so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf
    }

    /// Empties the buffer.
    pub fn clear(&mut self) {
        self.buf.clear();
    }

    #[inline]
    fn float(&mut self, x: f64) {
        self.buf.push(b',');
        if x.is_finite() {
            self.buf
                .extend_from_slice(self.ryu.format_finite(x).as_bytes());
        } else {
            self.buf.extend_from_slice(self.ryu.format(x).as_bytes());
        }
    }

    #[inline]
    fn floats(&mut self, xs: &[f64]) {
        for &x in xs {
            self.float(x);
        }
    }

    #[inline]
    fn int(&mut self, k: u64) {
        use std::io::Write;
        let _ = write!(self.buf, "{k}");
    }

    /// Appends one trajectory row (27 columns, [`columns::TRAJECTORY`]) and a newline.
    pub fn trajectory(&mut self, row: &TrajectoryRow<'_>) {
        self.int(row.k);
        self.floats(&[row.t_s, row.s_mm, row.v_mm_s, row.l]);
        let m = row.rotation.matrix();
        let q = row.quaternion.as_ref();
        self.floats(&pose_floats(
            &[row.position_mm.x, row.position_mm.y, row.position_mm.z],
            &[0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]]),
            &[q.w, q.i, q.j, q.k],
        ));
        self.floats(row.rotation_vector.as_slice());
        self.floats(row.angular_velocity.as_slice());
        self.buf.push(b'\n');
    }

    /// Appends one joints row (20 columns): rad, rad/s, rad/s².
    pub fn joints(&mut self, k: u64, t_s: f64, q: &[f64; 6], qd: &[f64; 6], qdd: &[f64; 6]) {
        self.int(k);
        self.float(t_s);
        self.floats(q);
        self.floats(qd);
        self.floats(qdd);
        self.buf.push(b'\n');
    }
}

/// The header of `scan.csv` (without a robot), without the newline ([`columns::SCAN`]).
pub const SCAN_HEADER: &str = columns::SCAN.header;

/// The header of `triggers.csv`, without the newline ([`columns::TRIGGERS`]).
#[cfg(test)]
pub const TRIGGERS_HEADER: &str = columns::TRIGGERS.header;

/// The columns appended to [`SCAN_HEADER`] when a robot is configured
/// ([`columns::SCAN_JOINTS`]).
pub const SCAN_JOINT_COLUMNS: &str = columns::SCAN_JOINTS.appended;

/// A row on its way to a writer thread: which file, and the tick it is formatted from.
#[derive(Debug, Clone, Copy)]
pub enum Record {
    /// A `trajectory*.csv` row.
    Trajectory(Tick),
    /// A `joints.csv` row (the tick's joints; a tick without joints writes nothing).
    Joints(Tick),
}

impl RowWriter {
    /// Appends the `trajectory*.csv` row of a tick (27 columns) and a newline.
    pub fn tick(&mut self, t: &Tick) {
        self.int(t.k);
        self.floats(&t.trajectory_floats());
        self.buf.push(b'\n');
    }

    /// Appends the `joints.csv` row of a tick; nothing for a tick without joints.
    pub fn tick_joints(&mut self, t: &Tick) {
        if let Some(floats) = t.joint_floats() {
            self.int(t.k);
            self.floats(&floats);
            self.buf.push(b'\n');
        }
    }

    /// Appends the `scan.csv` row of a scan tick (24 columns, 30 with joints) and a newline.
    pub fn scan_tick(&mut self, t: &ScanTick) {
        let floats = t.scan_floats();
        self.int(t.k);
        // t, then the ints and the phase, then the pose and the axes ([`columns::SCAN`])
        self.float(floats[0]);
        {
            use std::io::Write;
            let _ = write!(self.buf, ",{}", t.section);
        }
        self.buf.push(b',');
        self.buf.extend_from_slice(t.phase.name().as_bytes());
        self.floats(&floats[1..]);
        if let Some(q) = &t.joints_rad {
            self.floats(q);
        }
        self.buf.push(b'\n');
    }

    /// Appends the `triggers.csv` row of a pulse (23 columns) and a newline.
    pub fn trigger(&mut self, t: &Trigger) {
        let floats = t.trigger_floats();
        self.int(t.line as u64);
        self.buf.push(b',');
        self.int(t.i);
        // u_mm, v_mm, t, then k, then the point and the pose ([`columns::TRIGGERS`])
        self.floats(&floats[..3]);
        self.buf.push(b',');
        self.int(t.k);
        self.floats(&floats[3..]);
        self.buf.push(b'\n');
    }

    /// Appends the row of a record.
    pub fn record(&mut self, record: &Record) {
        match record {
            Record::Trajectory(t) => self.tick(t),
            Record::Joints(t) => self.tick_joints(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_has_27_round_tripping_columns() {
        let p = Vector3::new(1.0 / 3.0, -2.5e-7, 1e21);
        let r = crate::so3::exp(&Vector3::new(0.1, 0.2, 0.3));
        let q = crate::so3::to_quaternion(&r);
        let w = crate::so3::log(&r);
        let z = Vector3::zeros();
        let mut out = RowWriter::new();
        out.trajectory(&TrajectoryRow {
            k: 7,
            t_s: 0.007,
            s_mm: 0.1,
            v_mm_s: 100.0,
            l: 0.5,
            position_mm: &p,
            rotation: &r,
            quaternion: &q,
            rotation_vector: &w,
            angular_velocity: &z,
        });
        let line = std::str::from_utf8(out.as_bytes()).unwrap();
        let cols: Vec<&str> = line.trim_end().split(',').collect();
        assert_eq!(cols.len(), TRAJECTORY_HEADER.trim_end().split(',').count());
        assert_eq!(cols[0], "7");
        assert_eq!(cols[5].parse::<f64>().unwrap(), 1.0 / 3.0);
        assert_eq!(cols[6].parse::<f64>().unwrap(), -2.5e-7);
        assert_eq!(cols[9].parse::<f64>().unwrap(), r.matrix()[(0, 1)]);
    }

    /// The cells of one written row, named by the table's columns.
    fn cells<'a>(row: &'a RowWriter, tables: &[columns::Table]) -> Vec<(&'static str, &'a str)> {
        let line = std::str::from_utf8(row.as_bytes()).unwrap();
        let line = line.strip_suffix('\n').expect("a row ends with a newline");
        let names: Vec<&'static str> = tables.iter().flat_map(|t| t.names()).collect();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), names.len(), "{line}");
        names.into_iter().zip(cells).collect()
    }

    #[test]
    fn every_row_holds_its_tables_columns_in_order() {
        use crate::tick::columns::tests as ticks;
        use crate::tick::columns::{JOINTS, SCAN, SCAN_JOINTS, TRAJECTORY, TRIGGERS};
        let t = ticks::distinct_tick();
        let mut row = RowWriter::new();
        row.tick(&t);
        for (name, cell) in cells(&row, &[TRAJECTORY]) {
            assert_eq!(
                cell.parse::<f64>().unwrap(),
                ticks::tick_value(&t, name),
                "{name}"
            );
        }
        row.clear();
        row.tick_joints(&t);
        for (name, cell) in cells(&row, &[JOINTS]) {
            assert_eq!(
                cell.parse::<f64>().unwrap(),
                ticks::tick_value(&t, name),
                "{name}"
            );
        }
        let s = ticks::distinct_scan_tick();
        row.clear();
        row.scan_tick(&s);
        for (name, cell) in cells(&row, &[SCAN, SCAN_JOINTS]) {
            let want = ticks::scan_value(&s, name);
            match want.parse::<f64>() {
                Ok(v) => assert_eq!(cell.parse::<f64>().unwrap(), v, "{name}"),
                Err(_) => assert_eq!(cell, want, "{name}"),
            }
        }
        row.clear();
        row.scan_tick(&ScanTick {
            joints_rad: None,
            ..s
        });
        assert_eq!(cells(&row, &[SCAN]).len(), SCAN.columns.len());
        let p = ticks::distinct_trigger();
        row.clear();
        row.trigger(&p);
        for (name, cell) in cells(&row, &[TRIGGERS]) {
            let want: f64 = ticks::trigger_value(&p, name).parse().unwrap();
            assert_eq!(cell.parse::<f64>().unwrap(), want, "{name}");
        }
    }

    #[test]
    fn the_header_constants_are_the_tables() {
        assert_eq!(
            TRAJECTORY_HEADER,
            "k,t,s,v,l,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33,qw,qx,qy,qz,rx,ry,rz,wx,wy,wz\n"
        );
        assert_eq!(
            JOINTS_HEADER,
            "k,t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n"
        );
        assert_eq!(SCAN_HEADER, "k,t,section,phase,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33,qw,qx,qy,qz,track_mm,track_mm_s,rotary_deg,rotary_deg_s");
        assert_eq!(
            TRIGGERS_HEADER,
            "line,i,u_mm,v_mm,t,k,x,y,z,nx,ny,nz,r11,r12,r13,r21,r22,r23,r31,r32,r33,track_mm,rotary_deg"
        );
        assert_eq!(SCAN_JOINT_COLUMNS, ",q1,q2,q3,q4,q5,q6");
    }
}
