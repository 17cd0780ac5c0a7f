"""Exact reduction of a linear program by the coarsest equitable partition of its matrix.

For min c.x s.t. A x <= b, x >= 0, colour refinement of the weighted bipartite graph of
columns and rows (an edge per non-zero coefficient, coloured by its value; rows start
coloured by b, columns alike since c is uniform here) ends in an equitable partition:
for every row class R and column class C, the sum of A over C is the same from every row of
R, and the sum over R the same from every column of C. Averaging any feasible x over the
column classes then keeps it feasible at the same cost (Grohe, Kersting, Mladenov & Selman,
"Dimension reduction via colour refinement", 2014), so one variable per column class and
one row per row class have the same optimum. Symmetric copies in the LP (the tables of
Lack, whose operator-counting LP has 2,120 columns at 8 tables) collapse into one class each.

`reduce_lp` is tested against the unreduced LP on random symmetric LPs and, through
opcount.py, on the planner's LPs (OperatorCounting.reference_value solves them unreduced).
"""

from __future__ import annotations

import numpy as np


def _labels(table: np.ndarray) -> tuple[np.ndarray, int]:
    """Equal rows of an integer table get equal labels 0..n-1 (exact: a lexicographic sort)."""
    if table.shape[0] == 0:
        return np.zeros(0, dtype=np.int64), 0
    order = np.lexsort(table.T[::-1])
    srt = table[order]
    change = np.empty(len(order), dtype=np.int64)
    change[0] = 0
    change[1:] = np.any(srt[1:] != srt[:-1], axis=1)
    labels = np.empty(len(order), dtype=np.int64)
    labels[order] = np.cumsum(change)
    return labels, int(labels.max()) + 1


def _stable_classes(rows, cols, codes, row_c, n_rows: int, n_cols: int, n_codes: int):
    """Colour refinement of the LP's weighted bipartite graph (columns and rows, an edge per
    non-zero coefficient, its value as the edge colour) from the rows' initial colours: the
    coarsest equitable partition refining them, as (column classes, row classes, counts).
    A column's signature is its colour and its edges' (edge colour, row colour) sorted (a
    column has few edges); a row's, its colour and its edge counts per (edge colour, column
    colour) (rows can have many edges, but there are few column colours)."""
    col_c = np.zeros(n_cols, dtype=np.int64)
    n_col, n_row = 1, int(row_c.max()) + 1 if n_rows else 0
    by_col = np.argsort(cols, kind="stable")
    deg = np.bincount(cols, minlength=n_cols)
    start = np.zeros(n_cols + 1, dtype=np.int64)
    np.cumsum(deg, out=start[1:])
    pos = np.arange(len(cols)) - start[cols[by_col]]
    width = int(deg.max()) if len(deg) else 0
    while True:
        keys = row_c[rows] * n_codes + codes
        kc = keys[by_col]
        order = np.lexsort((kc, cols[by_col]))  # within each column, its keys sorted
        padded = np.full((n_cols, width + 1), -1, dtype=np.int64)
        padded[:, 0] = col_c
        padded[cols[by_col], pos + 1] = kc[order]
        new_col, nc = _labels(padded)
        keys = new_col[cols] * n_codes + codes
        span = nc * n_codes
        counts = np.bincount(rows * span + keys, minlength=n_rows * span).reshape(n_rows, span)
        new_row, nr = _labels(np.column_stack((row_c, counts)))
        if nc == n_col and nr == n_row:
            return new_col, new_row, nc, nr
        col_c, row_c, n_col, n_row = new_col, new_row, nc, nr


def reduce_lp(rows, cols, vals, b, n_rows: int, n_cols: int):
    """min 1.x s.t. A x <= b, x >= 0, reduced by an equitable partition of its columns and rows
    (Grohe, Kersting, Mladenov, Selman 2014): averaging any feasible x over the column classes
    keeps it feasible with the same cost (the row sums over each column class are constant on
    each row class, and b is too), so one variable per column class and one row per row class
    give the same optimum. Returns (A', b', cost') of the reduced LP (cost': class sizes)."""
    code_vals, codes = np.unique(vals, return_inverse=True)
    codes = codes.reshape(-1)
    _, row0 = np.unique(b, return_inverse=True)
    col_cls, row_cls, n_c, n_r = _stable_classes(rows, cols, codes, row0.reshape(-1), n_rows, n_cols,
                                                 len(code_vals))
    col_size = np.bincount(col_cls, minlength=n_c).astype(float)
    row_size = np.bincount(row_cls, minlength=n_r).astype(float)
    red = np.zeros((n_r, n_c))
    np.add.at(red, (row_cls[rows], col_cls[cols]), vals)
    red /= row_size[:, None]  # the sum over a column class seen from one row of the class
    b_red = np.zeros(n_r)
    b_red[row_cls] = b
    return red, b_red, col_size
