"""Scene files: a small TOML (or JSON) description of a ray-marched scene, compiled to GLSL that holds only what
the scene uses (glsl.py), and to a float64 distance function (twin.py). Schema: docs/scenes.md."""

from shadertoy_local.scene.glsl import compile_scene
from shadertoy_local.scene.model import Scene, SceneError, load_scene, parse_scene_text
from shadertoy_local.scene.twin import scene_distance

__all__ = ["Scene", "SceneError", "compile_scene", "load_scene", "parse_scene_text", "scene_distance"]
