"""Headless video of a run: OUT/run.mp4 and key-frame PNGs, rendered off screen.

    rec = Recorder(out_dir, fps=10, speedup=10)   # a frame every speedup/fps simulated seconds
    executor = PhysicsExecutor(..., on_step=rec)   # called after every control step
    rec.key("step_03_end")                         # a PNG now
    rec.close() -> RenderResult(video, frames, keys, message)

The GL context is made directly (EGL, then OSMesa), so it does not depend on MUJOCO_GL having
been set before mujoco was imported. Without any GL context the run goes on and `message` says
that nothing was rendered and why. Frames are encoded with imageio-ffmpeg (H.264), key frames with Pillow.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

WIDTH, HEIGHT = 960, 544  # multiples of 16 (H.264 macro blocks)


@dataclass
class RenderResult:
    video: str | None = None
    frames: int = 0
    keys: list[str] = field(default_factory=list)
    message: str = ""

    def to_json(self) -> dict:
        return {"video": self.video, "frames": self.frames, "key_frames": self.keys, "message": self.message}


def _gl_context(width: int, height: int):
    errors = []
    for name in ("egl", "osmesa"):
        try:
            module = __import__(f"mujoco.{name}", fromlist=["GLContext"])
            ctx = module.GLContext(width, height)
            ctx.make_current()
            return ctx, None
        except Exception as exc:  # noqa: BLE001 - any failure means: try the next backend
            errors.append(f"{name}: {type(exc).__name__}: {exc}")
    return None, "; ".join(errors)


class Renderer:
    """Off-screen frames of a model, from a camera looking at the work area."""

    def __init__(self, model: mujoco.MjModel, width: int = WIDTH, height: int = HEIGHT):
        self.model, self.width, self.height = model, width, height
        self.ctx, self.error = _gl_context(width, height)
        if self.ctx is None:
            return
        self.scene = mujoco.MjvScene(model, maxgeom=4000)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[:] = 1  # every geom group (robot models may put collision boxes in 3-5)
        self.option.sitegroup[:] = 0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = [0.0, -0.4, 0.25]
        self.camera.distance = 3.6
        self.camera.elevation = -32.0
        self.camera.azimuth = 120.0
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.viewport = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.zeros((height, width, 3), dtype=np.uint8)

    @property
    def ok(self) -> bool:
        return self.ctx is not None

    def look_at(self, points: np.ndarray) -> None:
        lo, hi = points.min(axis=0), points.max(axis=0)
        self.camera.lookat[:] = (lo + hi) / 2
        self.camera.distance = max(2.0, 0.85 * float(np.linalg.norm(hi - lo)))

    def frame(self, data: mujoco.MjData, text: str = "") -> np.ndarray:
        self.ctx.make_current()
        mujoco.mjv_updateScene(self.model, data, self.option, None, self.camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        mujoco.mjr_render(self.viewport, self.scene, self.context)
        if text:
            mujoco.mjr_overlay(mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT, self.viewport,
                               text, "", self.context)
        mujoco.mjr_readPixels(self._rgb, None, self.viewport, self.context)
        return np.flipud(self._rgb).copy()

    def close(self) -> None:
        if self.ctx is not None:
            self.ctx.free()
            self.ctx = None


class Recorder:
    def __init__(self, out_dir, fps: int = 10, speedup: float = 10.0):
        self.out = Path(out_dir)
        self.fps, self.speedup = fps, speedup
        self.period = speedup / fps  # simulated seconds between frames
        self.renderer: Renderer | None = None
        self.writer = None
        self.result = RenderResult()
        self._next = 0.0
        self.caption = ""

    def attach(self, world) -> None:
        self.world = world
        self.renderer = Renderer(world.model)
        if not self.renderer.ok:
            self.result.message = f"rendered nothing: no GL context ({self.renderer.error})"
            return
        pts = np.vstack([world.data.xpos[1:]])
        self.renderer.look_at(pts[np.all(np.abs(pts) < 10, axis=1)])
        import imageio_ffmpeg

        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / "run.mp4"
        self.writer = imageio_ffmpeg.write_frames(str(path), (self.renderer.width, self.renderer.height),
                                                  fps=self.fps, codec="libx264", quality=7, macro_block_size=8,
                                                  ffmpeg_log_level="error")
        self.writer.send(None)  # start the encoder
        self.result.video = str(path)

    def __call__(self, executor) -> None:
        if self.writer is None:
            return
        t = executor.now
        if t + 1e-9 >= self._next:
            self._next = t + self.period
            self.writer.send(np.ascontiguousarray(self.renderer.frame(self.world.data, self._text(executor))))
            self.result.frames += 1

    def _text(self, executor) -> str:
        running = "; ".join(r.record.grounded for r in executor.running.values())
        return f"t = {executor.now:6.1f} s   {running}"

    def key(self, name: str, executor=None) -> None:
        if self.writer is None:
            return
        from PIL import Image

        path = self.out / f"{name}.png"
        Image.fromarray(self.renderer.frame(self.world.data, self._text(executor) if executor else "")).save(path)
        self.result.keys.append(str(path))

    def close(self) -> RenderResult:
        if self.writer is not None:
            self.writer.close()
            self.writer = None
        if self.renderer is not None:
            self.renderer.close()
        if not self.result.message:
            self.result.message = (f"rendered {self.result.frames} frames ({self.speedup:g}x real time) and "
                                   f"{len(self.result.keys)} key frames")
        return self.result
