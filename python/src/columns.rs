//! A plan's or a scan's ticks as one numpy array per column, named and typed by the library's
//! tables (`lieplan::testing::tick::columns`), filled from the same row arrays the CSV and Parquet
//! writers write (`Tick::trajectory_floats`, `ScanTick::scan_floats`, …).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use lieplan::testing::tick::columns::{self, Column, ColumnType, Table};
use lieplan::{ScanTick, Tick};

use crate::Refusal;

/// One array per column of a table, in its order: int64 for the integer columns, float64 for
/// the floats, u8 codes into `Phase::ALL` for the names. A column `skip` names (one another
/// table of the dict holds already) is not stored.
pub(crate) struct Arrays {
    columns: &'static [Column],
    ints: Vec<Option<Vec<i64>>>,
    floats: Vec<Option<Vec<f64>>>,
    codes: Vec<Option<Vec<u8>>>,
}

impl Arrays {
    fn new(table: &Table, n: usize, skip: &[Column]) -> Arrays {
        fn of<T>(table: &Table, n: usize, skip: &[Column], buffer: Buffer) -> Vec<Option<Vec<T>>> {
            table
                .columns
                .iter()
                .filter(|c| Buffer::of(c.ty) == buffer)
                .map(|c| (!skip.iter().any(|s| s.name == c.name)).then(|| Vec::with_capacity(n)))
                .collect()
        }
        Arrays {
            columns: table.columns,
            ints: of(table, n, skip, Buffer::Int),
            floats: of(table, n, skip, Buffer::Float),
            codes: of(table, n, skip, Buffer::Code),
        }
    }

    /// Appends a row: its integer columns, float columns and names (as codes), each in the
    /// table's order.
    fn push(&mut self, ints: &[i64], floats: &[f64], codes: &[u8]) {
        fn put<T: Copy>(columns: &mut [Option<Vec<T>>], row: &[T]) {
            for (column, &v) in columns.iter_mut().zip(row) {
                if let Some(c) = column {
                    c.push(v);
                }
            }
        }
        put(&mut self.ints, ints);
        put(&mut self.floats, floats);
        put(&mut self.codes, codes);
    }

    /// Sets one dict item per stored column, in the table's order.
    fn into_dict<'py>(self, py: Python<'py>, dict: &Bound<'py, PyDict>) -> PyResult<()> {
        let (mut ints, mut floats, mut codes) = (
            self.ints.into_iter(),
            self.floats.into_iter(),
            self.codes.into_iter(),
        );
        for c in self.columns {
            match Buffer::of(c.ty) {
                Buffer::Int => {
                    if let Some(Some(v)) = ints.next() {
                        dict.set_item(c.name, PyArray1::from_vec(py, v))?;
                    }
                }
                Buffer::Float => {
                    if let Some(Some(v)) = floats.next() {
                        dict.set_item(c.name, PyArray1::from_vec(py, v))?;
                    }
                }
                Buffer::Code => {
                    if let Some(Some(v)) = codes.next() {
                        dict.set_item(c.name, PyArray1::from_vec(py, v))?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// Which of an [`Arrays`]' buffers a column's values go to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Buffer {
    Int,
    Float,
    Code,
}

impl Buffer {
    fn of(ty: ColumnType) -> Buffer {
        match ty {
            ColumnType::U64 | ColumnType::I64 => Buffer::Int,
            ColumnType::F64 => Buffer::Float,
            ColumnType::Str => Buffer::Code,
        }
    }
}

/// A tick a table's row is filled from: a plan's [`Tick`] or a scan's [`ScanTick`].
pub(crate) trait Row {
    /// The table of its row (`trajectory.csv`'s, `scan.csv`'s).
    const TABLE: Table;
    /// The table of its joints (`joints.csv`'s, the joints `scan.csv` appends).
    const JOINTS: Table;

    /// Appends its row to `table`, its rotation row by row, and with `joints` its joints
    /// (rad) and their table's row.
    fn push(&self, table: &mut Arrays, rotation: &mut Vec<f64>, joints: Option<&mut JointArrays>);
}

/// The joints (n, 6) and the arrays of the joints' table.
pub(crate) type JointArrays = (Vec<f64>, Arrays);

impl Row for Tick {
    const TABLE: Table = columns::TRAJECTORY;
    const JOINTS: Table = columns::JOINTS;

    fn push(&self, table: &mut Arrays, rotation: &mut Vec<f64>, joints: Option<&mut JointArrays>) {
        let k = [self.k as i64];
        table.push(&k, &self.trajectory_floats(), &[]);
        rotation.extend(self.rotation.iter().flatten());
        if let (Some((q, columns)), Some(floats), Some(j)) =
            (joints, self.joint_floats(), self.joints_rad)
        {
            q.extend(j);
            columns.push(&k, &floats, &[]);
        }
    }
}

impl Row for ScanTick {
    const TABLE: Table = columns::SCAN;
    const JOINTS: Table = columns::SCAN_JOINTS;

    fn push(&self, table: &mut Arrays, rotation: &mut Vec<f64>, joints: Option<&mut JointArrays>) {
        let phase = lieplan::Phase::ALL
            .iter()
            .position(|p| *p == self.phase)
            .unwrap_or(0) as u8;
        table.push(
            &[self.k as i64, self.section],
            &self.scan_floats(),
            &[phase],
        );
        rotation.extend(self.rotation.iter().flatten());
        if let (Some((q, columns)), Some(j)) = (joints, self.joints_rad) {
            q.extend(j);
            columns.push(&[], &j, &[]);
        }
    }
}

/// A tick iterator that may stop on an error: the plan's `Ticks`, the scan's `ScanTicks`.
pub(crate) trait Stoppable: Iterator {
    /// Why it stopped early, if it did.
    fn stopped(&self) -> Option<String>;
}

impl Stoppable for lieplan::Ticks<'_> {
    fn stopped(&self) -> Option<String> {
        self.error().map(|e| e.to_string())
    }
}

impl Stoppable for lieplan::ScanTicks<'_> {
    fn stopped(&self) -> Option<String> {
        self.error().map(|e| e.to_string())
    }
}

/// The arrays of a run's ticks: its table's columns, `rotation` (n, 3, 3), and with joints
/// `joints` (n, 6) and the joint table's columns (but those the first table has: `k`, `t`).
pub(crate) struct TickArrays {
    n: usize,
    table: Arrays,
    rotation: Vec<f64>,
    joints: Option<JointArrays>,
}

impl TickArrays {
    /// Drains `ticks` (about `n` of them); with `joints`, the joints too.
    ///
    /// # Errors
    /// The ticks stopped early (the library's message).
    pub(crate) fn collect<R: Row, I: Stoppable<Item = R>>(
        mut ticks: I,
        n: usize,
        joints: bool,
    ) -> Result<TickArrays, Refusal> {
        let mut a = TickArrays {
            n: 0,
            table: Arrays::new(&R::TABLE, n, &[]),
            rotation: Vec::with_capacity(9 * n),
            joints: joints.then(|| {
                (
                    Vec::with_capacity(6 * n),
                    Arrays::new(&R::JOINTS, n, R::TABLE.columns),
                )
            }),
        };
        for t in ticks.by_ref() {
            t.push(&mut a.table, &mut a.rotation, a.joints.as_mut());
            a.n += 1;
        }
        match ticks.stopped() {
            Some(e) => Err(format!("the ticks stopped: {e}")),
            None => Ok(a),
        }
    }

    /// The dict `Plan.ticks` and `Scan.ticks` return.
    pub(crate) fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        self.table.into_dict(py, &dict)?;
        dict.set_item(
            "rotation",
            PyArray1::from_vec(py, self.rotation).reshape([self.n, 3, 3])?,
        )?;
        if let Some((q, columns)) = self.joints {
            dict.set_item("joints", PyArray1::from_vec(py, q).reshape([self.n, 6])?)?;
            columns.into_dict(py, &dict)?;
        }
        Ok(dict)
    }
}
