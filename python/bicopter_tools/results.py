"""The one reader of the project's CSV files (the simulators' logs, the gimbal rig's, the
SIL's, the campaign results) and the writer of the FMU loop's logs."""
import csv
import math

import numpy as np


def read_log(path):
    """A CSV log as a dict column name -> numpy array. Quoted headers such as "R[1,1]" are
    allowed, lines starting with `#` are comments, an empty field is NaN. A row with another
    field count or a field that is not a number is an error naming the file, line and column."""
    with open(path, newline="") as f:
        reader = csv.reader(line for line in f if not line.startswith("#"))
        try:
            header = next(reader)
        except StopIteration:
            raise SystemExit(f"{path}: empty file, no header") from None
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if len(row) != len(header):
                raise SystemExit(f"{path}:{lineno}: expected {len(header)} fields, found {len(row)}")
            try:
                rows.append([float(x) if x != "" else math.nan for x in row])
            except ValueError:
                bad = next(h for h, x in zip(header, row) if x != "" and not _is_number(x))
                raise SystemExit(f"{path}:{lineno}: column {bad}: not a number: "
                                 f"{row[header.index(bad)]!r}") from None
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return {h: data[:, i] for i, h in enumerate(header)}


def _is_number(x):
    try:
        float(x)
        return True
    except ValueError:
        return False


def read_table(path):
    """A CSV table as its header and its rows of strings (the campaign results, whose
    `error` column is text)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SystemExit(f"{path}: empty file, no header")
    return rows[0], rows[1:]


def write_csv(path, rows, header):
    """Rows under `header`; floats with repr (a shortest round trip)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([repr(float(x)) if isinstance(x, float) else x for x in r])
