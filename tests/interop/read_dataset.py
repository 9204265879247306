"""Reads a dexgrasp dataset with pyarrow, pandas and polars, as they are.

Usage: read_dataset.py DATASET.parquet ROWS

Checks that each reader sees ROWS rows and the same columns, that the joint
vectors have the length of the joint names in the file's metadata, and that
the three readers agree on a few values. Exits non-zero with a message on any
mismatch.
"""
import json
import sys

import pandas
import polars
import pyarrow.parquet as pq


def fail(message: str) -> None:
    sys.exit(f"read_dataset.py: {message}")


def main() -> None:
    path, rows = sys.argv[1], int(sys.argv[2])
    table = pq.read_table(path)
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    hand = meta.get("dexgrasp.joints.hand", "").split(",")
    manifest = json.loads(meta["dexgrasp.dataset"])
    if manifest["format"] != "dexgrasp-dataset":
        fail(f"metadata format {manifest['format']}")
    frame = pandas.read_parquet(path)
    lazy = polars.read_parquet(path)
    for name, n in [("pyarrow", table.num_rows), ("pandas", len(frame)), ("polars", lazy.height)]:
        if n != rows:
            fail(f"{name} reads {n} rows, not {rows}")
    if list(frame.columns) != table.column_names or lazy.columns != table.column_names:
        fail("the readers see different columns")
    for column in ["grasp", "pregrasp", "squeeze"]:
        lengths = {len(v) for v in frame[column]}
        if lengths != {len(hand)}:
            fail(f"{column} has lengths {lengths}, the metadata names {len(hand)} hand joints")
    if list(frame["unit"]) != list(range(rows)):
        fail("rows are not ordered by unit")
    if list(lazy["success"]) != list(frame["success"]):
        fail("polars and pandas disagree on `success`")
    if len(frame["palm_pose"][0]) != 7:
        fail("palm_pose is not 7 numbers")
    print(f"{rows} rows, {len(table.column_names)} columns, {int(frame['success'].sum())} valid")


if __name__ == "__main__":
    main()
