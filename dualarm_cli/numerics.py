"""Small dense arithmetic whose last bits do not depend on the CPU.

A genetic-algorithm trial forks on any last-bit change of its inputs, and every table
downstream of a trial inherits the fork. NumPy hands ``@``, ``np.linalg.inv``/``solve``
and ``np.linalg.norm`` to OpenBLAS, whose kernel is chosen at start-up from the CPU (and
from ``OPENBLAS_CORETYPE``): Haswell and SkylakeX kernels round differently. NumPy's own
``np.exp``/``np.log``/``np.power`` take AVX-512 paths where the CPU has them. The functions
here give the same bits under every such choice:

* products and reductions go through ``np.einsum`` (NumPy's own sum-of-products loops,
  built for the wheel's baseline instruction set and never dispatched at run time) or
  elementwise operations, which IEEE 754 rounds exactly;
* inverses of rigid transforms are written in closed form, small symmetric
  positive-definite systems are solved by a Cholesky factorization in a fixed order;
* ``exp`` and ``log`` call the C library one value at a time (the same routine NumPy
  falls back to without AVX-512).

What remains machine-dependent is the C library's own choice between its FMA and
non-FMA variants of ``exp``/``log``/``sin``/``cos`` (also used by Pinocchio and MuJoCo):
machines without FMA (x86-64 before 2013) give other last bits; see docs/runs.md.
"""

from __future__ import annotations

import math

import numpy as np


def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for matrices (…, m, k) × (…, k, n), summed left to right over k."""
    return np.einsum("...ij,...jk->...ik", A, B)


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A @ x`` for a matrix (…, m, k) and a vector (…, k), summed left to right over k."""
    return np.einsum("...ij,...j->...i", A, x)


def dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``Σ x_i y_i`` over the last axis."""
    return np.einsum("...i,...i->...", x, y)


def norm(x: np.ndarray) -> float:
    """Euclidean norm of a vector: the squares summed exactly (``math.fsum``, correctly
    rounded), then a correctly rounded square root."""
    x = np.asarray(x, float).ravel()
    return math.sqrt(math.fsum((x * x).tolist()))


def inv_se3(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (…, 4, 4): ``[Rᵀ, −Rᵀ p; 0, 1]``."""
    T = np.asarray(T, float)
    R_t = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros(T.shape)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -matvec(R_t, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def solve_spd(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A⁻¹ b`` for a small symmetric positive-definite ``A`` (n, n) and ``b`` (n,).

    Cholesky ``A = L Lᵀ`` (only the lower triangle of ``A`` is read), then forward and
    back substitution, every sum taken in index order.

    Raises:
        np.linalg.LinAlgError: ``A`` is not positive definite.
    """
    A = np.asarray(A, float)
    n = len(A)
    L = [[0.0] * n for _ in range(n)]
    for j in range(n):
        s = float(A[j, j])
        for k in range(j):
            s -= L[j][k] * L[j][k]
        if not s > 0.0:
            raise np.linalg.LinAlgError("matrix is not positive definite")
        L[j][j] = math.sqrt(s)
        for i in range(j + 1, n):
            t = float(A[i, j])
            for k in range(j):
                t -= L[i][k] * L[j][k]
            L[i][j] = t / L[j][j]
    y = [0.0] * n
    for i in range(n):
        t = float(b[i])
        for k in range(i):
            t -= L[i][k] * y[k]
        y[i] = t / L[i][i]
    x = [0.0] * n
    for i in reversed(range(n)):
        t = y[i]
        for k in range(i + 1, n):
            t -= L[k][i] * x[k]
        x[i] = t / L[i][i]
    return np.array(x)


def min_norm_solve(J: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least-norm ``x`` with ``J x = b`` for a full-row-rank J (m, n), m ≤ n.

    ``Jᵀ (J Jᵀ)⁻¹ b``: the pseudo-inverse's value, through :func:`solve_spd` rather than
    LAPACK's SVD. A rank-deficient ``J`` (a singular pose) falls back to the SVD.
    """
    try:
        return matvec(J.T, solve_spd(matmul(J, J.T), b))
    except np.linalg.LinAlgError:
        return np.linalg.pinv(J) @ b


def least_squares(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``argmin ‖A x − b‖`` for a full-column-rank A (m, n), m ≥ n, by the normal
    equations ``AᵀA x = Aᵀb`` (:func:`solve_spd`); rank-deficient ``A``: LAPACK's lstsq."""
    try:
        return solve_spd(matmul(A.T, A), matvec(A.T, b))
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(A, b, rcond=None)[0]


def exp(x: np.ndarray) -> np.ndarray:
    """Elementwise ``eˣ`` through the C library (no AVX-512 path)."""
    x = np.asarray(x, float)
    return np.fromiter(map(math.exp, x.ravel().tolist()), float, x.size).reshape(x.shape)


def log(x: np.ndarray) -> np.ndarray:
    """Elementwise natural logarithm of positive values through the C library."""
    x = np.asarray(x, float)
    return np.fromiter(map(math.log, x.ravel().tolist()), float, x.size).reshape(x.shape)
