//! The setpoints a streamer sends, read from a folder of one whole run ([`RunFolder`]): every
//! tick's six joints and, for a scan, the track's and the rotary's positions, as the run wrote
//! them (`joints.csv`, or `scan.csv`'s `q1..q6`, `track_mm` and `rotary_deg`), so that what is
//! streamed is what the report showed.
//!
//! Refused before a single value is taken: a run whose verdict is FAIL (its binding constraint
//! named); a run with no joints (a plan without a robot, a scan without `[robot]`); a table
//! written as Parquet (stream a run written as CSV, the default); a header without the columns
//! named above; a row whose `k` is not the next tick, whose `t` is not `k · period_s` (to 1e-9
//! s), or whose value is not a finite number.
//!
//! Units: joints in degrees (the tables' radians × 180/π: EGM's joint unit), the track in mm,
//! the rotary in degrees. The joints are lieplan's robot's own (a preset's are ROS-Industrial's
//! coordinates, for ABB's arms the controller's; a URDF's are its joints'; docs/robot.md):
//! nothing here turns them into another convention.
//!
//! The whole table is held in memory: a [`Setpoint`] is 80 bytes (six f64 and two
//! `Option<f64>`; `size_of`, checked by a unit test), so a plan of 10⁶ ticks at 1 ms, 17
//! minutes, takes 80 MB, besides the table's text while it is read.

use crate::io::output::run::{RunFolder, RunFolderError, RunKind};
use crate::io::verdict::{Verdict, VerdictKind};

/// Why a folder's setpoints cannot be streamed.
#[derive(Debug, thiserror::Error)]
pub enum SetpointsError {
    /// The folder is not one whole run, or a file of it cannot be read.
    #[error(transparent)]
    Folder(#[from] RunFolderError),
    /// The run's verdict is FAIL.
    #[error("{folder}: the run's verdict is FAIL ({}): lieplan streams no run that fails a check", .verdict.binding)]
    Failed {
        /// The folder.
        folder: String,
        /// Its verdict.
        verdict: Verdict,
    },
    /// The run has no joints to stream.
    #[error("{folder}: {why}: there are no joints to stream")]
    NoJoints {
        /// The folder.
        folder: String,
        /// Which run, without which table.
        why: &'static str,
    },
    /// The table is not one this reader takes, or a row of it is wrong.
    #[error("{file}: {message}")]
    Table {
        /// The table's path.
        file: String,
        /// What is wrong, with the line where it is.
        message: String,
    },
}

/// One tick's setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// The six joints, degrees.
    pub joints_deg: [f64; 6],
    /// The track's position, mm (a scan's; `None` for a plan).
    pub track_mm: Option<f64>,
    /// The rotary's angle, degrees (a scan's; `None` for a plan).
    pub rotary_deg: Option<f64>,
}

/// Every tick's setpoint of a run, tick k at `k · period_s`, and where the tool is along its
/// path (what the stop ramp holds to the path's limits).
#[derive(Debug, Clone, PartialEq)]
pub struct Setpoints {
    /// The run's period, s.
    pub period_s: f64,
    /// Setpoint k is tick k's (k = 0..N).
    pub ticks: Vec<Setpoint>,
    /// Tick k's distance along the tool's path from tick 0, mm: a plan's `s`
    /// (`trajectory.csv`, eq. (22)'s arc length), a scan's sum of the chords between its
    /// ticks' `x, y, z` (`scan.csv`). Non-decreasing.
    pub path_mm: Vec<f64>,
    /// Whether tick k is under the lines' limits (`[motion]`): every tick of a plan, a scan's
    /// ticks of `phase` `scan`; a scan's other ticks (retract, transit, approach) are under
    /// `[transitions]`'.
    pub on_line: Vec<bool>,
}

/// The columns read, by the table they are in.
struct Columns {
    k: usize,
    t: usize,
    q: [usize; 6],
    track: Option<usize>,
    rotary: Option<usize>,
}

impl Setpoints {
    /// The setpoints of the run in `folder`.
    ///
    /// # Errors
    /// [`SetpointsError`], naming the folder, the file and the line at fault.
    pub fn of_folder(folder: &RunFolder) -> Result<Setpoints, SetpointsError> {
        let name = folder.path().display().to_string();
        if folder.verdict().kind == VerdictKind::Fail {
            return Err(SetpointsError::Failed {
                folder: name,
                verdict: folder.verdict().clone(),
            });
        }
        let (csv, parquet, without) = match folder.kind() {
            RunKind::Plan => (
                "joints.csv",
                "joints.parquet",
                "a plan without a robot writes no joints.csv",
            ),
            RunKind::Scan => (
                "scan.csv",
                "scan.parquet",
                "a scan without [robot] writes no q1..q6",
            ),
        };
        if folder.has(parquet) {
            return Err(SetpointsError::Table {
                file: folder.path().join(parquet).display().to_string(),
                message: "lieplan streams from CSV tables: write the run with the CSV format (the default)".to_string(),
            });
        }
        if !folder.has(csv) {
            return Err(SetpointsError::NoJoints {
                folder: name,
                why: without,
            });
        }
        let file = folder.path().join(csv).display().to_string();
        let bytes = folder.read(csv)?;
        let bad = |message: String| SetpointsError::Table {
            file: file.clone(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(bytes.as_slice());
        let header = reader
            .headers()
            .map_err(|e| bad(format!("no header: {e}")))?
            .clone();
        let at = |name: &str| header.iter().position(|h| h == name);
        let need = |name: &str| at(name).ok_or_else(|| bad(format!("no column {name}")));
        let q = ["q1", "q2", "q3", "q4", "q5", "q6"];
        if folder.kind() == RunKind::Scan && at("q1").is_none() {
            return Err(SetpointsError::NoJoints {
                folder: name,
                why: without,
            });
        }
        let mut qi = [0usize; 6];
        for (slot, n) in qi.iter_mut().zip(q) {
            *slot = need(n)?;
        }
        let xyz = match folder.kind() {
            RunKind::Scan => Some([need("x")?, need("y")?, need("z")?, need("phase")?]),
            RunKind::Plan => None,
        };
        let columns = Columns {
            k: need("k")?,
            t: need("t")?,
            q: qi,
            track: match folder.kind() {
                RunKind::Scan => Some(need("track_mm")?),
                RunKind::Plan => None,
            },
            rotary: match folder.kind() {
                RunKind::Scan => Some(need("rotary_deg")?),
                RunKind::Plan => None,
            },
        };
        let period_s = folder.period_s();
        let mut ticks = Vec::new();
        let mut path_mm = Vec::new();
        let mut on_line = Vec::new();
        let mut last_xyz: Option<[f64; 3]> = None;
        for (k, row) in reader.records().enumerate() {
            let row = row.map_err(|e| bad(e.to_string()))?;
            let line = row.position().map_or(0, csv::Position::line);
            let value = |i: usize, name: &str| -> Result<f64, SetpointsError> {
                let text = row.get(i).unwrap_or("");
                match text.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(bad(format!(
                        "line {line}: {name} = {:?} is not a finite number",
                        crate::quote::quoted(text)
                    ))),
                }
            };
            let row_k = row.get(columns.k).unwrap_or("");
            if row_k.parse::<u64>().ok() != Some(k as u64) {
                return Err(bad(format!(
                    "line {line}: k = {:?}, not {k}: the ticks must run 0, 1, 2, … with none left out",
                    crate::quote::quoted(row_k)
                )));
            }
            let t = value(columns.t, "t")?;
            if (t - k as f64 * period_s).abs() > 1e-9 * (1.0 + t.abs()) {
                return Err(bad(format!(
                    "line {line}: t = {t} s is not k · period_s = {} s (period_s = {period_s} s in summary.json)",
                    k as f64 * period_s
                )));
            }
            let mut joints_deg = [0.0; 6];
            for ((slot, &i), n) in joints_deg.iter_mut().zip(&columns.q).zip(q) {
                let deg = value(i, n)?.to_degrees();
                if !deg.is_finite() {
                    return Err(bad(format!("line {line}: {n} overflows in degrees")));
                }
                *slot = deg;
            }
            if let Some([x, y, z, phase]) = xyz {
                let p = [value(x, "x")?, value(y, "y")?, value(z, "z")?];
                let step = last_xyz.map_or(0.0, |l| chord_mm(l, p));
                let along = path_mm.last().copied().unwrap_or(0.0) + step;
                if !along.is_finite() {
                    return Err(bad(format!("line {line}: the path's length overflows")));
                }
                path_mm.push(along);
                last_xyz = Some(p);
                on_line.push(row.get(phase) == Some("scan"));
            }
            ticks.push(Setpoint {
                joints_deg,
                track_mm: columns.track.map(|i| value(i, "track_mm")).transpose()?,
                rotary_deg: columns.rotary.map(|i| value(i, "rotary_deg")).transpose()?,
            });
        }
        if ticks.is_empty() {
            return Err(bad("no ticks".to_string()));
        }
        if folder.kind() == RunKind::Plan {
            path_mm = plan_path_mm(folder, ticks.len())?;
            on_line = vec![true; ticks.len()];
        }
        Ok(Setpoints {
            period_s,
            ticks,
            path_mm,
            on_line,
        })
    }
}

/// The chord between two tool positions, mm: a scan's path advances by it from tick to tick.
pub(super) fn chord_mm(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
}

/// A plan's distance along its path at every tick, mm: `trajectory.csv`'s `s`, one row a
/// tick as `joints.csv`'s (`n` of them), finite and non-decreasing.
fn plan_path_mm(folder: &RunFolder, n: usize) -> Result<Vec<f64>, SetpointsError> {
    const TABLE: &str = "trajectory.csv";
    let file = folder.path().join(TABLE).display().to_string();
    let bad = |message: String| SetpointsError::Table {
        file: file.clone(),
        message,
    };
    if !folder.has(TABLE) {
        return Err(bad(
            "not in the run's manifest: lieplan streams from CSV tables (the default format)"
                .to_string(),
        ));
    }
    let bytes = folder.read(TABLE)?;
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(bytes.as_slice());
    let s_at = reader
        .headers()
        .map_err(|e| bad(format!("no header: {e}")))?
        .iter()
        .position(|h| h == "s")
        .ok_or_else(|| bad("no column s".to_string()))?;
    let mut path_mm = Vec::with_capacity(n);
    for row in reader.records() {
        let row = row.map_err(|e| bad(e.to_string()))?;
        let line = row.position().map_or(0, csv::Position::line);
        let text = row.get(s_at).unwrap_or("");
        let s = match text.parse::<f64>() {
            Ok(s) if s.is_finite() && s >= path_mm.last().copied().unwrap_or(f64::NEG_INFINITY) => {
                s
            }
            _ => {
                return Err(bad(format!(
                    "line {line}: s = {:?} is not a finite number at least the last tick's",
                    crate::quote::quoted(text)
                )))
            }
        };
        path_mm.push(s);
    }
    if path_mm.len() != n {
        return Err(bad(format!(
            "{} ticks, and joints.csv has {n}: the tables are not of one plan",
            path_mm.len()
        )));
    }
    Ok(path_mm)
}

#[cfg(test)]
mod tests {
    /// The size the module's docs state.
    #[test]
    fn a_setpoint_is_80_bytes() {
        assert_eq!(std::mem::size_of::<super::Setpoint>(), 80);
    }
}
