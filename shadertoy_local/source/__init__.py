"""Source assembly: a pass's GLSL text with its line map, #include expansion, diagnostics mapped back to the user's
files, and cheap source checks. No GL here."""
