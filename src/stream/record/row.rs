//! One row of the record: what one answer commanded and what the controller reported, and
//! its columns in order ([`RECORD_HEADER`]): the CSV and the Parquet writers take each value
//! by its column from [`RecordRow::value`].

use crate::stream::guards::Axes;
use crate::stream::setpoints::Setpoint;

/// The record's header, exactly.
pub const RECORD_HEADER: &str = "seq,t_recv_s,t_send_s,k,q1_cmd,q2_cmd,q3_cmd,q4_cmd,q5_cmd,q6_cmd,track_mm_cmd,rotary_deg_cmd,q1,q2,q3,q4,q5,q6,track_mm,rotary_deg,latency_ms";

/// One answer, as recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordRow {
    /// The controller's `header.seqno`.
    pub seq: u32,
    /// Received, s from the first answer.
    pub t_recv_s: f64,
    /// Sent, s from the first answer.
    pub t_send_s: f64,
    /// The run's tick (or time, ticks) commanded; `None` while waiting.
    pub k: Option<f64>,
    /// What was commanded (deg, mm).
    pub command: Setpoint,
    /// What the controller reported (deg, mm).
    pub reported: Axes,
    /// `t_send_s − t_recv_s`, ms.
    pub latency_ms: f64,
}

/// The number of columns.
pub(super) const COLUMNS: usize = 21;

/// The column of `k`.
pub(super) const K: usize = 3;

impl RecordRow {
    /// The value of column `column` (1 ..= 20; column 0, `seq`, is the integer
    /// [`RecordRow::seq`]): joints in rad (the degrees sent and reported, converted), the track
    /// in mm, the rotary in deg, times in s, the latency in ms; `None` where the cell is empty.
    pub(super) fn value(&self, column: usize) -> Option<f64> {
        let c = &self.command;
        let r = &self.reported;
        match column {
            1 => Some(self.t_recv_s),
            2 => Some(self.t_send_s),
            K => self.k,
            4..=9 => Some(c.joints_deg[column - 4].to_radians()),
            10 => c.track_mm,
            11 => c.rotary_deg,
            12..=17 => Some(r.joints_deg[column - 12].to_radians()),
            18 => r.track_mm,
            19 => r.rotary_deg,
            _ => Some(self.latency_ms),
        }
    }
}

/// Whether column `column` may be empty (null in Parquet): `k` and the axes' columns.
pub(super) fn optional(column: usize) -> bool {
    matches!(column, K | 10 | 11 | 18 | 19)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_has_the_columns_the_values_are_taken_by() {
        let names: Vec<&str> = RECORD_HEADER.split(',').collect();
        assert_eq!(names.len(), COLUMNS);
        assert_eq!(names[K], "k");
        let optional_names: Vec<&str> = (0..COLUMNS)
            .filter(|&c| optional(c))
            .map(|c| names[c])
            .collect();
        assert_eq!(
            optional_names,
            [
                "k",
                "track_mm_cmd",
                "rotary_deg_cmd",
                "track_mm",
                "rotary_deg"
            ]
        );
        assert_eq!(
            (names[4], names[12], names[20]),
            ("q1_cmd", "q1", "latency_ms")
        );
    }
}
