"""pyarrow as an independent reader of lieplan's Parquet files (tests/parquet.rs).

Reads a JSON request on stdin: {"cases": [{"name", "csv_dir", "parquet_dir"}]}, the same run
written once as CSV and once as Parquet. For every case it checks that
- the two folders hold the same tables (each `x.csv` has its `x.parquet` and back);
- each Parquet file has the CSV's columns, in order, and its rows;
- `k`, `section` (and `line`, `i` of triggers) are int64, `phase` a UTF-8 string whose column chunks are
  dictionary-encoded, every other column float64;
- every value equals the CSV's: ints and strings as read, floats bit for bit (the CSV's text
  parsed by Python's float(), the file's float64 as read, both viewed as int64);
- the file's key-value metadata `lieplan.summary` is the text of the folder's summary.json,
  and the Parquet run's summary.json equals the CSV run's.
Prints {"files": n, "values": m} on success; raises (exit 1) with the first difference.
"""

import csv
import json
import os
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

INTS = {"k", "section", "line", "i"}  # line and i: the C-scan's triggers
DICTIONARY = {"PLAIN_DICTIONARY", "RLE_DICTIONARY"}


def tables(folder, ext):
    return sorted(f[: -len(ext)] for f in os.listdir(folder) if f.endswith(ext))


def check_file(name, csv_path, parquet_path, summary):
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    pf = pq.ParquetFile(parquet_path)
    meta = pf.metadata
    where = f"{name}: {os.path.basename(parquet_path)}"
    assert meta.num_rows == len(body), f"{where}: {meta.num_rows} rows, the CSV has {len(body)}"
    kv = meta.metadata or {}
    assert kv.get(b"lieplan.summary") == summary, f"{where}: lieplan.summary differs from summary.json"
    schema = pf.schema_arrow
    assert schema.names == header, f"{where}: columns {schema.names}, the CSV's {header}"
    # every column chunk of phase is dictionary-encoded, a UTF-8 string
    if "phase" in header:
        j = header.index("phase")
        col = pf.schema.column(j)
        assert col.physical_type == "BYTE_ARRAY", f"{where}: phase is {col.physical_type}"
        assert str(col.logical_type) == "String", f"{where}: phase is {col.logical_type}"
        for g in range(meta.num_row_groups):
            enc = set(meta.row_group(g).column(j).encodings)
            assert enc & DICTIONARY, f"{where}: row group {g}: phase encodings {enc}"
    table = pq.read_table(parquet_path, read_dictionary=["phase"] if "phase" in header else None)
    values = 0
    for j, column in enumerate(header):
        got = table.column(j)
        text = [r[j] for r in body]
        if column in INTS:
            assert got.type == pa.int64(), f"{where}: {column} is {got.type}"
            want = np.array([int(x) for x in text], dtype=np.int64)
            have = got.to_numpy()
            bad = np.nonzero(have != want)[0]
        elif column == "phase":
            assert pa.types.is_dictionary(got.type), f"{where}: phase is {got.type}"
            assert got.type.value_type == pa.string(), f"{where}: phase values {got.type}"
            have = np.array(got.to_pylist(), dtype=object)
            want = np.array(text, dtype=object)
            bad = np.nonzero(have != want)[0]
        else:
            assert got.type == pa.float64(), f"{where}: {column} is {got.type}"
            want = np.array([float(x) for x in text], dtype=np.float64).view(np.int64)
            have = got.to_numpy().view(np.int64)
            bad = np.nonzero(have != want)[0]
        if len(bad):
            i = int(bad[0])
            raise AssertionError(
                f"{where}: {column} row {i}: parquet {table.column(j)[i]} != csv {text[i]!r}"
                f" ({len(bad)} rows differ)"
            )
        values += len(text)
    return values


def main():
    request = json.load(sys.stdin)
    files = values = 0
    for case in request["cases"]:
        name, c, p = case["name"], case["csv_dir"], case["parquet_dir"]
        stems = tables(c, ".csv")
        assert stems, f"{name}: no CSV in {c}"
        assert stems == tables(p, ".parquet"), (
            f"{name}: CSV tables {stems}, Parquet tables {tables(p, '.parquet')}"
        )
        assert not tables(p, ".csv"), f"{name}: the Parquet run wrote CSV too"
        with open(os.path.join(p, "summary.json"), "rb") as f:
            summary = f.read()
        with open(os.path.join(c, "summary.json"), "rb") as f:
            assert f.read() == summary, f"{name}: summary.json differs between the two runs"
        for stem in stems:
            values += check_file(
                name,
                os.path.join(c, stem + ".csv"),
                os.path.join(p, stem + ".parquet"),
                summary,
            )
            files += 1
    json.dump({"files": files, "values": values}, sys.stdout)


if __name__ == "__main__":
    main()
