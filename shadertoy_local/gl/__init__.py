"""The GL layer: contexts, programs and uniforms, textures, raw calls, the one renderer, how a project becomes a
renderer (build), and the watchdog that guards its frames."""
