"""Projects: the model (passes, inputs) and the loaders of .glsl files, Shadertoy JSON, shadertoy.toml manifests
and scene files."""
