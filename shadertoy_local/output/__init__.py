"""Sinks and offline drivers: PNG/npy files, video and animated-image writers, image comparison, headless render,
record and sound."""
