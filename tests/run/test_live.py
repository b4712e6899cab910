"""The live view of a run (lagfsi run CASE --live), its movie and screenshot, for real: under
Xvfb (a virtual X display) the window opens and its screenshot shows the particles where
they are; without a display the run says so and goes on; a movie has one frame per output
frame; bad requests are refused with the field named.

The screenshot is checked against the run's own geometry: the water disk's pixels (its plain
colour) lie inside the ring's (the solid's colour map), both centred in the picture.
"""

from __future__ import annotations

import copy
import logging
import os
import shutil
import subprocess

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.errors import InputError
from lagfsi.run import ViewRequest, run_case
from lagfsi.run.live import PLAIN, LiveView
from lagfsi.validation.cases import data as builtin_case_dict

pytest.importorskip("pyvista")
iio = pytest.importorskip("imageio.v3")


@pytest.fixture(scope="module")
def xvfb():
    """A virtual X display for this module's tests (``:N``); skipped where Xvfb is missing
    (CI installs it)."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (Debian package xvfb)")
    r, w = os.pipe()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
        pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    try:
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def vessel(steps: int, every: int = 0) -> Case:
    """The paper's vessel, smaller (water radius 15 dx, wall 5 dx), at 1 atm."""
    d = copy.deepcopy(builtin_case_dict("vessel"))
    d["bodies"][0]["shape"].update(inner=0.351, outer=0.468)
    d["fluid_bodies"][0]["shape"]["radius"] = 0.351
    d["coupling"]["container"]["radius"] = 0.468
    d["simulation"]["steps"] = steps
    d["output"] = {"every": every, "vtk": False}
    return Case.from_dict(d)


def _colour_mask(img: np.ndarray, hex_colour: str, tol: int = 30) -> np.ndarray:
    rgb = np.array([int(hex_colour[k : k + 2], 16) for k in (1, 3, 5)])
    return np.all(np.abs(img[..., :3].astype(int) - rgb) < tol, axis=-1)


def test_the_live_window_under_xvfb_shows_the_water_inside_the_ring(tmp_path, monkeypatch, xvfb):
    monkeypatch.setenv("DISPLAY", xvfb)
    shot = tmp_path / "shot.png"
    view = ViewRequest(live=True, screenshot=str(shot), field="von_mises", fps=50.0)
    summary = run_case(vessel(400), str(tmp_path / "run"), quiet=True, view=view)
    assert summary["status"] == "finished"
    assert summary["view"]["window"] and summary["view"]["window_frames"] >= 2
    img = iio.imread(shot)
    assert img.shape[:2] == (768, 1024)
    water = _colour_mask(img, PLAIN["fluid"])
    background = np.all(img[..., :3] > 245, axis=-1)
    ring = ~water & ~background
    ring[:60, :] = False  # the caption
    ring[-110:, :] = False  # the colour bar
    assert water.sum() > 20_000 and ring.sum() > 20_000
    # the water is a disk in the middle, the ring around it: compare their centres and radii
    ys, xs = np.nonzero(water)
    yr, xr = np.nonzero(ring)
    assert abs(xs.mean() - xr.mean()) < 15 and abs(ys.mean() - yr.mean()) < 15
    r_water = np.hypot(xs - xs.mean(), ys - ys.mean()).max()
    r_ring = np.hypot(xr - xr.mean(), yr - yr.mean())
    assert np.median(r_ring) > r_water  # the ring's pixels lie outside the water's
    # radii in the set-up's ratio (outer / inner = 0.468 / 0.351), within a particle
    assert r_ring.max() / r_water == pytest.approx(0.468 / 0.351, abs=0.08)


def test_closing_the_window_ends_the_view_not_the_run(tmp_path, monkeypatch, xvfb):
    monkeypatch.setenv("DISPLAY", xvfb)
    real = LiveView.tick

    def tick(self):  # the user closes the window after its second frame
        real(self)
        if self.frames_drawn >= 2 and not self._gone:
            self.plotter.close()

    monkeypatch.setattr(LiveView, "tick", tick)
    movie = tmp_path / "run.gif"
    summary = run_case(vessel(400, every=50), str(tmp_path / "run"), quiet=True,
                       view=ViewRequest(live=True, movie=str(movie), fps=50.0))  # fmt: skip
    assert summary["status"] == "finished" and summary["step"] == 400
    assert "the window was closed; the run goes on" in open(tmp_path / "run" / "run.log").read()
    frames = iio.imread(movie, index=None)  # the frames until the window closed
    assert 1 <= frames.shape[0] < 9


def test_without_a_display_the_run_says_so_and_goes_on(tmp_path, monkeypatch, caplog):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    with caplog.at_level(logging.INFO):
        summary = run_case(vessel(10), str(tmp_path), quiet=True, view=ViewRequest(live=True))
    assert summary["status"] == "finished" and summary["step"] == 10
    assert not summary["view"]["window"]
    assert "no display" in open(tmp_path / "run.log").read()


def test_a_movie_has_one_frame_per_output_frame_and_needs_no_display(tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    movie = tmp_path / "run.gif"
    summary = run_case(vessel(40, every=10), str(tmp_path / "run"), quiet=True,
                       view=ViewRequest(movie=str(movie), field="pressure"))  # fmt: skip
    rows = open(tmp_path / "run" / "series.csv").read().splitlines()[1:]
    frames = iio.imread(movie, index=None)
    assert frames.shape[0] == len(rows) == summary["view"]["movie_frames"] == 5
    assert not (tmp_path / "run.partial.gif").exists()
    assert not np.array_equal(frames[0], frames[-1])  # the caption's time moved on


def test_bad_view_requests_name_the_field(tmp_path):
    with pytest.raises(InputError, match="field"):
        run_case(vessel(2), str(tmp_path / "a"), quiet=True, view=ViewRequest(field="heat"))
    with pytest.raises(InputError, match="movie"):
        run_case(vessel(2), str(tmp_path / "b"), quiet=True, view=ViewRequest(movie="run.avi"))
    # a field the run does not have: no material of the vessel can break
    with pytest.raises(InputError, match="field.*one of"):
        run_case(vessel(2), str(tmp_path / "c"), quiet=True,
                 view=ViewRequest(screenshot=str(tmp_path / "s.png"), field="damage"))  # fmt: skip
