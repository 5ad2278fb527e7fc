"""Testing helpers: the pytest snapshot plugin and the Xvfb/xdotool window-process helpers."""
