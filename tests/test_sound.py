"""The Sound pass rendered offline: length, frequency and channels of the WAV, measured with an FFT."""

from __future__ import annotations

import subprocess
import sys
import wave

import numpy as np
import pytest

from shadertoy_local import ShaderSource
from shadertoy_local.errors import ProjectError
from shadertoy_local.output.sound import render_sound, write_wav
from shadertoy_local.project.model import Pass, Project

SINE = """
vec2 mainSound(in int samp, float time) {
    return vec2(0.5 * sin(6.283185307 * 440.0 * time), 0.25 * sin(6.283185307 * 1000.0 * time));
}
"""
IMAGE = ShaderSource("void mainImage(out vec4 c, in vec2 p) { c = vec4(0.0); }")


def sine_project(code: str = SINE) -> Project:
    return Project.build(image=Pass.image(IMAGE), sound=Pass.sound(ShaderSource(code, "sound.glsl")))


def peak_hz(signal: np.ndarray) -> float:
    spectrum = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
    return float(np.argmax(spectrum) * 44100 / len(signal))


def test_sine_sound_has_the_right_length_frequency_and_channels(ctx, tmp_path):
    samples = render_sound(ctx, sine_project(), duration=1.5)
    assert samples.shape == (66150, 2)
    assert abs(peak_hz(samples[:, 0]) - 440.0) < 1.0 and abs(peak_hz(samples[:, 1]) - 1000.0) < 1.0
    assert np.abs(samples[:, 0]).max() == pytest.approx(0.5, abs=1e-3)
    path = write_wav(tmp_path / "s.wav", samples)
    with wave.open(str(path)) as w:
        assert (w.getnchannels(), w.getsampwidth(), w.getframerate(), w.getnframes()) == (2, 2, 44100, 66150)
        pcm = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, 2)
    assert abs(peak_hz(pcm[:, 0].astype(float)) - 440.0) < 1.0


def test_sample_index_and_time_agree_across_blocks(ctx):
    """Blocks of half a million samples must join without a gap: the value is the sample index itself."""
    code = "vec2 mainSound(in int samp, float time) { return vec2(float(samp) / 1e6, time / 100.0); }"
    samples = render_sound(ctx, sine_project(code), duration=13.0)  # three blocks
    n = np.arange(len(samples))
    np.testing.assert_allclose(samples[:, 0], n / 1e6, rtol=1e-6)
    np.testing.assert_allclose(samples[:, 1], n / 44100 / 100, rtol=1e-5)


def test_no_sound_pass_is_a_clear_error(ctx):
    with pytest.raises(ProjectError, match="no Sound pass"):
        render_sound(ctx, Project.build(image=Pass.image(IMAGE)), duration=1.0)


def test_sound_command(tmp_path):
    (tmp_path / "tone.glsl").write_text(SINE)
    out = tmp_path / "tone.wav"
    proc = subprocess.run([sys.executable, "-m", "shadertoy_local", "sound", str(tmp_path / "tone.glsl"),
                           "-o", str(out), "--duration", "0.5"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    with wave.open(str(out)) as w:
        assert w.getnframes() == 22050
    bad = subprocess.run([sys.executable, "-m", "shadertoy_local", "sound", str(tmp_path / "tone.glsl"),
                          "-o", str(tmp_path / "tone.mp3")], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "use one of .wav" in bad.stderr and "Traceback" not in bad.stderr
