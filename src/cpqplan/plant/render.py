"""Headless rendering of a MuJoCo plant from one of its cameras, written as GIF, MP4 (with ffmpeg) or a still
sheet of evenly spaced frames (PNG).

Nothing here runs unless rendering is asked for: the GL backend is chosen and MUJOCO_GL / PYOPENGL_PLATFORM are
set only when a `FrameRenderer` is created, and `mujoco.Renderer` is not used because it fixes its backend when
mujoco is first imported (which the simulation modules already did). OSMesa is preferred (pure CPU, the design's
choice); when libOSMesa is not installed, EGL (Mesa's software EGL works without a GPU) is tried. The GL context
is released by `close()` (or the context manager): leaked contexts crash some drivers at exit.
"""

from __future__ import annotations

import ctypes.util
import importlib
import os
import shutil
import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from ..writing import atomic

_LIBRARIES = {"osmesa": "OSMesa", "egl": "EGL"}


class RenderUnavailable(RuntimeError):
    """No headless GL backend could be created (install libosmesa6, or Mesa's libEGL)."""


def _backends() -> list[str]:
    """The headless backends to try: MUJOCO_GL's if it names one, else each we know."""
    requested = os.environ.get("MUJOCO_GL", "").lower()
    return [requested] if requested in _LIBRARIES else list(_LIBRARIES)


def available_backend() -> str | None:
    """The first headless backend whose library is installed (OSMesa before EGL), or None."""
    return next((name for name in _backends() if ctypes.util.find_library(_LIBRARIES[name])), None)


def video_problem(kind: str) -> str | None:
    """Why a recording of ``kind`` (gif, mp4 or png, with or without the dot) cannot be made here, or None:
    asked before any planning, so a run does not fail at its very end."""
    kind = kind.lower().lstrip(".")
    if kind not in ("gif", "mp4", "png"):
        return f"{kind!r} is not a recording kind: use gif, mp4 or png"
    if kind == "mp4" and not mp4_available():
        return "mp4 needs the ffmpeg program, which is not installed: use gif"
    if available_backend() is None:
        missing = ", ".join(f"lib{_LIBRARIES[name]}" for name in _backends())
        return f"no headless GL backend to render with ({missing} not found; MUJOCO_GL={os.environ.get('MUJOCO_GL')})"
    return None


def _gl_context(width: int, height: int) -> tuple[Any, str]:
    errors = []
    for name in _backends():
        if ctypes.util.find_library(_LIBRARIES[name]) is None:
            errors.append(f"{name}: lib{_LIBRARIES[name]} not found")
            continue
        platform = os.environ.get("PYOPENGL_PLATFORM")
        if platform and platform != name:
            errors.append(f"{name}: PyOpenGL already set up for {platform!r}")
            continue
        os.environ["MUJOCO_GL"] = name
        os.environ["PYOPENGL_PLATFORM"] = name
        try:
            module = importlib.import_module(f"mujoco.{name}")
            return module.GLContext(width, height), name
        except Exception as err:  # a missing or broken driver shows up as any kind of error
            errors.append(f"{name}: {err}")
    raise RenderUnavailable("no headless GL backend: " + "; ".join(errors))


class FrameRenderer:
    """Offscreen RGB frames of one model from a named camera."""

    def __init__(self, model: mujoco.MjModel, camera: str, width: int = 480, height: int = 320) -> None:
        width = min(width, model.vis.global_.offwidth)
        height = min(height, model.vis.global_.offheight)
        self.model = model
        self._ctx, self.backend = _gl_context(width, height)
        self._ctx.make_current()
        self._mjr: mujoco.MjrContext | None = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        self._scene = mujoco.MjvScene(model, maxgeom=2000)
        self._opt = mujoco.MjvOption()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = model.camera(camera).id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        if self._mjr is None:
            raise RuntimeError("renderer is closed")
        self._ctx.make_current()
        mujoco.mjv_updateScene(self.model, data, self._opt, None, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._mjr)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._mjr)
        return np.flipud(self._rgb).copy()

    def close(self) -> None:
        if self._mjr is not None:
            self._ctx.make_current()
            self._mjr.free()
            self._mjr = None
            self._ctx.free()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def record(model: mujoco.MjModel, data: mujoco.MjData, seconds: float, camera: str, fps: float = 20.0,
           on_step: Callable[[mujoco.MjData], None] | None = None, width: int = 480, height: int = 320) -> list:
    """Step the simulation for ``seconds`` and return RGB frames at ``fps``; ``on_step(data)`` runs before each step."""
    frames = []
    every = max(1, round(1.0 / (fps * model.opt.timestep)))
    with FrameRenderer(model, camera, width, height) as renderer:
        frames.append(renderer.render(data))
        for k in range(round(seconds / model.opt.timestep)):
            if on_step is not None:
                on_step(data)
            mujoco.mj_step(model, data)
            if (k + 1) % every == 0:
                frames.append(renderer.render(data))
    return frames


def write_gif(path: str | Path, frames: Sequence[np.ndarray], fps: float = 20.0) -> Path:
    from PIL import Image

    path = Path(path)
    images = [Image.fromarray(f) for f in frames]
    with atomic(path) as tmp:
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0,
                       optimize=True)
    return path


def write_sheet(path: str | Path, frames: Sequence[np.ndarray], fps: float = 20.0, *, count: int = 6,
                columns: int = 3) -> Path:
    """A still: ``count`` frames evenly spaced from the first to the last, in a grid, each stamped with its
    time (``fps`` gives it)."""
    from PIL import Image, ImageDraw

    path = Path(path)
    picks = np.linspace(0, len(frames) - 1, min(count, len(frames))).round().astype(int)
    h, w = frames[0].shape[:2]
    rows = -(-len(picks) // columns)
    sheet = Image.new("RGB", (w * min(columns, len(picks)), h * rows), "white")
    for k, i in enumerate(picks):
        tile = Image.fromarray(frames[i])
        ImageDraw.Draw(tile).text((8, 6), f"t = {i / fps:.1f} s", fill=(255, 255, 255))
        sheet.paste(tile, ((k % columns) * w, (k // columns) * h))
    with atomic(path) as tmp:
        sheet.save(tmp)
    return path


def _ffmpeg() -> str | None:
    """The ffmpeg program: the one on PATH, else the binary the imageio-ffmpeg package ships."""
    found = shutil.which("ffmpeg")
    if found is None:
        try:
            import imageio_ffmpeg

            found = imageio_ffmpeg.get_ffmpeg_exe()
        except (ImportError, RuntimeError):
            return None
    return found


def mp4_available() -> bool:
    return _ffmpeg() is not None


def write_mp4(path: str | Path, frames: Sequence[np.ndarray], fps: float = 20.0) -> Path:
    """Encode with ffmpeg (raw frames on stdin); raises RuntimeError if there is no ffmpeg."""
    ffmpeg = _ffmpeg()
    if ffmpeg is None:
        raise RuntimeError("ffmpeg not found: write a GIF instead")
    path = Path(path)
    h, w = frames[0].shape[:2]
    with atomic(path) as tmp:
        cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r",
               str(fps), "-i", "-", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", str(tmp)]
        subprocess.run(cmd, input=b"".join(np.ascontiguousarray(f).tobytes() for f in frames), check=True)
    return path
