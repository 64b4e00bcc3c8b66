"""Reading tbus CSV files and comparing numbers to the CLI's."""

from __future__ import annotations

import numpy as np

# The CLI writes every number as the shortest decimal that reads back to the same
# f64, so the same code path gives the same bits; 1e-15 relative (about 4.5 ulp)
# is the bound and leaves room for nothing but that.
REL = 1e-15


def read_csv(path) -> tuple[list[str], np.ndarray]:
    """Header and numeric body of a tbus CSV (comment lines skipped; empty cells NaN)."""
    lines = [l for l in open(path, encoding="utf-8").read().splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    return header, lines[1:]


def numeric(rows: list[str], cols: list[int]) -> np.ndarray:
    out = np.empty((len(rows), len(cols)))
    for i, r in enumerate(rows):
        f = r.split(",")
        for j, c in enumerate(cols):
            out[i, j] = float(f[c]) if f[c] != "" else np.nan
    return out


def assert_same(a: np.ndarray, b: np.ndarray) -> None:
    """Equal within REL relative, NaN where the other is NaN."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    nan = np.isnan(a)
    assert np.array_equal(nan, np.isnan(b)), "NaN in different places"
    d = np.abs(a[~nan] - b[~nan])
    scale = np.maximum(np.abs(a[~nan]), np.abs(b[~nan]))
    worst = np.max(d - REL * scale, initial=-1.0)
    assert worst <= 0.0, f"differs by more than {REL} relative (worst excess {worst})"
