"""Grasp stiffness matrix and grasp-quality metrics G1-G3 (paper Eqs. 21-29).

Planar model (the paper's, Fig. 1(d)): the grasp plane is x-z, rotation is about y and the
object wrench is ``(f_x, f_z, m_y)``. A contact at ``p = (x, z)`` with inward unit normal ``n``
and tangent ``t`` maps a small object displacement ``(dx, dz, dtheta)`` to the contact
deformation ``(n . d, t . d, dtheta)`` with ``d = (dx, dz) + dtheta (z, -x)``; its stiffness is
``J^T diag(K_n, K_t, K_m) J`` (Eq. 21) and the grasp stiffness is the sum over contacts (Eq. 26).

Spatial model: a soft-finger contact transmits a normal force, two tangential forces and a torque
about its normal, so each contact adds ``K_n j_n j_n^T + K_t (j_t1 j_t1^T + j_t2 j_t2^T) +
K_m j_m j_m^T`` to a 6x6 matrix over the object twist ``(v, omega)``, with ``j = (u, p x u)`` for a
force direction ``u`` and ``j_m = (0, n)``. It has no bending stiffness: the paper's planar model
gives the in-plane rotation the torsional stiffness ``K_m``, the spatial one does not.

All arrays broadcast over leading (batch) dimensions; the contact index is the last before the
coordinate axis. Positions in m, moduli in N/m and N m/rad.
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .backend import NUMPY, SCALAR


def _unit_normals(normals: np.ndarray, dim: int) -> np.ndarray:
    normals = _checks.as_array("normals", normals)
    if normals.ndim < 2 or normals.shape[-1] != dim:
        raise ValueError(f"normals must have shape (..., N, {dim}), got {normals.shape}")
    norm = np.sqrt(np.einsum("...i,...i->...", normals, normals))
    bad = np.abs(norm - 1.0) > 1e-6
    if bad.any():
        raise ValueError(f"normals must be unit vectors, got norm {_checks._first_bad(norm, bad)}")
    return normals


def _positions(positions, dim: int) -> np.ndarray:
    positions = _checks.as_array("positions", positions)
    if positions.ndim < 2 or positions.shape[-1] != dim:
        raise ValueError(f"positions must have shape (..., N, {dim}), got {positions.shape}")
    return positions


def _stiffnesses(k_n, k_t, k_m):
    return (
        _checks.non_negative("k_n", k_n),
        _checks.non_negative("k_t", k_t),
        _checks.non_negative("k_m", k_m),
    )


def planar_contact_jacobian(positions, normals) -> np.ndarray:
    """Rows ``(normal, tangential, rotation)`` mapping ``(dx, dz, dtheta)`` to deformation.

    ``positions`` and ``normals`` have shape ``(..., N, 2)`` as ``(x, z)``; returns
    ``(..., N, 3, 3)``.
    """
    p = _positions(positions, 2)
    n = _unit_normals(normals, 2)
    p, n = np.broadcast_arrays(p, n)
    x, z = p[..., 0], p[..., 1]
    nx, nz = n[..., 0], n[..., 1]
    tx, tz = -nz, nx
    zero, one = np.zeros_like(x), np.ones_like(x)
    rows = [
        [nx, nz, nx * z - nz * x],
        [tx, tz, tx * z - tz * x],
        [zero, zero, one],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def _contact_major(a: np.ndarray) -> np.ndarray:
    """Move the contact axis (last) to the front, contiguous, so per-contact rows are fast."""
    return np.ascontiguousarray(np.moveaxis(a, -1, 0))


PlanarEntries = tuple  # (k00, k01, k02, k11, k12, k22) of a symmetric 3x3 grasp stiffness


def planar_entries(contacts, xp=NUMPY) -> PlanarEntries:
    """Kernel of :func:`planar_grasp_stiffness`: the six distinct entries of K (Eqs. 21, 26).

    ``contacts`` iterates over ``(x, z, n_x, n_z, K_n, K_t, K_m)`` per contact, each a float or an
    array of the batch shape. No validation. Rows of each contact's J: ``u = (n_x, n_z, l_n)``
    for the normal and ``v = (-n_z, n_x, l_t)`` for the tangent, the rotation row ``(0, 0, 1)``.
    """
    k00 = k01 = k02 = k11 = k12 = k22 = 0.0
    for x, z, nx, nz, k_n, k_t, k_m in contacts:
        if is_zero(nz):  # a contact normal along +-x (parallel jaws): half the products vanish
            l_n, l_t = nx * z, -(nx * x)
            kn_nx, kt_nx = k_n * nx, k_t * nx
            k00 = k00 + kn_nx * nx
            k02 = k02 + kn_nx * l_n
            k11 = k11 + kt_nx * nx
            k12 = k12 + kt_nx * l_t
            k22 = k22 + k_n * l_n * l_n + k_t * l_t * l_t + k_m
            continue
        l_n = nx * z - nz * x
        l_t = -(nz * z + nx * x)
        kn_nx, kn_nz = k_n * nx, k_n * nz
        kt_nx, kt_nz = k_t * nx, k_t * nz
        k00 = k00 + kn_nx * nx + kt_nz * nz
        k01 = k01 + (kn_nx - kt_nx) * nz
        k02 = k02 + kn_nx * l_n - kt_nz * l_t
        k11 = k11 + kn_nz * nz + kt_nx * nx
        k12 = k12 + kn_nz * l_n + kt_nx * l_t
        k22 = k22 + k_n * l_n * l_n + k_t * l_t * l_t + k_m
    return k00, k01, k02, k11, k12, k22


def planar_matrix(entries: PlanarEntries) -> np.ndarray:
    """Return the (..., 3, 3) matrix of six planar entries."""
    k00, k01, k02, k11, k12, k22 = np.broadcast_arrays(
        *(np.asarray(e, dtype=float) for e in entries)
    )
    k = np.empty((*k00.shape, 3, 3))
    for (i, j), v in zip(_UPPER3, (k00, k01, k02, k11, k12, k22), strict=True):
        k[..., i, j] = k[..., j, i] = v
    return k


_UPPER3 = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def planar_grasp_stiffness(positions, normals, k_n, k_t, k_m) -> np.ndarray:
    """Planar grasp stiffness ``K = sum_j J_j^T diag(K_n, K_t, K_m)_j J_j`` (Eqs. 21, 26).

    ``positions`` and ``normals`` (inward, unit) have shape ``(..., N, 2)`` as ``(x, z)``;
    ``k_n, k_t, k_m`` have shape ``(..., N)`` (one value per contact) and broadcast with them.
    Returns shape ``(..., 3, 3)``. Same map as :func:`planar_contact_jacobian`, written out per
    entry (:func:`planar_entries`) because these batches are the hot path of the environments.
    """
    p = _positions(positions, 2)
    n = _unit_normals(normals, 2)
    k_n, k_t, k_m = _stiffnesses(k_n, k_t, k_m)
    shape = np.broadcast_shapes(p.shape[:-1], n.shape[:-1], k_n.shape, k_t.shape, k_m.shape)
    columns = (
        _contact_major(np.broadcast_to(a, shape))
        for a in (p[..., 0], p[..., 1], n[..., 0], n[..., 1], k_n, k_t, k_m)
    )
    return planar_matrix(planar_entries(zip(*columns, strict=True)))


def tangent_basis(normals) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``t1, t2`` with ``(n, t1, t2)`` right-handed and orthonormal."""
    n = _unit_normals(normals, 3)
    helper = np.where((np.abs(n[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def spatial_grasp_stiffness(positions, normals, k_n, k_t, k_m) -> np.ndarray:
    """Spatial soft-finger grasp stiffness over the object twist ``(v, omega)``, (..., 6, 6).

    ``positions`` and ``normals`` (inward, unit) have shape ``(..., N, 3)``; ``k_n, k_t, k_m``
    shape ``(..., N)``. The tangential stiffness is isotropic in the tangent plane.
    """
    p = _positions(positions, 3)
    n = _unit_normals(normals, 3)
    p, n = np.broadcast_arrays(p, n)
    k_n, k_t, k_m = _stiffnesses(k_n, k_t, k_m)
    t1, t2 = tangent_basis(n)

    def row(u):
        return np.concatenate([u, np.cross(p, u)], axis=-1)

    jm = np.concatenate([np.zeros_like(n), n], axis=-1)
    k = np.einsum("...c,...ci,...cj->...ij", k_n, row(n), row(n))
    for t in (t1, t2):
        k = k + np.einsum("...c,...ci,...cj->...ij", k_t, row(t), row(t))
    return k + np.einsum("...c,...ci,...cj->...ij", k_m, jm, jm)


def planar_pivots(entries: PlanarEntries, xp=NUMPY):
    """Pivots ``d1, d2, d3`` of the symmetric elimination ``K = L diag(d) L^T`` (3x3).

    ``det K = d1 d2 d3`` and ``det K_FF = d1 d2``. Unlike the cofactor expansion, elimination of
    a positive semi-definite matrix loses only ~eps * cond(K) in relative accuracy. A zero pivot
    of a PSD matrix comes with a zero row, hence the safe division.
    """
    k00, k01, k02, k11, k12, k22 = entries
    if xp is not SCALAR and is_zero(k01) and is_zero(k02):  # the x force decoupled
        s11, s12, s22 = k11, k12, k22
    else:
        l20 = xp.safe_divide(k02, k00)
        # parallel jaws (arrays): no coupling of the two forces, the same numbers
        if xp is not SCALAR and is_zero(k01):
            s11, s12 = k11, k12
        else:
            l10 = xp.safe_divide(k01, k00)
            s11 = k11 - k01 * l10
            s12 = k12 - k01 * l20
        s22 = k22 - k02 * l20
    if is_zero(s12):  # no coupling of the vertical force and the moment: the same numbers
        return k00, s11, s22
    return k00, s11, s22 - s12 * xp.safe_divide(s12, s11)


def planar_metrics(entries: PlanarEntries, pivots=None, xp=NUMPY):
    """Kernel of :func:`grasp_metrics` for planar K given its six entries (and pivots)."""
    k00, k01, _, k11, _, k22 = entries
    d1, d2, d3 = planar_pivots(entries, xp) if pivots is None else pivots
    g1 = xp.cbrt(xp.abs(d1 * d2 * d3))
    det_ff = xp.abs(d1 * d2)
    half_gap = 0.5 * (k00 - k11)
    # (hypot(x, 0) is |x| exactly, and an order of magnitude cheaper on arrays)
    spread = xp.abs(half_gap) if xp is not SCALAR and is_zero(k01) else xp.hypot(half_gap, k01)
    sigma_max_ff = xp.abs(0.5 * (k00 + k11)) + spread
    # det / sigma_max avoids the cancellation of (tr - sqrt(disc)) / 2 for the small one.
    sigma_min_ff = xp.safe_divide(det_ff, sigma_max_ff)
    k_mm = xp.abs(k22)
    g2 = xp.sqrt(sigma_min_ff * k_mm)
    return g1, g2, xp.divide_or_inf(xp.sqrt(det_ff), k_mm)


def is_zero(value) -> bool:
    """Return True for a plain number equal to 0 (a structural zero); arrays are never skipped."""
    return isinstance(value, int | float) and value == 0


_is_zero = is_zero  # the name before 0.2


def planar_solve(entries: PlanarEntries, *wrenches, xp=NUMPY):
    """Displacements ``K^-1 w`` (Cramer's rule) of a non-singular planar K, one per wrench.

    Returns a 3-tuple for one wrench, a list of 3-tuples for several.
    """
    k00, k01, k02, k11, k12, k22 = entries
    c00 = k11 * k22 - k12 * k12
    decoupled = xp is not SCALAR and is_zero(k01) and is_zero(k02)  # the x force alone
    c11 = k00 * k22 if decoupled else k00 * k22 - k02 * k02
    if decoupled:
        c01 = c02 = 0.0
        c12 = -(k00 * k12)
        c22 = k00 * k11
        inv_det = 1.0 / (k00 * c00)
    # parallel jaws (arrays): the products with k01 vanish, the same numbers
    elif xp is not SCALAR and is_zero(k01):
        c01 = k02 * k12
        c02 = -(k02 * k11)
        c12 = -(k00 * k12)
        c22 = k00 * k11
        inv_det = 1.0 / (k00 * c00 + k02 * c02)
    else:
        c01 = k02 * k12 - k01 * k22
        c02 = k01 * k12 - k02 * k11
        c12 = k01 * k02 - k00 * k12
        c22 = k00 * k11 - k01 * k01
        inv_det = 1.0 / (k00 * c00 + k01 * c01 + k02 * c02)
    if xp is SCALAR:  # plain floats: the explicit products are cheaper than skipping zeros
        out = [
            (
                (c00 * w0 + c01 * w1 + c02 * w2) * inv_det,
                (c01 * w0 + c11 * w1 + c12 * w2) * inv_det,
                (c02 * w0 + c12 * w1 + c22 * w2) * inv_det,
            )
            for w0, w1, w2 in wrenches
        ]
        return out[0] if len(out) == 1 else out
    adjugate = ((c00, c01, c02), (c01, c11, c12), (c02, c12, c22))
    out = []
    for w in wrenches:
        terms = [
            (col, wi * inv_det)
            for col, wi in zip(zip(*adjugate, strict=True), w, strict=True)
            if not is_zero(wi)
        ]
        if not terms:  # a zero wrench
            out.append((0, 0, 0))
            continue
        (first, first_scale), *others = terms
        rows = []
        for r in range(3):  # the first product, then the others added (no array of zeros first)
            total = first[r] * first_scale
            for col, scale in others:
                total = total + col[r] * scale
            rows.append(total)
        out.append(tuple(rows))
    return out[0] if len(out) == 1 else out


def _check_stiffness_matrix(k) -> np.ndarray:
    k = _checks.as_array("K", k)
    if k.ndim < 2 or k.shape[-2:] not in ((3, 3), (6, 6)):
        raise ValueError(
            f"K must have shape (..., 3, 3) (planar) or (..., 6, 6) (spatial), got {k.shape}"
        )
    upper = np.triu_indices(k.shape[-1], 1)
    asym = np.abs(k[..., upper[0], upper[1]] - k[..., upper[1], upper[0]]).max(axis=-1)
    scale = np.abs(k).max(axis=(-1, -2))
    bad = asym > 1e-9 * scale
    if bad.any():
        raise ValueError(
            "K must be symmetric (a grasp stiffness matrix is); largest asymmetry "
            f"{_checks._first_bad(asym, bad)}"
        )
    return k


def _require_psd(smallest: np.ndarray, k: np.ndarray) -> None:
    """Reject matrices with a clearly negative pivot or eigenvalue (beyond rounding)."""
    bad = smallest < -1e-9 * np.abs(k).max(axis=(-1, -2))
    if bad.any():
        raise ValueError(
            "K must be positive semi-definite (the stiffness of a passive grasp is); found a "
            f"negative pivot/eigenvalue {_checks._first_bad(smallest, bad)}"
        )


def _require_defined_g3(det_ff: np.ndarray, det_mm: np.ndarray) -> None:
    if ((det_ff == 0) & (det_mm == 0)).any():
        raise ValueError("G3 is undefined: both the force and the moment blocks of K are singular")


def grasp_metrics(k) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grasp-quality metrics ``(G1, G2, G3)`` of grasp stiffness matrices (Eqs. 27-29).

    ``k`` has shape ``(..., 3, 3)`` (planar: force block ``(f_x, f_z)``, moment block ``m_y``) or
    ``(..., 6, 6)`` (spatial: forces then moments) and must be symmetric positive semi-definite,
    as every grasp stiffness is, so its singular values are its eigenvalues.

    - ``G1``: geometric mean of all singular values of K (Eq. 27), ``|det K|^(1/n)``.
    - ``G2 = sqrt(sigma_min(K_FF) sigma_min(K_MM))`` (Eq. 28): the weakest force and moment
      directions.
    - ``G3``: geometric mean of the singular values of K_FF over that of K_MM (Eq. 29; the
      paper's denominator index n^F is a typo for n^M). Infinite if K_MM is singular.

    Units: G1 mixes N/m and N m/rad as the paper does; G2 is sqrt(N/m * N m/rad); G3 is
    (N/m) / (N m/rad).
    """
    k = _check_stiffness_matrix(k)
    if k.shape[-1] == 3:
        # Symmetric elimination without pivoting is stable for the positive semi-definite
        # matrices of grasps; a negative pivot reveals any other input.
        entries = tuple(k[..., i, j] for i, j in _UPPER3)
        pivots = planar_pivots(entries)
        _require_psd(np.minimum(np.minimum(pivots[0], pivots[1]), pivots[2]), k)
        _require_defined_g3(np.abs(pivots[0] * pivots[1]), np.abs(entries[5]))
        return planar_metrics(entries, pivots)
    eig = np.linalg.eigvalsh(k)
    _require_psd(eig[..., 0], k)
    g1 = np.cbrt(np.sqrt(np.abs(np.prod(eig, axis=-1))))
    s_ff = np.abs(np.linalg.eigvalsh(k[..., :3, :3]))
    s_mm = np.abs(np.linalg.eigvalsh(k[..., 3:, 3:]))
    g2 = np.sqrt(s_ff.min(axis=-1) * s_mm.min(axis=-1))
    num, den = np.cbrt(np.prod(s_ff, axis=-1)), np.cbrt(np.prod(s_mm, axis=-1))
    _require_defined_g3(num, den)
    g3 = NUMPY.divide_or_inf(num, den)
    return g1, g2, g3
