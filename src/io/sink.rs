//! Where a run's rows go: [`OutputFormat`] picks the file format, and a [`Table`] is one output
//! file of rows, a CSV ([`crate::io::csv::RowWriter`]) or a Parquet file
//! ([`crate::io::parquet::ParquetTable`]), both fed the same [`crate::tick::Tick`]s and
//! [`ScanTick`]s by the plan's and the scan's tick iterators. A run writes every table in one
//! format: a folder describes one run.

use crate::io::csv::{Record, RowWriter};
use crate::io::output::{OutputDir, OutputError, PendingFile};
use crate::io::parquet::ParquetTable;
use crate::io::parquet::TableKind;
use crate::tick::{ScanTick, Trigger};

/// The format of a run's tables (`trajectory*`, `joints`, `scan`); `summary.json` and the
/// report are the same in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputFormat {
    /// Text with a header line, floats printed by ryu (shortest round-trip), the default.
    #[default]
    Csv,
    /// Apache Parquet: the same columns, float64 / int64 / dictionary string, streamed in row
    /// groups of [`crate::io::parquet::ROW_GROUP_ROWS`] rows, the summary in the file's
    /// key-value metadata ([`crate::io::parquet::SUMMARY_KEY`]).
    Parquet,
}

impl OutputFormat {
    /// The file extension, without the dot: `csv` or `parquet`.
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::Csv => "csv",
            OutputFormat::Parquet => "parquet",
        }
    }

    /// `stem.csv` or `stem.parquet`.
    pub fn file_name(self, stem: &str) -> String {
        format!("{stem}.{}", self.extension())
    }
}

/// One output file of rows, being written under its temporary name.
pub enum Table {
    /// A CSV file and its line buffer.
    Csv {
        /// Which table, and so its columns.
        kind: TableKind,
        /// The file, under its temporary name until committed.
        file: PendingFile,
        /// The line buffer rows are formatted into.
        row: RowWriter,
    },
    /// A Parquet file.
    Parquet(Box<ParquetTable>),
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Table::Csv { kind, .. } => write!(f, "Table::Csv({kind:?})"),
            Table::Parquet(t) => write!(f, "Table::{t:?}"),
        }
    }
}

impl Table {
    /// Starts the file `stem.<extension>` of `kind` in `out` (a CSV starts with its header).
    /// `rows` is how many rows it will have, if known (0 if not): a Parquet table then
    /// buffers no more than that.
    ///
    /// # Errors
    /// The file cannot be created or written.
    pub fn create(
        out: &mut OutputDir,
        stem: &str,
        kind: TableKind,
        format: OutputFormat,
        rows: u64,
    ) -> Result<Table, OutputError> {
        let mut file = out.create(&format.file_name(stem))?;
        match format {
            OutputFormat::Csv => {
                // the header: the tables' names side by side ([`crate::tick::columns`])
                for (i, t) in kind.tables().iter().enumerate() {
                    let names = if i == 0 { t.header } else { t.appended };
                    file.write_all(names.as_bytes())?;
                }
                file.write_all(b"\n")?;
                Ok(Table::Csv {
                    kind,
                    file,
                    row: RowWriter::new(),
                })
            }
            OutputFormat::Parquet => Ok(Table::Parquet(Box::new(ParquetTable::new(
                kind, file, rows,
            )?))),
        }
    }

    /// Appends a batch of a plan's rows (each record's trajectory or joints row).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn records(&mut self, batch: &[Record]) -> Result<(), OutputError> {
        match self {
            Table::Csv { file, row, .. } => {
                row.clear();
                for r in batch {
                    row.record(r);
                }
                file.write_all(row.as_bytes())
            }
            Table::Parquet(t) => {
                for r in batch {
                    match r {
                        Record::Trajectory(tick) | Record::Joints(tick) => t.push_tick(tick)?,
                    }
                }
                Ok(())
            }
        }
    }

    /// Appends the row of a scan tick.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn scan_tick(&mut self, tick: &ScanTick) -> Result<(), OutputError> {
        match self {
            Table::Csv { file, row, .. } => {
                row.clear();
                row.scan_tick(tick);
                file.write_all(row.as_bytes())
            }
            Table::Parquet(t) => t.push_scan_tick(tick),
        }
    }

    /// Appends the row of a C-scan pulse (`triggers.csv`).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn trigger(&mut self, t: &Trigger) -> Result<(), OutputError> {
        match self {
            Table::Csv { file, row, .. } => {
                row.clear();
                row.trigger(t);
                file.write_all(row.as_bytes())
            }
            Table::Parquet(t2) => t2.push_trigger(t),
        }
    }

    /// Ends the table and flushes it into `out` (it is renamed into place at the folder's
    /// commit). A Parquet file stores `summary` (the run's `summary.json` text) in its
    /// key-value metadata; a CSV ignores it.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn finish(self, out: &mut OutputDir, summary: Option<&str>) -> Result<(), OutputError> {
        let file = match self {
            Table::Csv { file, .. } => file,
            Table::Parquet(t) => t.finish(summary)?,
        };
        out.close(file)
    }
}
