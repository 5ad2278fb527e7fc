"""Two properties of the existing primitives and operators of shadertoy_local/shaders/sdf/, checked on their float64
twins
(shadertoy_local.sdf) with the cases of test_sdf_library.CASES.

1. Exact ones have a unit gradient: |grad f| by central differences (h = 1e-6) is within GRAD_TOL of 1 at random
   points away from the medial axis and other kinks. Kinks are left out by measuring with h and with 10h and keeping
   the points where the two agree (a kink between the taps of one stencil and not the other shows as a difference).
   sdEllipsoid, a bound, fails the same measurement: the test can tell.
2. The bounds (sdTriPrism, sdOctahedronBound) and the operators are 1-Lipschitz by random pairs:
   |f(a) - f(b)| <= |a - b| * (1 + LIP_SLACK); the exact ones are checked the same way. The operators are applied to
   two exact primitives, and also checked on the distances themselves: |op(a) - op(b)| <= max(|da1|, |da2|).
   sdEllipsoid is 1-Lipschitz only in a shell just outside its surface (ELLIPSOID_SHELL); farther out its gradient
   grows past 1 (ELLIPSOID_FAR records the measured constant). It stays below the true distance (test_sdf_library),
   which is what plain sphere tracing needs, but not what over-relaxation's overlap check assumes.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_sdf_library import CASES, twin

import shadertoy_local.sdf as sdf

# Thresholds, in one place, with the values measured next to them.
GRAD_H = 1e-6
GRAD_TOL = 1e-3  # | |grad f| - 1 | at smooth points of the exact twins; measured worst 2.6e-9 (sdBoxFrame)
AGREE = 1e-6  # |grad| with h and with 10h agree this well at smooth points (their truncation error is ~1e-9)
KEPT = 0.9  # at least this fraction of the points is smooth (measured: at most 1 of 20,000 left out)
LIP_SLACK = 1e-9  # measured: at most 0.99999 in space, exactly 1.0 on the operators' distances
ELLIPSOID_SHELL = 0.15  # sdEllipsoid(r = (1, 0.5, 0.3)) is 1-Lipschitz where 0 <= f <= this (|grad f| <= 1 up to 0.2)
ELLIPSOID_FAR = 1.7  # but not farther out: measured ratio 1.661 over [-2, 2]^3 (|grad f| 1.34 at f = 0.5, 1.8 at 1)

EXACT = [c for c in CASES if c[3] in ("exact", "surface", "2d")]
OPS = [c for c in CASES if c[3] == "op"]
BOUNDS = [c for c in CASES if c[3] == "bound"]


def grad_norm(f, p: np.ndarray, h: float) -> np.ndarray:
    """|grad f| at p by central differences with step h."""
    g = np.empty_like(p)
    for i in range(p.shape[1]):
        e = np.zeros(p.shape[1])
        e[i] = h
        g[:, i] = (f(p + e) - f(p - e)) / (2.0 * h)
    return np.linalg.norm(g, axis=1)


def smooth_gradients(f, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(|grad f| at the smooth points, which of the n random points in [-1.6, 1.6]^3 are smooth)."""
    p = np.random.default_rng(seed).uniform(-1.6, 1.6, (n, 3))
    g = grad_norm(f, p, GRAD_H)
    smooth = np.abs(g - grad_norm(f, p, 10.0 * GRAD_H)) < AGREE
    return g[smooth], smooth


@pytest.mark.parametrize("case", EXACT, ids=[c[0] for c in EXACT])
def test_exact_twins_have_unit_gradient(case):
    label, name, args, kind = case

    def f(x: np.ndarray) -> np.ndarray:
        return twin(name, args, kind, x)

    g, smooth = smooth_gradients(f, 20000, sum(map(ord, label)))
    worst = float(np.max(np.abs(g - 1.0)))
    print(f"{label}: max | |grad f| - 1 | = {worst:.2g}; {np.sum(~smooth)} of {len(smooth)} points left out as kinks")
    assert smooth.mean() >= KEPT, f"{label}: only {smooth.mean():.1%} of the points are smooth"
    assert worst <= GRAD_TOL, f"{label}: |grad f| is {worst:.3g} away from 1 at a smooth point"


def test_unit_gradient_test_tells_a_bound():
    """The ellipsoid's bound is not a distance: the same measurement finds |grad f| far from 1 (0.59 to 3.99 here)."""
    g, smooth = smooth_gradients(lambda x: sdf.sdEllipsoid(x, (1.0, 0.5, 0.3)), 4000, 1)
    assert smooth.mean() >= KEPT and np.max(np.abs(g - 1.0)) > 0.2


def random_pairs(n: int, rng, lo: float = -2.0, hi: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of points in [lo, hi]^3 with |a - b| log-uniform in 1e-4..2."""
    a = rng.uniform(lo, hi, (n, 3))
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    return a, a + u * np.exp(rng.uniform(np.log(1e-4), np.log(2.0), n))[:, None]


def lipschitz_ratio(f, a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(f(a) - f(b)) / np.linalg.norm(a - b, axis=1)))


def _operand_sphere(x: np.ndarray) -> np.ndarray:
    return sdf.sdSphere(x - np.array([0.5, 0.2, -0.1]), 0.7)


def _operand_box(x: np.ndarray) -> np.ndarray:
    return sdf.sdBox(x, (0.6, 0.4, 0.5))


@pytest.mark.parametrize("case", BOUNDS + EXACT + OPS, ids=[c[0] for c in BOUNDS + EXACT + OPS])
def test_1_lipschitz_by_random_pairs(case):
    label, name, args, kind = case
    rng = np.random.default_rng(sum(map(ord, label)) + 1)
    a, b = random_pairs(100000, rng)
    limit = 1.0
    if kind == "op":
        op = getattr(sdf, name)

        def f(x: np.ndarray) -> np.ndarray:
            return op(_operand_sphere(x), _operand_box(x), *args)
    else:
        def f(x: np.ndarray) -> np.ndarray:
            return twin(name, args, kind, x)

    if name == "sdEllipsoid":  # a bound outside only: keep the pairs whose whole segment is outside
        a, b = segments_where(f, a, b, 0.0, np.inf)
        limit = ELLIPSOID_FAR
    ratio = lipschitz_ratio(f, a, b)
    print(f"{label}: largest |f(a) - f(b)| / |a - b| = {ratio:.12f} over {len(a)} pairs")
    assert ratio <= limit + LIP_SLACK, f"{label}: |f(a) - f(b)| / |a - b| reaches {ratio!r}"


def segments_where(f, a: np.ndarray, b: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The pairs whose segment a-b stays where lo <= f <= hi (checked at 9 points along it)."""
    keep = np.all([(lo <= v) & (v <= hi) for v in (f(a + t * (b - a)) for t in np.linspace(0.0, 1.0, 9))], axis=0)
    return a[keep], b[keep]


def test_ellipsoid_is_1_lipschitz_near_its_surface():
    """sdEllipsoid is 1-Lipschitz only in a shell outside its surface (see ELLIPSOID_FAR for farther out)."""
    rng = np.random.default_rng(11)
    a = rng.uniform(-1.2, 1.2, (400000, 3))
    u = rng.normal(size=a.shape)
    b = a + u / np.linalg.norm(u, axis=1)[:, None] * np.exp(rng.uniform(np.log(1e-4), np.log(0.1), len(a)))[:, None]

    def f(x: np.ndarray) -> np.ndarray:
        return sdf.sdEllipsoid(x, (1.0, 0.5, 0.3))

    a, b = segments_where(f, a, b, 0.0, ELLIPSOID_SHELL)
    ratio = lipschitz_ratio(f, a, b)
    print(f"sdEllipsoid within {ELLIPSOID_SHELL} outside: ratio {ratio:.12f} over {len(a)} pairs")
    assert len(a) > 10000 and ratio <= 1.0 + LIP_SLACK


@pytest.mark.parametrize("case", OPS, ids=[c[0] for c in OPS])
def test_operators_are_1_lipschitz_in_their_distances(case):
    """|op(d1, d2) - op(e1, e2)| <= max(|d1 - e1|, |d2 - e2|), so op of 1-Lipschitz fields is 1-Lipschitz."""
    label, name, args, _kind = case
    op = getattr(sdf, name)
    rng = np.random.default_rng(5)
    d = rng.uniform(-2.0, 2.0, (2, 100000))
    e = d + rng.normal(size=(2, 100000)) * np.exp(rng.uniform(np.log(1e-4), 0.0, 100000))
    change = np.max(np.abs(d - e), axis=0)
    ratio = float(np.max(np.abs(op(d[0], d[1], *args) - op(e[0], e[1], *args)) / change))
    print(f"{label}: largest |op(d) - op(e)| / max|d - e| = {ratio:.12f}")
    assert ratio <= 1.0 + LIP_SLACK, f"{label}: {ratio!r}"
