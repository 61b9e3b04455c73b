"""The regression statistics of the PCA baselines read off the statistics of the contexts.

PCA&QR and PCA&BLR regress the reward on x = [1; Wᵀ(ψc − μ)], the first n principal coordinates of
the context features. x is linear in ψc: with the constant feature c (ψc[c] = 1 on every visit),
x = L ψc, where L's row 0 is e_c and its rows 1..n are [Wᵀ on the other columns, −μᵀW at c]. The
design z of a regression on x is therefore a linear map of the design of the same regression on ψc,
z_x = T z_ψ, and so are its statistics: G_x = T G_ψ Tᵀ and b_x = T b_ψ (N and Σr² unchanged). For
the quadratic design (docs/design/lga_batch.md §4; z_ij = s_ij φiφj with s_ii = 1 and s_ij = 2
for i < j, off the diagonal):

- x_i x_j = Σ_kl L_ik L_jl ψ_k ψ_l, so T's row of the context pair (i, j) holds
  s_ij·(L_ik L_jl + L_il L_jk)/2 at the ψ pair (k, l), k < l, and s_ij·L_ik L_jk at (k, k);
- 2 x_i [a] = Σ_k L_ik · 2 ψ_k [a]: the context–article part is L within each article;
- the article part [a] is unchanged.

With one article per visit (one-hot actions) the statistics of different articles' context–article
features never meet: G's context–article block is block-diagonal across articles, so T G Tᵀ needs
one product of a few hundred rows with G's context-pair rows and small products per article. For a
full day that is ≈ 40 Gflop of GEMM (≈ 0.5 s on two cores) instead of a pass over the events that projects every visit
and adds its 253-wide z_x zᵀ_x (≈ 100 Gflop of rank-1 updates): equal in exact arithmetic, different
in rounding. The bilinear design (z = x ⊗ e_a) needs only the per-article blocks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ProjectedStatistics", "pca_map", "project_statistics"]


@dataclass(frozen=True)
class ProjectedStatistics:
    """Regression statistics of a design on k context features and m articles (one-hot), in the
    layout of :class:`lga_cpp.RewardStatistics` (``cc_index``, ``ca_index``, ``aa_index``,
    ``gram``, ``moment``, ``n_events``), as :func:`project_statistics` gives them."""

    design: str  # "quadratic" or "bilinear"
    n_context_features: int
    n_action_features: int
    gram: np.ndarray
    moment: np.ndarray
    n_events: int

    def cc_index(self, i: int, j: int) -> int:
        k = self.n_context_features
        return i * k - i * (i - 1) // 2 + (j - i)

    def ca_offset(self) -> int:
        k = self.n_context_features
        return k * (k + 1) // 2 if self.design == "quadratic" else 0

    def ca_index(self, i: int, a: int) -> int:
        return self.ca_offset() + i * self.n_action_features + a

    def aa_index(self, a: int, b: int) -> int:
        if a != b:
            raise ValueError(f"one-hot actions have only diagonal article parameters, got ({a}, {b})")
        return self.ca_offset() + self.n_context_features * self.n_action_features + a


def pca_map(axes: np.ndarray, mean: np.ndarray, rest: np.ndarray, constant: int, p: int) -> np.ndarray:
    """L ((1 + n) × p): x = [1; Wᵀ(ψc[rest] − μ)] = L ψc for every ψc whose column `constant` is 1."""
    n = axes.shape[1]
    L = np.zeros((n + 1, p))
    L[0, constant] = 1.0
    L[1:, rest] = axes.T
    L[1:, constant] = -(mean @ axes)
    return L


def _pair_map(L: np.ndarray) -> np.ndarray:
    """T's context-pair rows: (k(k+1)/2) × (p(p+1)/2), both pair sets upper-triangular, row-major."""
    k, p = L.shape
    LL = np.einsum("ik,jl->ijkl", L, L)
    M = 0.5 * (LL + LL.transpose(0, 1, 3, 2))  # M_ij[k, l] = (L_ik L_jl + L_il L_jk) / 2
    ix, jx = np.triu_indices(k)
    kp, lp = np.triu_indices(p)
    T = M[ix, jx][:, kp, lp]
    T[ix != jx] *= 2.0  # s_ij
    return T


def project_statistics(stats, L: np.ndarray, design: str) -> ProjectedStatistics:
    """The statistics of the `design` ("quadratic" or "bilinear") regression on x = L ψc, from
    statistics of ψc with one-hot actions: quadratic ones (either design) or bilinear ones (the
    bilinear design only). See the module docstring; the GEMMs run on every BLAS thread allowed."""
    if design not in ("quadratic", "bilinear"):
        raise ValueError(f"design must be 'quadratic' or 'bilinear', got {design!r}")
    if not stats.one_hot_actions:
        raise ValueError("project_statistics needs statistics of one-hot actions (one article per visit)")
    p, m = int(stats.n_context_features), int(stats.n_action_features)
    L = np.asarray(L, dtype=np.float64)
    if L.ndim != 2 or L.shape[1] != p:
        raise ValueError(f"L must have {p} columns (the statistics' context features), got shape {L.shape}")
    source = str(stats.design)
    if source == "bilinear" and design == "quadratic":
        raise ValueError("the quadratic design's statistics need quadratic statistics of ψc, got bilinear ones")
    G, b = np.asarray(stats.gram), np.asarray(stats.moment)
    k = L.shape[0]
    off = p * (p + 1) // 2 if source == "quadratic" else 0  # the ψ context-article block [off, off + p·m)
    # the bilinear z = ψc ⊗ e_a is the quadratic context-article z over 2 (bilinear_part)
    scale_g, scale_b = (0.25, 0.5) if (source == "quadratic" and design == "bilinear") else (1.0, 1.0)
    pk = k * (k + 1) // 2 if design == "quadratic" else 0
    qx = pk + k * m + (m if design == "quadratic" else 0)
    Gx, bx = np.zeros((qx, qx)), np.zeros(qx)
    ca_psi = off + np.arange(p)[:, None] * m  # + a: the ψ context-article indices of article a
    ca_x = pk + np.arange(k) * m  # + a
    bx[pk : pk + k * m] = scale_b * (L @ b[off : off + p * m].reshape(p, m)).ravel()
    for a in range(m):
        ia, ja = ca_psi[:, 0] + a, ca_x + a
        Gx[np.ix_(ja, ja)] = scale_g * (L @ G[np.ix_(ia, ia)] @ L.T)
        if design == "quadratic":
            aa_psi, aa_x = off + p * m + a, pk + k * m + a
            col = L @ G[ia, aa_psi]
            Gx[ja, aa_x] = col
            Gx[aa_x, ja] = col
            Gx[aa_x, aa_x] = G[aa_psi, aa_psi]
    if design == "quadratic":
        aa_x = pk + k * m + np.arange(m)
        bx[aa_x] = b[off + p * m + np.arange(m)]
        T = _pair_map(L)
        Y = T @ G[:off, :]  # (k(k+1)/2) × q: T applied to G's context-pair rows, one GEMM
        Gx[:pk, :pk] = Y[:, :off] @ T.T
        cross = np.matmul(L, Y[:, off : off + p * m].reshape(pk, p, m)).reshape(pk, k * m)  # L per article
        Gx[:pk, pk : pk + k * m] = cross
        Gx[pk : pk + k * m, :pk] = cross.T
        Gx[:pk, aa_x] = Y[:, off + p * m :]
        Gx[aa_x, :pk] = Y[:, off + p * m :].T
        bx[:pk] = T @ b[:off]
    return ProjectedStatistics(design, k, m, Gx, bx, int(stats.n_events))
