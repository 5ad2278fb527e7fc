"""Which argument values a scene object's primitive accepts: the domain each GLSL file under
shadertoy_local/shaders/sdf/ states in its header (or needs so that it divides by no zero and takes no square
root of a negative number). Outside it a primitive draws nothing (a negative radius), the wrong shape (a rounding
larger than the box), or NaN (a cut above the sphere), with no word from the compiler; the scene loader refuses such
values, naming the rule, and the panel's drags stop at a rule's lower bound.

A rule applies to every overload that has all the parameters it names (sdCappedCone's h applies to its
(h, r1, r2) form only).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from shadertoy_local.scene.settings import Limit

Args = dict[str, Any]   # parameter name -> float, or tuple of floats for a vector


@dataclass(frozen=True)
class ArgRule:
    text: str                          # the rule as an error message states it, e.g. "r <= min(b)"
    names: tuple[str, ...]             # the parameters it reads
    holds: Callable[[Args], bool]
    limit: Limit | None = None         # for a rule on one parameter's lower bound: that bound (every component)


def _components(value: Any) -> Sequence[float]:
    return value if isinstance(value, tuple) else (value,)


def at_least(name: str, bound: float = 0.0) -> ArgRule:
    """name >= bound (every component of a vector)."""
    return ArgRule(f"{name} >= {bound:g}", (name,), lambda a: all(c >= bound for c in _components(a[name])),
                   Limit(bound))


def above(name: str, bound: float = 0.0) -> ArgRule:
    """name > bound (every component of a vector)."""
    return ArgRule(f"{name} > {bound:g}", (name,), lambda a: all(c > bound for c in _components(a[name])),
                   Limit(bound, open=True))


def rule(text: str, names: tuple[str, ...], holds: Callable[[Args], bool]) -> ArgRule:
    """A rule between parameters (or on one component)."""
    return ArgRule(text, names, holds)


# Per primitive (GLSL name), its rules; a primitive that is not listed takes any finite values.
ARG_RULES: dict[str, tuple[ArgRule, ...]] = {
    "sdSphere": (at_least("s"),),
    "sdBox": (at_least("b"),),
    "sdBoxFrame": (at_least("b"), at_least("e")),
    "sdRoundBox": (at_least("b"), at_least("r"), rule("r <= min(b)", ("b", "r"), lambda a: a["r"] <= min(a["b"]))),
    "sdCappedCone": (above("h"), at_least("r1"), at_least("r2"), at_least("ra"), at_least("rb"),
                     rule("a != b", ("a", "b"), lambda a: a["a"] != a["b"])),
    "sdCappedCylinder": (at_least("h"), at_least("r"), rule("a != b", ("a", "b"), lambda a: a["a"] != a["b"])),
    "sdCappedTorus": (at_least("ra"), at_least("rb")),
    "sdCapsule": (at_least("r"),),
    "sdCone": (at_least("h"), rule("c.y > 0 (c = (sin, cos) of the half angle)", ("c",), lambda a: a["c"][1] > 0)),
    "sdCutHollowSphere": (at_least("r"), at_least("t"), rule("-r < h < r", ("r", "h"),
                                                             lambda a: abs(a["h"]) < a["r"])),
    "sdCutSphere": (at_least("r"), rule("-r < h < r", ("r", "h"), lambda a: abs(a["h"]) < a["r"])),
    "sdCylinder": (rule("c.z >= 0 (the radius)", ("c",), lambda a: a["c"][2] >= 0),),
    "sdDeathStar": (at_least("ra"), at_least("rb"),
                    rule("|ra - rb| < d < ra + rb (the spheres cross)", ("ra", "rb", "d"),
                         lambda a: abs(a["ra"] - a["rb"]) < a["d"] < a["ra"] + a["rb"])),
    "sdEllipsoid": (above("r"),),
    "sdHexPrism": (at_least("h"),),
    "sdLink": (at_least("le"), at_least("r1"), at_least("r2")),
    "sdOctahedron": (at_least("s"),),
    "sdOctahedronBound": (at_least("s"),),
    "sdPlane": (rule("n != 0 (the plane's normal)", ("n",), lambda a: any(c != 0 for c in a["n"])),),
    "sdPyramid": (above("h"),),
    "sdRhombus": (at_least("la"), at_least("lb"), at_least("h"), at_least("ra"),
                  rule("la + lb > 0", ("la", "lb"), lambda a: a["la"] + a["lb"] > 0)),
    "sdRoundCone": (at_least("r1"), at_least("r2"), above("h"),
                    rule("|r1 - r2| < h", ("r1", "r2", "h"), lambda a: abs(a["r1"] - a["r2"]) < a["h"]),
                    rule("|r1 - r2| < |b - a|", ("a", "b", "r1", "r2"),
                         lambda a: abs(a["r1"] - a["r2"]) < math.dist(a["a"], a["b"]))),
    "sdRoundedCylinder": (at_least("ra"), at_least("rb"), at_least("h"),
                          rule("rb <= 2 ra", ("ra", "rb"), lambda a: a["rb"] <= 2.0 * a["ra"])),
    "sdSolidAngle": (at_least("ra"),),
    "sdTorus": (at_least("t"),),
    "sdTriPrism": (at_least("h"),),
    "sdVerticalCapsule": (at_least("h"), at_least("r")),
    "sdVesicaSegment": (above("w"), rule("w <= |b - a| / 2", ("a", "b", "w"),
                                         lambda a: a["w"] <= 0.5 * math.dist(a["a"], a["b"]))),
}


def by_name(params: Sequence[tuple[str, str]], args: Sequence[Any]) -> Args:
    """An overload's argument values by parameter name (params: its (GLSL type, name) pairs), vectors as tuples."""
    return {name: tuple(a) if isinstance(a, (list, tuple)) else a for (_, name), a in zip(params, args, strict=True)}


def rules_for(primitive: str, params: Sequence[str]) -> tuple[ArgRule, ...]:
    """The rules of `primitive` that apply to an overload with these parameter names."""
    return tuple(r for r in ARG_RULES.get(primitive, ()) if set(r.names) <= set(params))


def broken_rule(primitive: str, args: Args) -> ArgRule | None:
    """The first rule these arguments (by parameter name) break, or None."""
    return next((r for r in rules_for(primitive, tuple(args)) if not r.holds(args)), None)
