//! The record as Parquet (`--record FILE --format parquet`): the CSV's columns
//! ([`RECORD_HEADER`]), in order, `seq` int64, every other column float64;
//! `k`, the track's and the rotary's columns OPTIONAL (null where the CSV's cell is empty),
//! the others REQUIRED. Written whole at the end of the stream, to a temporary file beside
//! `FILE` renamed over it; one row group per 65,536 rows, Snappy.

use std::fs::{File, OpenOptions};
use std::io;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{Compression, Repetition, Type as PhysicalType};
use parquet::data_type::{DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use super::row::{optional, RecordRow, RECORD_HEADER};

/// Rows per row group.
const GROUP_ROWS: usize = 1 << 16;

fn other(e: parquet::errors::ParquetError) -> io::Error {
    io::Error::other(e)
}

/// The temporary file a record is written to before it is renamed to `path`.
fn temp_of(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.lieplan-tmp-{}", std::process::id()))
}

/// Writes `rows` to `path` as Parquet, whole or not at all.
///
/// # Errors
/// The file cannot be written (a link at the temporary name is refused).
pub(super) fn write(path: &Path, rows: &[RecordRow]) -> io::Result<()> {
    let temp = temp_of(path);
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .custom_flags(rustix::fs::OFlags::NOFOLLOW.bits() as i32)
        .open(&temp)?;
    let written = write_to(file, rows).and_then(|f| f.sync_all());
    match written {
        Ok(()) => std::fs::rename(&temp, path).inspect_err(|_| {
            let _ = std::fs::remove_file(&temp);
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&temp);
            Err(e)
        }
    }
}

fn write_to(file: File, rows: &[RecordRow]) -> io::Result<File> {
    let names: Vec<&str> = RECORD_HEADER.split(',').collect();
    let mut fields = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let ty = if i == 0 {
            PhysicalType::INT64
        } else {
            PhysicalType::DOUBLE
        };
        let repetition = if optional(i) {
            Repetition::OPTIONAL
        } else {
            Repetition::REQUIRED
        };
        let t = Type::primitive_type_builder(name, ty)
            .with_repetition(repetition)
            .build()
            .map_err(other)?;
        fields.push(Arc::new(t));
    }
    let schema = Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
        .map_err(other)?;
    let properties = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!(
            "lieplan {} (parquet-rs)",
            env!("CARGO_PKG_VERSION")
        ))
        .build();
    let mut writer =
        SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties)).map_err(other)?;
    for group in rows.chunks(GROUP_ROWS) {
        let mut g = writer.next_row_group().map_err(other)?;
        for i in 0..names.len() {
            let Some(mut column) = g.next_column().map_err(other)? else {
                break;
            };
            if i == 0 {
                let seq: Vec<i64> = group.iter().map(|r| i64::from(r.seq)).collect();
                column
                    .typed::<Int64Type>()
                    .write_batch(&seq, None, None)
                    .map_err(other)?;
            } else if optional(i) {
                let cells: Vec<Option<f64>> = group.iter().map(|r| r.value(i)).collect();
                let values: Vec<f64> = cells.iter().flatten().copied().collect();
                let levels: Vec<i16> = cells.iter().map(|c| i16::from(c.is_some())).collect();
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, Some(&levels), None)
                    .map_err(other)?;
            } else {
                let values: Vec<f64> = group
                    .iter()
                    .map(|r| r.value(i).unwrap_or(f64::NAN))
                    .collect();
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, None, None)
                    .map_err(other)?;
            }
            column.close().map_err(other)?;
        }
        g.close().map_err(other)?;
    }
    writer.into_inner().map_err(other)
}
