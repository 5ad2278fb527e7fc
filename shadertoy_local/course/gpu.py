"""The template's own WGSL run on wgpu, outside the browser: main.js's compute passes, headless.

main.js concatenates utils.wgsl, raymarcher.wgsl and shapes.wgsl (each followed by a newline) into one module,
binds the frame buffer (group 0), the uniforms (group 1) and the shapes and shape-info buffers (group 2), all
read_write storage, dispatches `preprocess` over ceil(shapes / 16) workgroups and `render` over (rez / 16)^2, then
draws the frame buffer to a bgra8unorm canvas: clamp to 0..1, round to 8 bits. This does the same and reads the
frame buffer back instead of drawing it (row 0 is the top row, as on the canvas).

wgpu (`pip install shadertoy-local[course]`) picks a Vulkan, Metal or D3D12 adapter; without a GPU on Linux it
runs on lavapipe, Mesa's CPU Vulkan driver (Debian: mesa-vulkan-drivers).
"""

from __future__ import annotations

import logging
import math
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_local.course.host import DEFAULT_CAMERA, MAX_SHAPES, SHAPE_VEC4S, THREAD_COUNT, Camera, host_buffers
from shadertoy_local.course.js.scenes import TemplateScene
from shadertoy_local.errors import ContextError, ProjectError, ShaderCompileError
from shadertoy_local.source.diagnostics import Diagnostic
from shadertoy_local.textfile import read_source_text

# main.js getModule(gpu, [...]): the files of the module, in order.
MODULE_FILES = ("src/shaders/utils.wgsl", "src/shaders/raymarcher.wgsl", "src/shaders/shapes.wgsl")
INSTALL_HINT = "pip install 'shadertoy-local[course]'"
FRAME_PIXEL_BYTES = 16      # the frame buffer holds one vec4f per pixel, bound whole as one storage buffer
# What the frame buffer's size is bound by: WebGPU's defaults stop at 128 MiB a binding (2896 px a side), so the
# device asks for all the adapter allows of these.
SIZE_LIMITS = ("max-buffer-size", "max-storage-buffer-binding-size")


class CourseError(ProjectError):
    """A course template that cannot be run: missing files, a bad size, no wgpu adapter."""


def _import_wgpu() -> Any:
    if not os.environ.get("XDG_RUNTIME_DIR"):
        # Vulkan's loader complains on stderr at every start without one; a private folder silences it.
        os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="shadertoy-local-xdg-")
    try:
        import wgpu
    except ImportError:
        raise ContextError(f"running the course's WGSL needs wgpu: {INSTALL_HINT}") from None
    log = logging.getLogger("wgpu")
    if log.level == logging.WARNING:   # wgpu's own setting, not the user's
        # wgpu's native layer warns of every optional Vulkan extension it lacks (wgpu 0.31 on lavapipe: three
        # lines at each start), which would stand before a one-line error; its errors still show.
        log.setLevel(logging.ERROR)
    try:
        # Vulkan, Metal, D3D12 only: probing wgpu's GL backend makes an EGL context of its own current, which
        # breaks this process's OpenGL context (and wgpu aborts the process when one of ours is current).
        from wgpu.backends.wgpu_native.extras import set_instance_extras

        set_instance_extras(backends=["Primary"])
    except Exception:  # the instance exists already (set before), or this wgpu has no such option
        pass
    return wgpu


@dataclass(frozen=True)
class ModuleSource:
    """The concatenated WGSL and where each file's lines start in it (1-based), for error lines."""

    code: str
    files: tuple[tuple[Path, int, int], ...]    # (path, first line, line count)

    def locate(self, line: int) -> tuple[Path, int] | None:
        for path, first, count in self.files:
            if first <= line < first + count:
                return path, line - first + 1
        return None


def module_source(template_dir: Path) -> ModuleSource:
    """The module text main.js builds: each file, then a newline."""
    parts, files, first = [], [], 1
    for rel in MODULE_FILES:
        path = template_dir / rel
        if not path.is_file():
            raise CourseError(f"{path}: missing: a course template checkout has {', '.join(MODULE_FILES)}")
        text = read_source_text(path) + "\n"
        count = text.count("\n")
        parts.append(text)
        files.append((path, first, count))
        first += count
    return ModuleSource("".join(parts), tuple(files))


_NAGA_LOCATION = re.compile(r"wgsl:(\d+):(\d+)")


def wgsl_diagnostics(message: str, source: ModuleSource) -> list[Diagnostic]:
    """wgpu's (naga's) error text as diagnostics at the right file and line of the template."""
    lines = source.code.split("\n")
    lines_of_message = [ln.strip() for ln in message.splitlines() if ln.strip()]
    # naga's own words follow "Shader '' parsing error:"; wgpu's "Validation Error" / "Caused by:" are headers.
    summary = next((ln for ln in lines_of_message if re.match(r"Shader '[^']*' \w+ error: ", ln)),
                   next((ln for ln in lines_of_message if ln not in ("Validation Error", "Caused by:")
                         and not ln.startswith("In ")), message.strip()))
    summary = re.sub(r"^Shader '[^']*' \w+ error: ", "", summary)
    found = _NAGA_LOCATION.search(message)
    if not found:
        return [Diagnostic("error", summary)]
    line, column = int(found.group(1)), int(found.group(2))
    where = source.locate(line)
    src_line = lines[line - 1] if 0 < line <= len(lines) else None
    if where is None:
        return [Diagnostic("error", summary, None, None, None, None)]
    return [Diagnostic("error", summary, str(where[0]), where[1], column, src_line)]


class TemplateRenderer:
    """One template checkout's WGSL compiled on a wgpu device; render() draws a scene into an RGB image.

    Example:
        >>> r = TemplateRenderer(Path("raymarching-wgsl-template"))      # doctest: +SKIP
        >>> image = r.render(read_scene(r.template_dir, "Sphere"), size=384, time=1.0)  # doctest: +SKIP
    """

    def __init__(self, template_dir: str | Path) -> None:
        self.template_dir = Path(template_dir)
        self.wgpu = _import_wgpu()
        adapter = self.wgpu.gpu.request_adapter_sync(power_preference="high-performance")
        if adapter is None:
            raise ContextError("no WebGPU adapter: install a Vulkan driver (on Debian without a GPU, lavapipe: "
                               "apt-get install mesa-vulkan-drivers)")
        self.adapter_info = dict(adapter.info)
        self.device = adapter.request_device_sync(required_limits={k: adapter.limits[k] for k in SIZE_LIMITS})
        self.max_size = max_side(self.device.limits)
        # Layouts and buffers are main.js's and do not depend on the WGSL: made once, kept across reloads.
        wgpu = self.wgpu
        storage = {"type": wgpu.BufferBindingType.storage}

        def layout(count: int) -> Any:
            return self.device.create_bind_group_layout(entries=[
                {"binding": i, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": storage} for i in range(count)])

        self.layouts = [layout(1), layout(1), layout(2)]
        self.pipeline_layout = self.device.create_pipeline_layout(bind_group_layouts=self.layouts)
        usage = wgpu.BufferUsage
        self.uniforms = self.device.create_buffer(size=31 * 4, usage=usage.STORAGE | usage.COPY_DST)
        self.shapes = self.device.create_buffer(size=MAX_SHAPES * SHAPE_VEC4S * 16,
                                                usage=usage.STORAGE | usage.COPY_DST)
        self.shapes_info = self.device.create_buffer(size=MAX_SHAPES * 16, usage=usage.STORAGE | usage.COPY_DST)
        self._size = 0
        self.reload()

    @property
    def adapter_name(self) -> str:
        """The adapter as wgpu names it, e.g. 'llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)'."""
        return f"{self.adapter_info.get('device', '?')} ({self.adapter_info.get('backend_type', '?')})"

    def reload(self) -> None:
        """Compile the template's WGSL (again, after an edit); on an error the previous program stays."""
        source = module_source(self.template_dir)
        try:
            module = self.device.create_shader_module(code=source.code)
            preprocess = self.device.create_compute_pipeline(
                layout=self.pipeline_layout, compute={"module": module, "entry_point": "preprocess"})
            render = self.device.create_compute_pipeline(
                layout=self.pipeline_layout, compute={"module": module, "entry_point": "render"})
        except self.wgpu.GPUError as exc:
            diags = wgsl_diagnostics(str(exc), source)
            raise ShaderCompileError("\n".join(d.format() for d in diags), diags, str(exc)) from None
        self.source, self.preprocess, self.render_kernel = source, preprocess, render

    def check_size(self, size: int) -> None:
        """A CourseError unless a size x size frame fits the template's workgroups and this device's limits; checked
        before anything of that size is allocated."""
        if size < THREAD_COUNT or size % THREAD_COUNT:
            raise CourseError(f"size {size}: the template renders square images whose side is a multiple of "
                              f"{THREAD_COUNT} (its workgroup is {THREAD_COUNT}x{THREAD_COUNT}), e.g. 384 or 768")
        if size > self.max_size:
            raise CourseError(f"size {size}: larger than this wgpu device allows ({self.max_size} pixels per side on "
                              f"{self.adapter_name}: the frame buffer, {FRAME_PIXEL_BYTES} bytes a pixel, must fit "
                              f"one storage binding); use --size {self.max_size} or less")

    def _frame_buffer(self, size: int) -> None:
        if size == self._size:
            return
        wgpu = self.wgpu
        self.frame = self.device.create_buffer(size=size * size * 16,
                                               usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)

        def group(layout: Any, buffers: list[Any]) -> Any:
            return self.device.create_bind_group(layout=layout, entries=[
                {"binding": i, "resource": {"buffer": b, "offset": 0, "size": b.size}} for i, b in enumerate(buffers)])

        self.groups = [group(self.layouts[0], [self.frame]), group(self.layouts[1], [self.uniforms]),
                       group(self.layouts[2], [self.shapes, self.shapes_info])]
        self._size = size

    def render_float(self, scene: TemplateScene, size: int, time: float, camera: Camera = DEFAULT_CAMERA) -> np.ndarray:
        """The frame buffer after one frame: float32 (size, size, 4), row 0 the top row."""
        self.check_size(size)
        try:
            buffers = host_buffers(scene, size, time, camera)
        except ValueError as exc:
            raise CourseError(f"{self.template_dir}: {exc}") from None
        self._frame_buffer(size)
        queue = self.device.queue
        queue.write_buffer(self.uniforms, 0, buffers.uniforms.tobytes())
        queue.write_buffer(self.shapes, 0, buffers.shapes.tobytes())
        queue.write_buffer(self.shapes_info, 0, buffers.shapes_info.tobytes())
        encoder = self.device.create_command_encoder()
        compute = encoder.begin_compute_pass()
        for i, g in enumerate(self.groups):
            compute.set_bind_group(i, g)
        compute.set_pipeline(self.preprocess)
        compute.dispatch_workgroups(max(1, -(-buffers.shape_count // THREAD_COUNT)), 1, 1)
        compute.set_pipeline(self.render_kernel)
        compute.dispatch_workgroups(size // THREAD_COUNT, size // THREAD_COUNT, 1)
        compute.end()
        queue.submit([encoder.finish()])
        data = np.frombuffer(queue.read_buffer(self.frame), dtype=np.float32)
        return data.reshape(size, size, 4).copy()

    def render(self, scene: TemplateScene, size: int, time: float, camera: Camera = DEFAULT_CAMERA) -> np.ndarray:
        """One frame as the canvas shows it: uint8 RGB (size, size, 3), row 0 the top row."""
        return to_canvas(self.render_float(scene, size, time, camera))


def max_side(limits: Any) -> int:
    """The largest square side, a multiple of the workgroup, whose frame buffer and dispatch a device with these
    limits (wgpu's names) takes."""
    frame_bytes = min(int(limits[k]) for k in SIZE_LIMITS)
    side = min(math.isqrt(frame_bytes // FRAME_PIXEL_BYTES),
               THREAD_COUNT * int(limits["max-compute-workgroups-per-dimension"]))
    return side - side % THREAD_COUNT


def to_canvas(frame: np.ndarray) -> np.ndarray:
    """What the template's quad pass puts on a bgra8unorm canvas: rgb clamped to 0..1, rounded to 8 bits (NaN, as
    a GPU stores it into a unorm target, as 0)."""
    rgb = np.nan_to_num(frame[..., :3], nan=0.0, posinf=1.0, neginf=0.0)
    return np.rint(np.clip(rgb, 0.0, 1.0) * 255.0).astype(np.uint8)
