//! Trajectory, joint and scan tables as Parquet files: the columns of the CSVs (same names,
//! same order, both from [`crate::tick::columns`]), typed by the tables: `k`, `section`,
//! `line` and `i` as int64, `phase` as a dictionary-encoded UTF-8 string, every other column
//! float64 with the very bits the planner computed (the CSV's ryu text parses back to the same
//! f64, so the two files hold equal values).
//!
//! Rows are buffered column by column and written as a row group every [`ROW_GROUP_ROWS`]
//! rows, so memory stays bounded (8 bytes × columns × [`ROW_GROUP_ROWS`]: 13.5 MiB for a
//! trajectory, 10 MiB for the joints; less for a shorter table) however long the plan. The run's `summary.json` is only known after the last
//! tick: [`ParquetTable::finish`] stores its text in the file's key-value metadata under
//! [`SUMMARY_KEY`] just before the footer is written. Written with the `parquet` crate's
//! low-level column writers (no Arrow).

use std::sync::Arc;

use parquet::basic::{Compression, Encoding, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnPath, Type};

use crate::io::output::{OutputError, PendingFile};
use crate::tick::columns::{self, Column, ColumnType, Table};
use crate::tick::{Phase, ScanTick, Tick, Trigger};

/// Rows per row group: 64 Ki. Large enough for column-wise reads to stream, small enough that
/// the buffered columns of a 47-column plan stay under 25 MiB.
pub const ROW_GROUP_ROWS: usize = 1 << 16;

/// The key of the file's key-value metadata that holds the run's `summary.json` text.
pub const SUMMARY_KEY: &str = "lieplan.summary";

/// Which table a file holds: its columns ([`crate::tick::columns`]) and how a tick fills a
/// row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableKind {
    /// `trajectory*`: the 27 columns of [`columns::TRAJECTORY`].
    Trajectory,
    /// `joints`: the 20 columns of [`columns::JOINTS`] (ticks without joints write no row).
    Joints,
    /// `scan`: the 24 columns of [`columns::SCAN`], and the six of [`columns::SCAN_JOINTS`]
    /// when `joints` (a robot follows the scan).
    Scan {
        /// With the joint columns.
        joints: bool,
    },
    /// `triggers`: the 23 columns of [`columns::TRIGGERS`].
    Triggers,
}

impl TableKind {
    /// The tables whose columns the file holds, side by side: one, or the scan's and its
    /// joints'.
    pub fn tables(self) -> &'static [Table] {
        match self {
            TableKind::Trajectory => &[columns::TRAJECTORY],
            TableKind::Joints => &[columns::JOINTS],
            TableKind::Scan { joints: false } => &[columns::SCAN],
            TableKind::Scan { joints: true } => &[columns::SCAN, columns::SCAN_JOINTS],
            TableKind::Triggers => &[columns::TRIGGERS],
        }
    }

    /// The columns, in order, exactly the CSV header's.
    pub fn columns(self) -> impl Iterator<Item = &'static Column> + Clone {
        self.tables().iter().flat_map(|t| t.columns)
    }
}

/// One file's column buffers and its open Parquet writer.
pub struct ParquetTable {
    kind: TableKind,
    writer: SerializedFileWriter<PendingFile>,
    /// Rows per row group: [`ROW_GROUP_ROWS`], or fewer when the table is known to be shorter.
    group_rows: usize,
    /// The int64 columns, in schema order (`k`, then `section` for a scan), one after the
    /// other, `group_rows` each.
    ints: Vec<i64>,
    /// The float64 columns, in schema order, `group_rows` each: a row is one store per
    /// column, into cache lines that the next rows fill too.
    floats: Vec<f64>,
    /// The `phase` column of a scan.
    phases: Vec<ByteArray>,
    /// Which buffer each schema column reads, in order: its type and its place among the
    /// columns of that type.
    order: Vec<(ColumnType, usize)>,
    rows: usize,
    /// The four phase names, shared by every row (no allocation per row).
    phase_names: [ByteArray; 4],
}

impl std::fmt::Debug for ParquetTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetTable")
            .field("kind", &self.kind)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

fn parquet_err(file: &PendingFile) -> impl FnOnce(ParquetError) -> OutputError + '_ {
    move |source| OutputError::Parquet {
        path: file.temp_path().to_path_buf(),
        source,
    }
}

/// The writer's settings, chosen by measuring the demo's files and `lieplan bench`
/// (docs/performance.md, "Parquet"):
/// - float columns BYTE_STREAM_SPLIT, then Snappy: the split puts each value's sign, exponent
///   and leading mantissa bytes side by side, where Snappy finds the repeats (0.28 of the CSV's
///   size, against 0.43 plain and uncompressed and 0.39 plain with Snappy); zstd packs 15 %
///   tighter but took 1.5× the sink's time;
/// - `k`, `section` and `phase` PLAIN (`phase` dictionary-encoded: four values), Snappy;
/// - version 1 data pages, which every reader takes;
/// - no dictionary for numbers (a float column's dictionary only grows, then is dropped);
/// - no statistics: their min and max cost a fifth of the sink's time, and a trajectory is
///   read whole.
fn properties(kind: TableKind) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_created_by(format!(
            "lieplan {} (parquet-rs)",
            env!("CARGO_PKG_VERSION")
        ))
        .set_compression(Compression::SNAPPY)
        .set_encoding(Encoding::BYTE_STREAM_SPLIT)
        .set_dictionary_enabled(false)
        .set_statistics_enabled(EnabledStatistics::None)
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS));
    for c in kind.columns() {
        if c.ty != ColumnType::F64 {
            b = b.set_column_encoding(ColumnPath::from(c.name), Encoding::PLAIN);
        }
        if c.ty == ColumnType::Str {
            b = b.set_column_dictionary_enabled(ColumnPath::from(c.name), true);
        }
    }
    b.build()
}

fn schema(kind: TableKind) -> Result<Type, ParquetError> {
    let mut fields = Vec::new();
    for c in kind.columns() {
        let t = match c.ty {
            ColumnType::U64 | ColumnType::I64 => {
                Type::primitive_type_builder(c.name, PhysicalType::INT64)
            }
            ColumnType::F64 => Type::primitive_type_builder(c.name, PhysicalType::DOUBLE),
            ColumnType::Str => Type::primitive_type_builder(c.name, PhysicalType::BYTE_ARRAY)
                .with_logical_type(Some(LogicalType::String)),
        };
        fields.push(Arc::new(t.with_repetition(Repetition::REQUIRED).build()?));
    }
    Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
}

impl ParquetTable {
    /// Starts a table of `kind` in `file` (the magic bytes are written at once). `rows` is how
    /// many rows the table will have, if known (0 if not): a shorter table buffers less. A
    /// wrong guess only changes the row groups' sizes.
    ///
    /// # Errors
    /// The schema is refused or the file cannot be written ([`OutputError::Parquet`]).
    pub fn new(kind: TableKind, file: PendingFile, rows: u64) -> Result<ParquetTable, OutputError> {
        let schema = schema(kind).map_err(parquet_err(&file))?;
        let path = file.temp_path().to_path_buf();
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties(kind)))
            .map_err(|source| OutputError::Parquet { path, source })?;
        let mut order = Vec::new();
        let (mut ni, mut nf) = (0, 0);
        for c in kind.columns() {
            match c.ty {
                ColumnType::U64 | ColumnType::I64 => {
                    order.push((c.ty, ni));
                    ni += 1;
                }
                ColumnType::F64 => {
                    order.push((c.ty, nf));
                    nf += 1;
                }
                ColumnType::Str => order.push((c.ty, 0)),
            }
        }
        let name = |p: Phase| ByteArray::from(p.name());
        let group_rows = match usize::try_from(rows) {
            Ok(r) if r > 0 => r.min(ROW_GROUP_ROWS),
            _ => ROW_GROUP_ROWS,
        };
        Ok(ParquetTable {
            kind,
            writer,
            group_rows,
            // zeroed memory is mapped lazily: only the rows written are touched
            ints: vec![0; ni * group_rows],
            floats: vec![0.0; nf * group_rows],
            phases: Vec::new(),
            order,
            rows: 0,
            phase_names: Phase::ALL.map(name),
        })
    }

    /// The kind of table.
    pub fn kind(&self) -> TableKind {
        self.kind
    }

    /// Stores `values` in the current row of the float columns `from`, `from + 1`, ….
    #[inline]
    fn push_floats(&mut self, from: usize, values: &[f64]) {
        let (n, row) = (self.group_rows, self.rows);
        for (j, &v) in values.iter().enumerate() {
            self.floats[(from + j) * n + row] = v;
        }
    }

    /// Stores `value` in the current row of the int column `column`.
    #[inline]
    fn push_int(&mut self, column: usize, value: i64) {
        self.ints[column * self.group_rows + self.rows] = value;
    }

    /// Appends the row of a plan's tick: its trajectory row, or its joints row (nothing for a
    /// tick without joints). Writes a row group when [`ROW_GROUP_ROWS`] rows are buffered.
    ///
    /// # Errors
    /// Writing the row group failed; a scan table takes no plan tick
    /// ([`OutputError::Parquet`]).
    pub fn push_tick(&mut self, t: &Tick) -> Result<(), OutputError> {
        match self.kind {
            TableKind::Trajectory => {
                self.push_int(0, to_i64(t.k));
                self.push_floats(0, &t.trajectory_floats());
            }
            TableKind::Joints => {
                let Some(floats) = t.joint_floats() else {
                    return Ok(());
                };
                self.push_int(0, to_i64(t.k));
                self.push_floats(0, &floats);
            }
            TableKind::Scan { .. } | TableKind::Triggers => {
                return Err(OutputError::Parquet {
                    path: self.writer.inner().temp_path().to_path_buf(),
                    source: ParquetError::General("a plan tick sent to a scan table".into()),
                })
            }
        }
        self.row_done()
    }

    /// Appends the row of a scan tick (its joints only when the table has them).
    ///
    /// # Errors
    /// As [`ParquetTable::push_tick`]; a plan table takes no scan tick.
    pub fn push_scan_tick(&mut self, t: &ScanTick) -> Result<(), OutputError> {
        let TableKind::Scan { joints } = self.kind else {
            return Err(OutputError::Parquet {
                path: self.writer.inner().temp_path().to_path_buf(),
                source: ParquetError::General("a scan tick sent to a plan table".into()),
            });
        };
        self.push_int(0, to_i64(t.k));
        self.push_int(1, t.section);
        let phase = Phase::ALL.iter().position(|p| *p == t.phase).unwrap_or(0);
        self.phases.push(self.phase_names[phase].clone());
        self.push_floats(0, &t.scan_floats());
        if joints {
            // a tick without joints in a table with them: NaN, as no value (never happens: a
            // scan with a robot has joints on every tick)
            let q = t.joints_rad.unwrap_or([f64::NAN; 6]);
            self.push_floats(crate::tick::SCAN_FLOATS, &q);
        }
        self.row_done()
    }

    /// Appends the row of a C-scan pulse.
    ///
    /// # Errors
    /// As [`ParquetTable::push_tick`]; only a triggers table takes a pulse.
    pub fn push_trigger(&mut self, t: &Trigger) -> Result<(), OutputError> {
        if self.kind != TableKind::Triggers {
            return Err(OutputError::Parquet {
                path: self.writer.inner().temp_path().to_path_buf(),
                source: ParquetError::General("a pulse sent to a tick table".into()),
            });
        }
        // ints in schema order: line, i, k; floats: u_mm, v_mm, t, then the point and pose
        self.push_int(0, to_i64(t.line as u64));
        self.push_int(1, to_i64(t.i));
        self.push_int(2, to_i64(t.k));
        self.push_floats(0, &t.trigger_floats());
        self.row_done()
    }

    #[inline]
    fn row_done(&mut self) -> Result<(), OutputError> {
        self.rows += 1;
        if self.rows == self.group_rows {
            self.flush_row_group()?;
        }
        Ok(())
    }

    /// Writes the buffered rows as one row group (nothing when none is buffered).
    fn flush_row_group(&mut self) -> Result<(), OutputError> {
        if self.rows == 0 {
            return Ok(());
        }
        let path = self.writer.inner().temp_path().to_path_buf();
        let err = |source| OutputError::Parquet {
            path: path.clone(),
            source,
        };
        let (n, rows) = (self.group_rows, self.rows);
        let mut group = self.writer.next_row_group().map_err(err)?;
        for &(kind, i) in &self.order {
            let Some(mut column) = group.next_column().map_err(err)? else {
                break;
            };
            match kind {
                ColumnType::U64 | ColumnType::I64 => column
                    .typed::<Int64Type>()
                    .write_batch(&self.ints[i * n..i * n + rows], None, None)
                    .map(drop),
                ColumnType::F64 => column
                    .typed::<DoubleType>()
                    .write_batch(&self.floats[i * n..i * n + rows], None, None)
                    .map(drop),
                ColumnType::Str => column
                    .typed::<ByteArrayType>()
                    .write_batch(&self.phases, None, None)
                    .map(drop),
            }
            .map_err(err)?;
            column.close().map_err(err)?;
        }
        group.close().map_err(err)?;
        self.phases.clear();
        self.rows = 0;
        Ok(())
    }

    /// Writes the last row group, `summary` (the run's `summary.json` text, if given) as the
    /// key-value metadata [`SUMMARY_KEY`], and the footer; hands the file back to be closed
    /// by its [`crate::io::output::OutputDir`].
    ///
    /// # Errors
    /// Writing failed ([`OutputError::Parquet`]).
    pub fn finish(mut self, summary: Option<&str>) -> Result<PendingFile, OutputError> {
        self.flush_row_group()?;
        if let Some(text) = summary {
            self.writer.append_key_value_metadata(KeyValue::new(
                SUMMARY_KEY.to_string(),
                text.to_string(),
            ));
        }
        let path = self.writer.inner().temp_path().to_path_buf();
        self.writer
            .into_inner()
            .map_err(|source| OutputError::Parquet { path, source })
    }
}

/// A tick index as int64 (a plan has at most 10^12 ticks: always fits).
#[inline]
fn to_i64(k: u64) -> i64 {
    i64::try_from(k).unwrap_or(i64::MAX)
}
