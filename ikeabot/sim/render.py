"""Headless pictures of a run: key-frame PNGs always, OUT/run.mp4 when asked, rendered off screen.

    rec = Recorder(frames_dir, video_dir=None)     # key frames only (the default run)
    rec = Recorder(frames_dir, video_dir=out)      # and run.mp4: a frame every speedup/fps simulated s
    rec = Recorder(None, video_dir=out)            # the video alone
    rec.attach(world)                              # the GL context (EGL, then OSMesa)
    executor = PhysicsExecutor(..., on_step=rec)   # only with a video: called after every control step
    rec.key("step_03_attach", executor, "step 3 ... ended")   # a PNG now
    rec.close() -> RenderResult(video, frames, keys, message, seconds)

Key frames are small (KEY_SIZE) and drawn without shadows, reflections or multisampling: in
software GL (llvmpipe) that is a few tenths of a second a frame, where the video's look
(VIDEO_SIZE, shadows, reflections) costs seconds. Each key frame's camera frames what is there
then: every part and robot (`frame_points`), from a fixed direction, so frames compare.

The GL context is made directly (EGL, then OSMesa), so it does not depend on MUJOCO_GL having
been set before mujoco was imported. Without any GL context, or when rendering fails, the run
goes on and `message` says that nothing (more) was rendered and why. Frames are encoded with
imageio-ffmpeg (H.264), key frames with Pillow.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

VIDEO_SIZE = (960, 544)  # multiples of 16 (H.264 macro blocks)
KEY_SIZE = (640, 360)
WIDTH, HEIGHT = VIDEO_SIZE
AZIMUTH, ELEVATION = 90.0, -34.0  # degrees: MuJoCo's free camera (forward = cos(el)(cos az, sin az), sin el)
SIDEWAYS = 35.0  # degrees the key frames' view is turned off the line from the base part to the others
MARGIN = 1.08  # the framed points fill 1/MARGIN of the picture


@dataclass
class RenderResult:
    video: str | None = None
    frames: int = 0
    keys: list[str] = field(default_factory=list)
    message: str = ""
    seconds: float = 0.0  # wall time spent rendering and encoding

    def to_json(self) -> dict:
        return {"video": self.video, "frames": self.frames, "key_frames": self.keys, "message": self.message,
                "render_s": round(self.seconds, 3)}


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


def frame_points(points: np.ndarray, azimuth: float, elevation: float, fovy: float, aspect: float,
                 margin: float = MARGIN) -> tuple[np.ndarray, float]:
    """(lookat, distance) of a camera looking from (azimuth, elevation) degrees (MuJoCo's free camera)
    that shows every point, with a vertical field of view `fovy` degrees and width/height `aspect`."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    a, e = math.radians(azimuth), math.radians(elevation)
    fwd = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    ty = math.tan(math.radians(fovy) / 2) / margin
    tx = ty * aspect
    rel = points - centre
    depth = rel @ fwd
    need = np.maximum(np.abs(rel @ right) / tx, np.abs(rel @ up) / ty) - depth
    return centre, float(max(need.max(), 0.5))


class Renderer:
    """Off-screen frames of a model; `size` per frame up to the model's offscreen buffer."""

    def __init__(self, model: mujoco.MjModel, width: int = WIDTH, height: int = HEIGHT, samples: int | None = None):
        """`samples`: multisampling of the offscreen buffer (default: the model's visual setting)."""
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
        self.camera.elevation = ELEVATION
        self.camera.azimuth = AZIMUTH
        quality = model.vis.quality
        kept = quality.offsamples
        if samples is not None:  # read when the context is made, so set it for that moment only
            quality.offsamples = samples
        try:
            self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        finally:
            quality.offsamples = kept
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self._rgb = {}

    @property
    def ok(self) -> bool:
        return self.ctx is not None

    def look_at(self, points: np.ndarray, aspect: float | None = None) -> None:
        """Frame `points` (N×3) from the camera's direction."""
        aspect = aspect if aspect is not None else self.width / self.height
        lookat, distance = frame_points(points, self.camera.azimuth, self.camera.elevation,
                                        float(self.model.vis.global_.fovy), aspect)
        self.camera.lookat[:] = lookat
        self.camera.distance = distance

    def frame(self, data: mujoco.MjData, text: str = "", size: tuple[int, int] | None = None,
              effects: bool = True) -> np.ndarray:
        """An RGB image (height × width × 3). `effects`: shadows and reflections."""
        w, h = size if size is not None else (self.width, self.height)
        self.ctx.make_current()
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
            self.scene.flags[flag] = 1 if effects else 0
        mujoco.mjv_updateScene(self.model, data, self.option, None, self.camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        viewport = mujoco.MjrRect(0, 0, w, h)
        mujoco.mjr_render(viewport, self.scene, self.context)
        if text:
            mujoco.mjr_overlay(mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT, viewport,
                               text, "", self.context)
        rgb = self._rgb.get((w, h))
        if rgb is None:
            rgb = self._rgb[(w, h)] = np.zeros((h, w, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, viewport, self.context)
        return np.flipud(rgb).copy()

    def close(self) -> None:
        """Free the GL resources (the MjrContext first: a process that renders again, e.g. a test
        session, got black frames from its third context when only the GL context was freed)."""
        if self.ctx is not None:
            self.ctx.make_current()
            self.context.free()
            self.ctx.free()
            self.ctx = None


def view_azimuth(world, base: str) -> float:
    """The azimuth (degrees) of a view along the line from the base part to the middle of the other parts,
    turned SIDEWAYS: the assembly in front, the robots and the parts they fetch beyond it."""
    centre = lambda inst: world.corners([inst]).mean(axis=0)  # noqa: E731
    others = [centre(i) for i in world.body if i != base]
    if not others:
        return AZIMUTH
    d = np.mean(others, axis=0) - centre(base)
    if math.hypot(d[0], d[1]) < 1e-6:
        return AZIMUTH
    return math.degrees(math.atan2(d[1], d[0])) + SIDEWAYS


def scene_points(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Points spanning every geom but planes (each geom's bounding sphere as a box), the parts and
    robots wherever they are now; what a key frame shows."""
    keep = model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE
    keep &= np.all(np.abs(data.geom_xpos) < 10.0, axis=1)
    c, r = data.geom_xpos[keep], model.geom_rbound[keep][:, None]
    return np.vstack([c - r, c + r])


class Recorder:
    def __init__(self, frames_dir, video_dir=None, fps: int = 10, speedup: float = 10.0,
                 key_size: tuple[int, int] = KEY_SIZE):
        self.out = Path(frames_dir) if frames_dir is not None else None
        self.video_dir = Path(video_dir) if video_dir is not None else None
        self.fps, self.speedup, self.key_size = fps, speedup, key_size
        self.period = speedup / fps  # simulated seconds between video frames
        self.renderer: Renderer | None = None
        self.writer = None
        self.result = RenderResult()
        self._next = 0.0

    @property
    def video(self) -> bool:
        return self.video_dir is not None

    def attach(self, world, base: str | None = None) -> None:
        """The GL context for `world`; with `base` (the base part's instance), the key frames look from
        behind the base part toward the parts waiting on the floor (`view_azimuth`)."""
        t0 = time.perf_counter()
        self.world = world
        # a key-frames-only run renders without multisampling (the expensive part in software GL)
        self.renderer = Renderer(world.model, *VIDEO_SIZE, samples=None if self.video else 0)
        if not self.renderer.ok:
            self.result.message = f"rendered nothing: no GL context ({self.renderer.error})"
            self.renderer = None
            return
        if base is not None:
            self.renderer.camera.azimuth = view_azimuth(world, base)
        if self.out is not None:
            self.out.mkdir(parents=True, exist_ok=True)
        if self.video:
            import imageio_ffmpeg

            pts = scene_points(world.model, world.data)
            self.renderer.look_at(pts)  # the video keeps one view: the work area at the start
            self._video_view = (self.renderer.camera.lookat.copy(), float(self.renderer.camera.distance))
            self.video_dir.mkdir(parents=True, exist_ok=True)
            path = self.video_dir / "run.mp4"
            self.writer = imageio_ffmpeg.write_frames(str(path), VIDEO_SIZE, fps=self.fps, codec="libx264",
                                                      quality=7, macro_block_size=8, ffmpeg_log_level="error")
            self.writer.send(None)  # start the encoder
            self.result.video = str(path)
        self.result.seconds += time.perf_counter() - t0

    def __call__(self, executor) -> None:
        """A video frame when one is due (after every control step)."""
        if self.writer is None:
            return
        t = executor.now
        if t + 1e-9 >= self._next:
            t0 = time.perf_counter()
            self._next = t + self.period
            lookat, distance = self._video_view
            self.renderer.camera.lookat[:] = lookat
            self.renderer.camera.distance = distance
            self._guarded(lambda: self.writer.send(np.ascontiguousarray(
                self.renderer.frame(self.world.data, _running(executor)))))
            self.result.frames += 1
            self.result.seconds += time.perf_counter() - t0

    def key(self, name: str, executor=None, caption: str | None = None) -> None:
        """A key-frame PNG `name`.png now, framing every part and robot; `caption` (default: the time
        and the steps running) in its top left corner."""
        if self.renderer is None or self.out is None:
            return
        from PIL import Image

        t0 = time.perf_counter()
        w, h = self.key_size
        r = self.renderer
        r.look_at(scene_points(self.world.model, self.world.data), aspect=w / h)
        text = caption if caption is not None else (_running(executor) if executor is not None else "")
        path = self.out / f"{name}.png"

        def draw():
            Image.fromarray(r.frame(self.world.data, text, size=(w, h), effects=False)).save(path)
            self.result.keys.append(str(path))
        self._guarded(draw)
        self.result.seconds += time.perf_counter() - t0

    def _guarded(self, render) -> None:
        """Render; a GL failure stops the pictures (and says why), never the simulation."""
        try:
            render()
        except Exception as exc:  # noqa: BLE001 - a GL or encoder error is not the run's failure
            self.result.message = f"rendering stopped at t = {self.world.time:.1f} s: {type(exc).__name__}: {exc}"
            self._stop()

    def _stop(self) -> None:
        if self.writer is not None:
            try:
                self.writer.close()
            except Exception:  # noqa: BLE001 - already failing; the message says so
                pass
            self.writer = None
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    def close(self) -> RenderResult:
        t0 = time.perf_counter()
        self._stop()
        self.result.seconds += time.perf_counter() - t0
        if not self.result.message:
            video = (f"{self.result.frames} video frames ({self.speedup:g}x real time) and " if self.video else "")
            self.result.message = (f"rendered {video}{len(self.result.keys)} key frames "
                                   f"in {self.result.seconds:.1f} s")
        return self.result


def _running(executor) -> str:
    running = "; ".join(r.record.grounded for r in executor.running.values())
    return f"t = {executor.now:6.1f} s   {running}"
