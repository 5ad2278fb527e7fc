"""A Scene's distance function in float64 (numpy, the library's twins), for the accuracy harness: the same
objects, transforms and operators as the compiled GLSL of glsl.py, in the same order.

Example:
    >>> from shadertoy_local.scene import load_scene, scene_distance  # doctest: +SKIP
    >>> f = scene_distance(load_scene("examples/course/union.toml"))  # doctest: +SKIP
    >>> f(points, time=1.5)  # (N,) float64  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shadertoy_local import sdf
from shadertoy_local.scene.glsl import FAR, inverse_rotation
from shadertoy_local.scene.model import Scene, SceneObject


def _object_distance(obj: SceneObject, p: np.ndarray, time: float) -> np.ndarray:
    position = np.asarray(obj.position, float)
    if obj.animate_position.active:
        w = obj.animate_position
        position = position + np.asarray(w.amplitude) * np.sin(w.speed * time)
    q = p - position
    if obj.repeat:
        q = sdf.opRepetition(q, (obj.repeat,) * 3)
    rot: np.ndarray | None
    if obj.animate_rotation.active:
        w = obj.animate_rotation
        angles = np.asarray(obj.rotation) + np.asarray(w.amplitude) * np.sin(w.speed * time)
        rot = np.asarray(sdf.qToInverseMat3(sdf.qFromEulerDeg(angles)), float)
    else:
        rot = inverse_rotation(obj)
    if rot is not None:
        q = q @ rot.T
    fn = obj.shape.twin()
    d = np.asarray(fn(q / obj.scale, *obj.args), float) * obj.scale
    return d - obj.round


def scene_distance(scene: Scene) -> Callable[..., np.ndarray]:
    """f(points (N, 3), time=0.0) -> (N,) float64: the scene's map()."""

    def f(p: np.ndarray, time: float = 0.0) -> np.ndarray:
        p = np.asarray(p, float)
        d = p[:, 1] - scene.floor.height if scene.floor.enabled else np.full(len(p), FAR)
        for obj in scene.objects:
            o = _object_distance(obj, p, time)
            k = obj.smooth
            if obj.op == "union":
                d = sdf.opSmoothUnion(d, o, k) if k else np.minimum(d, o)
            elif obj.op == "subtraction":
                d = sdf.opSmoothSubtraction(o, d, k) if k else np.maximum(-o, d)
            else:
                d = sdf.opSmoothIntersection(d, o, k) if k else np.maximum(d, o)
        return d

    return f
