"""Reading what a run wrote."""

import csv
import math
import os


def _number(text):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def metrics(run_dir, frame=False):
    """The rows of RUN/metrics.csv as a list of dicts (numbers as int or float, empty cells as nan),
    or, with frame=True, a pandas DataFrame (pandas must be installed)."""
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no metrics.csv there; is {run_dir} a run directory (lcagent train --out)?")
    with open(path, newline="") as f:
        rows = [{k: (math.nan if v == "" else _number(v)) for k, v in row.items()} for row in csv.DictReader(f)]
    if not frame:
        return rows
    try:
        import pandas
    except ImportError as e:
        raise ImportError("metrics(..., frame=True) needs pandas (Debian: apt-get install python3-pandas)") from e
    return pandas.DataFrame(rows)
