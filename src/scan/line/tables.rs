//! A line's tables (its [`ProbeTable`] and, with `[cscan]`, its surface arc table) kept, or
//! rebuilt from the line's geometry each time they are needed ([`LineTables`]), so that a scan
//! of many lines keeps its tables within a budget (docs/hardening.md §12). Both tables are
//! deterministic functions of the geometry: a rebuilt table is the kept one bit for bit, and
//! the ticks, pulses and files are the same either way (`tests/work_bounds.rs` compares them).

use std::sync::Arc;

use nalgebra::Vector3;

use crate::scan::error::SurfaceError;

use super::geometry::LineGeometry;
use super::probe_table::ProbeTable;

/// Bytes a table node costs when kept: v, s and σ of the probe table, v and U of the arc.
const NODE_BYTES: usize = 5 * std::mem::size_of::<f64>();

/// What the scan reads of a line's probe table besides its nodes: kept always.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableFacts {
    /// Length of the probe path, mm.
    pub length_mm: f64,
    /// Panels of the table.
    pub panels: usize,
    /// The tool's turning along the line, rad ([`ProbeTable::total_turn_rad`]).
    pub total_turn_rad: f64,
    /// Arc-weighted mean outward normal (unit), part frame.
    pub mean_normal: Vector3<f64>,
    /// Surface length of the line, mm.
    pub surface_length_mm: f64,
}

impl TableFacts {
    fn of(table: &ProbeTable) -> TableFacts {
        TableFacts {
            length_mm: table.length_mm(),
            panels: table.panels(),
            total_turn_rad: table.total_turn_rad,
            mean_normal: table.mean_normal,
            surface_length_mm: table.surface_length_mm,
        }
    }
}

/// A line's tables: its facts, and the tables themselves when the line's share of the scan's
/// budget holds them.
#[derive(Debug, Clone)]
pub struct LineTables {
    /// What the scan reads of the probe table without its nodes.
    pub facts: TableFacts,
    probe: Option<Arc<ProbeTable>>,
}

impl LineTables {
    /// The tables of a line whose probe table is `table`, kept when its nodes (with the arc's,
    /// which has the same nodes) cost at most `share_bytes`.
    pub fn new(table: ProbeTable, share_bytes: usize) -> LineTables {
        let facts = TableFacts::of(&table);
        let keep = table.v.len().saturating_mul(NODE_BYTES) <= share_bytes;
        LineTables {
            facts,
            probe: keep.then(|| Arc::new(table)),
        }
    }

    /// Whether the tables are kept (else rebuilt each time; the C-scan grid keeps the line's
    /// surface arc table when this is true, `cscan/grid.rs`).
    pub fn kept(&self) -> bool {
        self.probe.is_some()
    }

    /// The probe table of the line `geometry`: the one kept, or built again.
    ///
    /// # Errors
    /// What [`ProbeTable::build`] refuses (not when it built this line's table before: the
    /// same geometry gives the same table).
    pub fn probe(&self, geometry: &LineGeometry<'_>) -> Result<Arc<ProbeTable>, SurfaceError> {
        match &self.probe {
            Some(t) => Ok(Arc::clone(t)),
            None => ProbeTable::build(geometry).map(Arc::new),
        }
    }
}

/// Each line's share of `budget_bytes` over `lines` lines.
pub fn share_bytes(budget_bytes: u64, lines: usize) -> usize {
    usize::try_from(budget_bytes / lines.max(1) as u64).unwrap_or(usize::MAX)
}
