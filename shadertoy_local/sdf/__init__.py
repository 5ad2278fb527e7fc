"""Float64 twins of the GLSL distance library in shaders/sdf/: same names, argument orders and meanings.

Each function takes points of shape (N, 3) (or (N, 2) for the 2D ones; the operators take arrays of
distances) and returns float64 of shape (N,). Use them to check a shader's distances, to place
objects from Python, or to sample a scene on the CPU.

Example:
    >>> import numpy as np
    >>> from shadertoy_local.sdf import sdSphere
    >>> sdSphere(np.array([[2.0, 0.0, 0.0]]), 1.0)
    array([1.])
"""

from .operators import (
    opIntersection,
    opSmoothIntersection,
    opSmoothSubtraction,
    opSmoothUnion,
    opSubtraction,
    opUnion,
    opXor,
)
from .planar import sdBox2D, sdCircle, sdSegment
from .primitives import (
    sdBox,
    sdBoxFrame,
    sdCappedCone,
    sdCappedCylinder,
    sdCappedTorus,
    sdCapsule,
    sdCone,
    sdCutHollowSphere,
    sdCutSphere,
    sdCylinder,
    sdDeathStar,
    sdEllipsoid,
    sdHexPrism,
    sdInfiniteCone,
    sdLink,
    sdOctahedron,
    sdOctahedronBound,
    sdPlane,
    sdPyramid,
    sdRhombus,
    sdRoundBox,
    sdRoundCone,
    sdRoundedCylinder,
    sdSolidAngle,
    sdSphere,
    sdTorus,
    sdTriPrism,
    sdVerticalCapsule,
    sdVesicaSegment,
    udQuad,
    udTriangle,
)

__all__ = [
    "opIntersection",
    "opSmoothIntersection",
    "opSmoothSubtraction",
    "opSmoothUnion",
    "opSubtraction",
    "opUnion",
    "opXor",
    "sdBox",
    "sdBox2D",
    "sdBoxFrame",
    "sdCappedCone",
    "sdCappedCylinder",
    "sdCappedTorus",
    "sdCapsule",
    "sdCircle",
    "sdCone",
    "sdCutHollowSphere",
    "sdCutSphere",
    "sdCylinder",
    "sdDeathStar",
    "sdEllipsoid",
    "sdHexPrism",
    "sdInfiniteCone",
    "sdLink",
    "sdOctahedron",
    "sdOctahedronBound",
    "sdPlane",
    "sdPyramid",
    "sdRhombus",
    "sdRoundBox",
    "sdRoundCone",
    "sdRoundedCylinder",
    "sdSegment",
    "sdSolidAngle",
    "sdSphere",
    "sdTorus",
    "sdTriPrism",
    "sdVerticalCapsule",
    "sdVesicaSegment",
    "udQuad",
    "udTriangle",
]
