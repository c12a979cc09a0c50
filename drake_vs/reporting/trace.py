"""A run's trace: one row per control step, written as CSV."""

import json

import numpy as np


class Trace:
    """Rows of named columns, appended one control step at a time.

    Args:
        columns: the column names, in order.
    """

    def __init__(self, columns):
        self.columns = list(columns)
        if len(set(self.columns)) != len(self.columns):
            raise ValueError("Trace columns must be unique")
        self._index = {name: i for i, name in enumerate(self.columns)}
        self._rows = []

    @staticmethod
    def FromArray(columns, data):
        """A Trace holding the rows of ``data`` (rows, len(columns))."""
        trace = Trace(columns)
        data = np.asarray(data, dtype=float)
        if data.ndim != 2 or data.shape[1] != len(trace.columns):
            raise ValueError(f"Trace data has shape {data.shape} for {len(columns)} columns")
        trace._rows = list(data)
        return trace

    def append(self, row):
        row = np.asarray(row, dtype=float)
        if row.shape != (len(self.columns),):
            raise ValueError(f"Trace row has {row.size} values for {len(self.columns)} columns")
        self._rows.append(row)

    def __len__(self):
        return len(self._rows)

    @property
    def data(self):
        """(rows, columns) array."""
        if not self._rows:
            return np.zeros((0, len(self.columns)))
        return np.vstack(self._rows)

    def __getitem__(self, names):
        """One column (a name) or several (a list of names) as an array."""
        data = self.data
        if isinstance(names, str):
            return data[:, self._index[names]]
        return data[:, [self._index[n] for n in names]]

    def columns_with_prefix(self, prefix):
        """The columns named ``prefix0``, ``prefix1``, … in order."""
        names = []
        while f"{prefix}{len(names)}" in self._index:
            names.append(f"{prefix}{len(names)}")
        return names

    def write_csv(self, path):
        # repr-precision floats, so a reader gets back exactly what was computed.
        with open(path, "w") as f:
            f.write(",".join(self.columns) + "\n")
            for row in self._rows:
                f.write(",".join(
                    str(int(v)) if name in ("k", "status", "rank") else repr(float(v))
                    for name, v in zip(self.columns, row)) + "\n")

    @staticmethod
    def read_csv(path):
        with open(path) as f:
            columns = f.readline().strip().split(",")
        trace = Trace(columns)
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        for row in data:
            trace.append(row)
        return trace


def write_summary(path, summary):
    """Writes the summary dict as JSON (non-finite floats as strings)."""
    def clean(value):
        if isinstance(value, (float, np.floating)):
            return float(value) if np.isfinite(value) else str(float(value))
        if isinstance(value, (np.integer,)):
            return int(value)
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        return value

    with open(path, "w") as f:
        json.dump(clean(summary), f, indent=2)
        f.write("\n")
