"""The smallest eigenpairs of the Laplacian: L phi = lambda M phi (paper eq. 9).

Solver: scipy's ``eigsh`` in shift-invert mode (ARPACK Lanczos on
``(L - sigma M)^-1 M``, one sparse LU factorisation). Measured on this machine
against LOBPCG (sparse-LU preconditioned) and a two-level scheme (coarse
eigenvectors interpolated, then subspace iteration and Rayleigh-Ritz); the
numbers are in notes/features.md. Shift-invert Lanczos was the fastest at the
working sizes we use and exact to solver precision, so it is the one used.

:class:`SpectralBasis` is the expensive object built once (Laplacian plus
eigenpairs) that serves HKS, features and any later use.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import ArpackNoConvergence, eigsh
from threadpoolctl import threadpool_limits

from .errors import InputError, PcsegError
from .laplacian import laplacian

__all__ = ["SpectralBasis", "eigenpairs", "DEFAULT_N_EIGS"]

log = logging.getLogger(__name__)

#: default number of eigenpairs (see notes/features.md for the choice).
DEFAULT_N_EIGS = 100


def eigenpairs(
    L: sparse.spmatrix,
    M: sparse.spmatrix,
    n_eigs: int = DEFAULT_N_EIGS,
    *,
    tol: float = 1e-6,
    blas_threads: int | None = 1,
    diagnostics: dict | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Smallest eigenpairs of the generalised problem ``L phi = lambda M phi``.

    Parameters
    ----------
    L : (n, n) sparse float
        Symmetric positive semi-definite stiffness matrix.
    M : (n, n) sparse float
        Diagonal positive mass matrix.
    n_eigs : int
        Number of eigenpairs (at most n - 1).
    tol : float
        ARPACK relative tolerance.
    blas_threads : int or None
        BLAS threads while ARPACK runs (None: leave as is). ARPACK's
        level-2 BLAS gains nothing from threads, and on a busy 2-core machine
        OpenBLAS's spinning threads made it 7-15x slower (measured).
    diagnostics : dict, optional
        Receives the solver used and any fallback taken.

    Returns
    -------
    evals : (k,) float
        Ascending, >= 0 (round-off below zero is clipped); in 1/unit^2.
    evecs : (n, k) float
        M-orthonormal (``evecs.T @ M @ evecs = I``); the sign of each is fixed
        so that its largest-magnitude entry is positive.

    Raises
    ------
    InputError
        Mismatched shapes or ``n_eigs`` out of range.
    PcsegError
        The solver failed even after its fallback.
    """
    n = L.shape[0]
    if L.shape != (n, n) or M.shape != (n, n):
        raise InputError(
            f"L and M should be square of one size, shapes are {L.shape} and {M.shape}"
        )
    k = int(n_eigs)
    if not 1 <= k < n - 1:
        raise InputError(f"n_eigs should be between 1 and {n - 2} for {n} points, got {n_eigs}")
    diag = {} if diagnostics is None else diagnostics
    L = sparse.csc_matrix(L)
    M = sparse.csc_matrix(M)
    # shift slightly below zero: L - sigma M is then positive definite and
    # the constant mode (lambda = 0) is found like the others.
    scale = float(L.diagonal().mean() / M.diagonal().mean())
    sigma = -1e-6 * scale
    diag["solver"] = "eigsh_shift_invert"
    with threadpool_limits(limits=blas_threads, user_api="blas"):
        try:
            evals, evecs = eigsh(L, k=k, M=M, sigma=sigma, which="LM", tol=tol)
        except (ArpackNoConvergence, RuntimeError) as exc:
            log.warning("eigsh did not converge (%s); retrying with a larger Krylov space", exc)
            diag["fallback"] = f"eigsh retry with ncv={min(n - 1, 4 * k + 1)} after: {exc}"
            try:
                evals, evecs = eigsh(
                    L,
                    k=k,
                    M=M,
                    sigma=sigma,
                    which="LM",
                    tol=tol,
                    ncv=min(n - 1, 4 * k + 1),
                    maxiter=n * 20,
                )
            except (ArpackNoConvergence, RuntimeError) as exc2:  # pragma: no cover - rare
                raise PcsegError(f"eigensolver failed on a {n}-point Laplacian: {exc2}") from exc2
    order = np.argsort(evals)
    evals = np.maximum(evals[order], 0.0)
    evecs = evecs[:, order]
    big = np.argmax(np.abs(evecs), axis=0)
    signs = np.sign(evecs[big, np.arange(k)])
    signs[signs == 0] = 1.0
    evecs = evecs * signs
    if not np.all(np.isfinite(evals)) or not np.all(np.isfinite(evecs)):
        raise PcsegError("eigensolver returned non-finite values")
    return evals, evecs


@dataclass
class SpectralBasis:
    """Laplacian and its smallest eigenpairs, built once.

    Attributes
    ----------
    L : (w, w) sparse float
        Weak Laplacian.
    M : (w, w) sparse float
        Diagonal mass matrix (areas, unit^2).
    evals : (k,) float
        Ascending eigenvalues (1/unit^2).
    evecs : (w, k) float
        M-orthonormal eigenvectors.
    diagnostics : dict
        Solver, timings, number of near-zero eigenvalues (connected pieces).
    """

    L: sparse.csr_matrix
    M: sparse.csr_matrix
    evals: np.ndarray
    evecs: np.ndarray
    diagnostics: dict = field(default_factory=dict)

    @property
    def mass(self) -> np.ndarray:
        """(w,) float: the area each point stands for."""
        return self.M.diagonal()

    @property
    def area(self) -> float:
        """Total area of the surface (unit^2)."""
        return float(self.M.diagonal().sum())

    @property
    def n_components(self) -> int:
        """Number of (numerically) zero eigenvalues: connected pieces of the surface."""
        return int(np.sum(self.evals < 1e-6 * max(self.evals[-1], 1e-300)))

    @classmethod
    def from_points(
        cls,
        points: np.ndarray,
        faces: np.ndarray | None = None,
        n_eigs: int = DEFAULT_N_EIGS,
        **laplacian_kwargs,
    ) -> "SpectralBasis":
        """Build the Laplacian of ``points`` (and ``faces``) and its eigenpairs.

        Parameters
        ----------
        points : (w, 3) float
            Working points, finite and distinct.
        faces : (m, 3) int, optional
            Triangles over ``points``.
        n_eigs : int
            Number of eigenpairs; reduced to w - 2 for tiny inputs.
        **laplacian_kwargs
            Passed to :func:`pcseg.laplacian.laplacian`.

        Returns
        -------
        SpectralBasis
        """
        import time

        t0 = time.perf_counter()
        L, M = laplacian(points, faces, **laplacian_kwargs)
        t1 = time.perf_counter()
        diag: dict = {}
        k = int(min(n_eigs, L.shape[0] - 2))
        evals, evecs = eigenpairs(L, M, k, diagnostics=diag)
        t2 = time.perf_counter()
        diag.update(laplacian_s=t1 - t0, eigs_s=t2 - t1, n_eigs=k, n_points=int(L.shape[0]))
        basis = cls(L=L, M=M, evals=evals, evecs=evecs, diagnostics=diag)
        diag["n_zero_eigenvalues"] = basis.n_components
        if basis.n_components > 1:
            log.info(
                "the surface has %d near-zero eigenvalues (separate pieces)", basis.n_components
            )
        return basis
