"""The course template (raymarching-wgsl-template): its scene list, host buffers and scene conversion."""
