"""Watching a run as it goes (``lagfsi run CASE --live``) and writing it as a movie
(``--movie FILE``), with PyVista (a Python face of VTK, the library ParaView is built on).

The view shows each point set of the run (the solid's particles, the fluid's, the fixed
walls) as points, the chosen field in colour on the sets that have it and the others in a
plain colour (:data:`FIELDS`; by default damage when a material can break, else the water's
pressure, else the solid's von Mises stress). Between steps the run hands the view its
state; the window is redrawn when 1/``fps`` s of wall time have passed since the last frame,
and never sooner than the last frame took to draw, so the run spends at most about half its
time drawing. The window can be turned and zoomed while the run goes; closing it ends the
view, not the run.

A movie takes one frame per output frame of the case (its ``[output]`` cadence, in simulated
time, so two runs of a case give the same movie), drawn off screen when there is no window;
it is written to a temporary file and moved into place when the run ends. ``--screenshot``
keeps the last frame as a PNG, written the same way.

Without a display (no ``DISPLAY`` or ``WAYLAND_DISPLAY`` on Linux) ``--live`` says so and the
run goes on without a window; a movie or screenshot is then drawn with VTK's EGL window,
which needs no display.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..io import pad3

Array = np.ndarray

#: The fields a view can colour by: (label with unit, colour map); each physics says which of
#: its point sets have which (PhysicsRun.view).
FIELDS = {
    "damage": ("damage [-]", "turbo"),
    "displacement": ("|u| [m]", "viridis"),
    "velocity": ("|v| [m/s]", "viridis"),
    "von_mises": ("von Mises stress [Pa]", "plasma"),
    "pressure": ("pressure [Pa]", "coolwarm"),
    "density": ("density [kg/m^3]", "coolwarm"),
}
#: Colours of the point sets that do not have the chosen field.
PLAIN = {"solid": "#a0a0a0", "fluid": "#6fa8dc", "walls": "#505050"}
#: Fixed colour ranges (others follow each frame's 1st-99th percentile).
FIXED_RANGE = {"damage": (0.0, 1.0)}


@dataclass(frozen=True)
class ViewRequest:
    """What the user asked to see: ``live`` a window while the run goes, ``field`` the field
    to colour by (None: the run's default), ``movie`` a file (.mp4 or .gif) of the output
    frames, ``screenshot`` a PNG of the last frame, ``fps`` the window's frame rate [1/s]."""

    live: bool = False
    field: str | None = None
    movie: str | None = None
    screenshot: str | None = None
    fps: float = 20.0

    @property
    def wanted(self) -> bool:
        return self.live or self.movie is not None or self.screenshot is not None

    def check(self) -> None:
        if self.field is not None and self.field not in FIELDS:
            raise InputError("field", self.field, f"one of {sorted(FIELDS)}")
        if self.movie is not None and not self.movie.lower().endswith((".mp4", ".gif")):
            raise InputError("movie", self.movie, "a file name ending in .mp4 or .gif")
        if self.screenshot is not None and not self.screenshot.lower().endswith(".png"):
            raise InputError("screenshot", self.screenshot, "a file name ending in .png")
        if not (self.fps > 0):
            raise InputError("fps", self.fps, "a frame rate > 0 frames/s")


def has_display() -> bool:
    """Whether a window can open: always on Windows and macOS, on Linux with DISPLAY (X11) or
    WAYLAND_DISPLAY set."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _pyvista():
    try:
        import pyvista
    except ImportError as exc:
        raise InputError(
            "live", "PyVista not installed", "pip install 'lagfsi[live]' (PyVista and imageio)"
        ) from exc
    return pyvista


class LiveView:
    """The view of a run (module docstring). ``job`` a :class:`~lagfsi.run.common.PhysicsRun`;
    ``request`` what to show; ``log`` a function for progress lines. Call :meth:`tick` after
    every step, :meth:`frame` at every output frame and :meth:`close` at the end."""

    def __init__(self, job: Any, request: ViewRequest, title: str, log) -> None:
        request.check()
        self.job, self.request, self.log = job, request, log
        sets = job.view_fields()
        fields = sorted({f for fs in sets.values() for f in fs})
        self.field = request.field or job.default_view_field()
        if self.field not in fields:
            raise InputError("field", self.field, f"a field of this run: one of {fields}")
        self.live = request.live
        if self.live and not has_display():
            log("live view: no display (DISPLAY is not set); the run goes on without a window")
            self.live = False
        pv = _pyvista()
        if not self.live:  # off screen: VTK's EGL window needs no X server
            os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
        self.plotter = pv.Plotter(off_screen=not self.live, window_size=(1024, 768), title=title)
        self.plotter.set_background("white")
        self.meshes: dict[str, Any] = {}
        self.point_size = self._point_size()
        self._movie_tmp: str | None = None
        self.frames_drawn = 0  # window frames
        self.movie_frames = 0
        self.draw_s = 0.0  # wall time spent drawing window frames
        self._next = 0.0
        self._draw(first=True)
        if self.live:
            self.plotter.show(interactive_update=True, auto_close=False)
            log(f"live view: {self.field} ({FIELDS[self.field][0]}); close the window to end it")
        if request.movie is not None:
            base, ext = os.path.splitext(request.movie)
            self._movie_tmp = f"{base}.partial{ext}"
            if ext.lower() == ".gif":
                self.plotter.open_gif(self._movie_tmp)
            else:
                self.plotter.open_movie(self._movie_tmp, framerate=10, quality=7)

    # -- drawing ------------------------------------------------------------------------------
    def _draw(self, first: bool = False) -> None:
        """Put the run's current state into the meshes (new meshes where a set's size
        changed) and the time into the caption."""
        pv = _pyvista()
        label, cmap = FIELDS[self.field]
        sets = self.job.view(self.field)
        dim = sets[0][1].shape[1] if sets else 3
        for name, x, values in sets:
            pts = pad3(x)
            mesh = self.meshes.get(name)
            if mesh is None or mesh.n_points != pts.shape[0]:
                if mesh is not None:
                    self.plotter.remove_actor(name)
                mesh = pv.PolyData(pts)
                kw: dict[str, Any] = {"point_size": self.point_size, "name": name,
                                      "render": False, "lighting": False}  # fmt: skip
                if values is not None:
                    mesh["value"] = np.asarray(values, float)
                    kw.update(scalars="value", cmap=cmap, scalar_bar_args={"title": label})
                else:
                    kw.update(color=PLAIN.get(name, "#808080"))
                self.plotter.add_mesh(mesh, **kw)
                self.meshes[name] = mesh
            else:
                mesh.points = pts
                if values is not None:
                    mesh["value"] = np.asarray(values, float)
        shown = [np.asarray(v, float) for _, _, v in sets if v is not None and len(v)]
        if shown:
            lo, hi = FIXED_RANGE.get(self.field) or np.percentile(np.concatenate(shown), [1, 99])
            if hi <= lo:
                hi = lo + max(abs(lo), 1.0) * 1e-9
            self.plotter.update_scalar_bar_range((float(lo), float(hi)), name=label)
        sim = self.job.sim
        caption = f"t = {sim.t:.6g} s   step {sim.step}"
        if first:  # a corner annotation, its text set in place (a new actor per frame costs
            # as much as drawing 50 000 points)
            self._caption = self.plotter.add_text(
                caption, position="upper_left", font_size=10, color="black", name="time"
            )
        else:
            self._caption.SetText(2, caption)  # 2: the upper left corner
        if first:
            if dim == 2:
                self.plotter.view_xy()
            self.plotter.reset_camera()

    def _point_size(self) -> float:
        """Points about one particle spacing wide on screen at the first view (2 to 12 px)."""
        x = np.concatenate([pad3(x) for _, x, _ in self.job.view(self.field)])
        extent = np.ptp(x, axis=0)[:2] if len(x) else np.ones(2)
        w, h = self.plotter.window_size
        metres = max(extent[0] * h / w, extent[1], 1e-30) * 1.3  # the camera's margin
        return float(np.clip(0.9 * self.job.case.spec.simulation.dx * h / metres, 2.0, 12.0))

    def _render(self) -> None:
        t0 = time.perf_counter()
        self._draw()
        if self.live:
            self.plotter.update(stime=1, force_redraw=True)
        else:
            self.plotter.render()
        self.frames_drawn += 1
        dt = time.perf_counter() - t0
        self.draw_s += dt
        # the next frame after 1/fps, but not before as long again as this one took
        self._next = time.perf_counter() + max(1.0 / self.request.fps, dt)

    @property
    def _gone(self) -> bool:
        """Whether the window was closed (by its user)."""
        return bool(getattr(self.plotter, "_closed", False))

    @property
    def window_open(self) -> bool:
        return self.live and not self._gone

    def tick(self) -> None:
        """After a step: redraw the window if its frame is due."""
        if not self.live or time.perf_counter() < self._next:
            return
        if not self.window_open:
            self.log("live view: the window was closed; the run goes on")
            self.live = False
            return
        self._render()

    def frame(self) -> None:
        """At an output frame: a movie frame (the window redrawn first)."""
        if self._movie_tmp is None or self._gone:
            return
        if not self.live:
            self._draw()
        else:
            self._render()
        self.plotter.write_frame()
        self.movie_frames += 1

    def stats(self) -> dict[str, Any]:
        """For the run's summary: the field, whether a window showed, the window's frames and
        their mean rate while drawing [1/s], the movie's frames."""
        rate = self.frames_drawn / self.draw_s if self.draw_s > 0 else None
        return {"field": self.field, "window": self.request.live and has_display(),
                "window_frames": self.frames_drawn, "draw_rate_per_s": rate,
                "movie_frames": self.movie_frames}  # fmt: skip

    def close(self) -> None:
        """The last frame into the screenshot, the movie into place, the window closed."""
        gone = self._gone  # the user closed the window: the movie keeps its frames so far
        try:
            if not gone:
                self._draw()
                self.plotter.render()
            if self.request.screenshot is not None and not gone:
                tmp = f"{os.path.splitext(self.request.screenshot)[0]}.partial.png"
                self.plotter.screenshot(tmp)
                os.replace(tmp, self.request.screenshot)
                self.log(f"screenshot written to {self.request.screenshot}")
            elif self.request.screenshot is not None:
                self.log("the window was closed: no screenshot of the last state")
            if self._movie_tmp is not None:
                writer = getattr(self.plotter, "mwriter", None)
                if writer is not None:  # (closing the window closes it too)
                    writer.close()
                    self.plotter.mwriter = None
                if os.path.exists(self._movie_tmp):
                    os.replace(self._movie_tmp, self.request.movie)
                    self.log(f"movie written to {self.request.movie}")
        finally:
            if not gone:
                self.plotter.close()
