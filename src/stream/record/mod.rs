//! The record of a stream (`--record FILE`): one CSV row per answer, written and flushed as
//! the stream goes, so that a stream killed or stopped leaves every row it answered. The
//! header is [`RECORD_HEADER`]: the controller's `seq`uence number; when its report was
//! received and the answer sent, s from the first answer sent (the first row's `t_recv_s` is
//! therefore slightly below 0); `k`, the run's tick commanded (empty while waiting for the
//! start, the run's fractional time on a stop ramp, the tick held after); what was commanded
//! and what the controller reported (joints in rad, the track in mm, the rotary in deg; the
//! track's and the rotary's columns empty for a plan, the reported ones empty when the
//! controller does not report them); the answer's latency, ms.
//!
//! The file is opened without following a link at its name (`O_NOFOLLOW`) and truncated:
//! a record describes one stream.
//!
//! As Parquet ([`RecordFormat::Parquet`], `record/parquet.rs`) the rows are written as
//! they go to `FILE.partial.csv` (kept should the stream be killed) and kept in memory (about
//! 200 bytes a row: 50 MB for an hour at 4 ms); [`Record::finish`] writes `FILE` whole and
//! removes the partial CSV.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

mod parquet;
mod row;

pub use row::{RecordRow, RECORD_HEADER};

/// The record's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RecordFormat {
    /// CSV, written as the stream goes.
    #[default]
    Csv,
    /// Parquet, written whole at the end (a CSV beside it meanwhile).
    Parquet,
}

/// A record being written.
#[derive(Debug)]
pub struct Record {
    out: BufWriter<File>,
    line: String,
    /// For Parquet: the file to write at the end, the partial CSV, and the rows.
    parquet: Option<(std::path::PathBuf, std::path::PathBuf, Vec<RecordRow>)>,
}

fn push(line: &mut String, v: Option<f64>) {
    line.push(',');
    if let Some(v) = v {
        line.push_str(ryu::Buffer::new().format(v));
    }
}

impl Record {
    /// Creates (or truncates) the record at `path`, its header written.
    ///
    /// # Errors
    /// The file cannot be created (a link at `path` is refused) or written.
    pub fn create(path: &Path) -> io::Result<Record> {
        Record::create_as(path, RecordFormat::Csv)
    }

    /// Creates the record at `path` in `format` (Parquet: its partial CSV now, `path` at
    /// [`Record::finish`]).
    ///
    /// # Errors
    /// The file cannot be created (a link at its name is refused) or written.
    pub fn create_as(path: &Path, format: RecordFormat) -> io::Result<Record> {
        let (csv_path, parquet) = match format {
            RecordFormat::Csv => (path.to_path_buf(), None),
            RecordFormat::Parquet => {
                let mut partial = path.as_os_str().to_owned();
                partial.push(".partial.csv");
                let partial = std::path::PathBuf::from(partial);
                (
                    partial.clone(),
                    Some((path.to_path_buf(), partial, Vec::new())),
                )
            }
        };
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .custom_flags(rustix::fs::OFlags::NOFOLLOW.bits() as i32)
            .open(&csv_path)?;
        let mut out = BufWriter::new(file);
        writeln!(out, "{RECORD_HEADER}")?;
        out.flush()?;
        Ok(Record {
            out,
            line: String::with_capacity(512),
            parquet,
        })
    }

    /// Ends the record: flushed (CSV), or written as Parquet and its partial CSV removed.
    ///
    /// # Errors
    /// The flush or the Parquet file failed (the partial CSV is then kept).
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()?;
        if let Some((path, partial, rows)) = self.parquet.take() {
            parquet::write(&path, &rows)?;
            std::fs::remove_file(partial)?;
        }
        Ok(())
    }

    /// Writes one row and flushes it to the file.
    ///
    /// # Errors
    /// The write fails.
    pub fn write(&mut self, row: &RecordRow) -> io::Result<()> {
        let line = &mut self.line;
        line.clear();
        line.push_str(&row.seq.to_string());
        for column in 1..row::COLUMNS {
            match row.value(column) {
                // a whole tick as an integer
                Some(k) if column == row::K && k.fract() == 0.0 && k.abs() < 1e15 => {
                    line.push(',');
                    line.push_str(&(k as u64).to_string());
                }
                v => push(line, v),
            }
        }
        line.push('\n');
        self.out.write_all(line.as_bytes())?;
        if let Some((_, _, rows)) = &mut self.parquet {
            rows.push(*row);
        }
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream::guards::Axes;
    use crate::stream::setpoints::Setpoint;

    #[test]
    fn a_row_has_the_header_s_columns_and_empty_cells_for_what_is_not_there() {
        let dir = std::env::temp_dir().join(format!("lieplan-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("r.csv");
        let mut r = Record::create(&path).expect("created");
        let row = RecordRow {
            seq: 7,
            t_recv_s: -0.0001,
            t_send_s: 0.0,
            k: None,
            command: Setpoint {
                joints_deg: [180.0, 0.0, 0.0, 0.0, 0.0, 90.0],
                track_mm: None,
                rotary_deg: None,
            },
            reported: Axes {
                joints_deg: [180.0, 0.0, 0.0, 0.0, 0.0, 90.0],
                track_mm: None,
                rotary_deg: None,
            },
            latency_ms: 0.1,
        };
        r.write(&row).expect("written");
        r.write(&RecordRow {
            k: Some(12.0),
            ..row
        })
        .expect("written");
        r.write(&RecordRow {
            k: Some(12.5),
            ..row
        })
        .expect("written");
        let text = std::fs::read_to_string(&path).expect("read");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], RECORD_HEADER);
        let cells: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(cells.len(), RECORD_HEADER.split(',').count());
        assert_eq!(cells[3], "");
        assert_eq!(cells[4].parse::<f64>().expect("q1"), std::f64::consts::PI);
        assert_eq!(
            (cells[10], cells[11], cells[18], cells[19]),
            ("", "", "", "")
        );
        assert_eq!(lines[2].split(',').nth(3), Some("12"));
        assert_eq!(lines[3].split(',').nth(3), Some("12.5"));
        std::fs::remove_dir_all(&dir).expect("cleaned");
    }
}
