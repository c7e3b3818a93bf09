"""Pictures of the deformed film from a results directory (pyvista, off-screen).

Pictures are made from the written VTU frames (``film.pvd``), so the same
code serves ``lcfilm run --pictures`` at the end of a run and ``lcfilm
render`` on a finished one, in serial or under MPI (rank 0 renders). On a
machine without a display, an Xvfb server is started when VTK needs one.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scene import PICTURE_FIELDS
from .records import read_steps

logger = logging.getLogger(__name__)

# PICTURE_FIELDS name → (cell or point data, colour-bar title)
FIELDS = dict(zip(PICTURE_FIELDS, (
    ("curvature", "1/r_c (1/mm)"),
    ("temperature", "temperature (°C)"),
    ("director_tilt_deg", "director tilt (°)"),
    ("displacement", "|displacement| (mm)"),
    ("ply", "ply"),
    ("gaussian_curvature", "Gaussian curvature (1/mm²)"),
)))


@dataclass(frozen=True)
class Frame:
    index: int
    temperature: float
    path: Path


def frames(results: Path) -> list[Frame]:
    """The written frames of a results directory, in order: the degree-2 ones (``film_p2.pvd``, curved
    cells) where they exist, else the vertex ones (``film.pvd``)."""
    collection = results / "film_p2.pvd"
    if not collection.exists():
        collection = results / "film.pvd"
    if not collection.exists():
        raise FileNotFoundError(f"{results}/film.pvd does not exist: run with [output] vtk = true")
    root = ElementTree.parse(collection).getroot()
    found = [Frame(i, float(d.get("timestep")), results / d.get("file")) for i, d in enumerate(root.iter("DataSet"))]
    if not found:
        raise ValueError(f"{collection} lists no frames")
    return found


def select(available: list[Frame], wanted) -> list[Frame]:
    """Frames for ``wanted``: "last", "first", "all", or temperatures (the nearest written frame each)."""
    chosen: list[Frame] = []
    for item in wanted or ["last"]:
        if item == "last":
            picks = [available[-1]]
        elif item == "first":
            picks = [available[0]]
        elif item == "all":
            picks = available
        else:
            picks = [min(available, key=lambda f: (abs(f.temperature - float(item)), -f.index))]
        chosen.extend(f for f in picks if f not in chosen)
    return sorted(chosen, key=lambda f: f.index)


def _pyvista():
    try:
        import pyvista
    except ImportError as error:  # pragma: no cover - make setup installs it
        raise RuntimeError("pictures need pyvista (installed by `make setup`)") from error
    pyvista.OFF_SCREEN = True
    if not os.environ.get("DISPLAY") and not _vtk_renders_headless():
        _start_xvfb()
    return pyvista


def _vtk_renders_headless() -> bool:
    """True for VTK builds that need no X server (OSMesa or EGL)."""
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (registers the concrete window class)
    from vtkmodules.vtkRenderingCore import vtkRenderWindow

    name = vtkRenderWindow().GetClassName()
    return "OSMesa" in name or "EGL" in name


_XVFB: subprocess.Popen | None = None


def _start_xvfb() -> None:
    """An Xvfb server on a free display number for this process (stopped when it exits)."""
    global _XVFB
    if _XVFB is not None:
        return
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise RuntimeError("no display and no Xvfb: install xvfb (make setup does) or run under xvfb-run")
    for number in range(90 + os.getpid() % 100, 400):
        if Path(f"/tmp/.X{number}-lock").exists():
            continue
        process = subprocess.Popen([xvfb, f":{number}", "-screen", "0", "1600x1200x24", "-nolisten", "tcp"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(50):
            if Path(f"/tmp/.X11-unix/X{number}").exists() or process.poll() is not None:
                break
            time.sleep(0.1)
        if process.poll() is None:
            os.environ["DISPLAY"] = f":{number}"
            _XVFB = process
            import atexit

            atexit.register(process.terminate)
            return
    raise RuntimeError("could not start Xvfb")


@dataclass
class _Scene:
    """What a picture shows: the deformed film, coloured, and the flat reference outline."""

    deformed: object
    outline: object
    scalars: str
    title: str

    def values(self) -> np.ndarray:
        data = self.deformed.cell_data.get(self.scalars)
        return np.asarray(data if data is not None else self.deformed.point_data[self.scalars])


def _prepare(pv, frame: Frame, field: str) -> _Scene:
    if field not in FIELDS:
        raise ValueError(f"field: expected one of {', '.join(FIELDS)}, got {field!r}")
    name, title = FIELDS[field]
    grid = pv.read(frame.path)
    displacement = np.asarray(grid.point_data["displacement"])
    deformed = grid.copy()
    deformed.points = np.asarray(grid.points) + displacement
    if field == "displacement":
        deformed.point_data["|displacement|"] = np.linalg.norm(displacement, axis=1)
        name = "|displacement|"
    elif name not in deformed.cell_data:
        raise ValueError(f"field {field!r}: {frame.path.name} has no {name!r} data")
    outline = grid.extract_surface().extract_feature_edges(boundary_edges=True, feature_edges=True,
                                                           manifold_edges=False, non_manifold_edges=False,
                                                           feature_angle=60.0)
    # Degree-2 cells are drawn curved: their faces subdivided three times.
    return _Scene(deformed.extract_surface(nonlinear_subdivision=3), outline, name, title)


def _picture(pv, scene: _Scene, temperature: float, limits, size, path: Path | None = None,
             clock: bool = False) -> np.ndarray:
    """Draw one frame off-screen; save it to ``path`` when given; return the image. ``clock``: the frame's
    label is a time (a dynamic run), not a temperature."""
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.add_mesh(scene.outline, color="grey", line_width=1.5, opacity=0.7)
    plotter.add_mesh(scene.deformed, scalars=scene.scalars, cmap="viridis", smooth_shading=False, clim=limits,
                     scalar_bar_args={"title": scene.title, "vertical": True, "fmt": "%.3g",
                                      "position_x": 0.84, "position_y": 0.15, "height": 0.7, "width": 0.06,
                                      "title_font_size": 18, "label_font_size": 16})
    label = f"t = {temperature:.4g} s" if clock else f"T = {temperature:.4g} °C"
    plotter.add_text(label, position="upper_left", font_size=12)
    plotter.set_background("white")
    # Frame the film whatever its shape: an oblique view of everything, zoomed to fit.
    plotter.view_isometric()
    plotter.camera.elevation = -10.0
    plotter.reset_camera(bounds=_union_bounds(scene.deformed.bounds, scene.outline.bounds))
    plotter.camera.zoom(0.95)
    image = np.asarray(plotter.screenshot(str(path) if path is not None else None, return_img=True))
    plotter.close()
    return image


def _union_bounds(a, b):
    return [min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]), min(a[4], b[4]), max(a[5], b[5])]


def _field_limits(scenes: list[_Scene], field: str) -> tuple[float, float]:
    """One colour scale for a sequence: the range over its frames (curvatures: 1st to 99th percentile)."""
    data = np.concatenate([scene.values() for scene in scenes])
    lo, hi = np.percentile(data, [1, 99]) if field in ("curvature", "gaussian_curvature") else (data.min(),
                                                                                                   data.max())
    return (float(lo), float(hi)) if hi > lo else (float(lo) - 0.5, float(lo) + 0.5)


def render(results: str | Path, wanted=None, field: str = "curvature", size=(1200, 900), animate: bool = False,
           directory: str | Path | None = None, every: int = 1) -> list[Path]:
    """PNGs of the chosen frames (and, with ``animate``, a GIF/MP4 of every ``every``-th frame and the last);
    returns the paths."""
    if not (isinstance(every, int) and not isinstance(every, bool) and every >= 1):
        raise ValueError(f"every: expected a whole number of frames >= 1, got {every!r}")
    results = Path(results)
    pv = _pyvista()
    out = Path(directory) if directory is not None else results / "pictures"
    out.mkdir(parents=True, exist_ok=True)
    written_frames = frames(results)
    chosen = select(written_frames, wanted)
    available = written_frames[::every] + ([written_frames[-1]] if (len(written_frames) - 1) % every else [])
    clock = _dynamic(results)
    tick = time.perf_counter()
    # Each frame is read and prepared once, for the colour scale and for its picture(s).
    needed = {f.index: f for f in (available + chosen if animate else chosen)}
    scenes = {index: _prepare(pv, frame, field) for index, frame in needed.items()}
    limits = _field_limits(list(scenes.values()), field)
    written = []
    for frame in chosen:
        path = out / f"film_{field}_{frame.index:04d}.png"
        _picture(pv, scenes[frame.index], frame.temperature, limits, size, path, clock=clock)
        written.append(path)
    logger.info("rendered %d picture(s) in %.1f s: %s", len(written), time.perf_counter() - tick,
                ", ".join(p.name for p in written))
    if animate:
        images = [_picture(pv, scenes[f.index], f.temperature, limits, size, clock=clock) for f in available]
        written.append(_animate(images, field, out))
    return written


def _dynamic(results: Path) -> bool:
    """Frames of a dynamic run are labelled by time: its summary has a ``dynamics`` record once the run has
    ended, and its steps a kinetic energy while it runs."""
    try:
        summary = json.loads((results / "summary.json").read_text())
    except (OSError, ValueError):
        return False
    steps = read_steps(results, summary) or [{}]
    return summary.get("dynamics") is not None or "kinetic_energy" in steps[-1]


def _animate(images: list[np.ndarray], field: str, out: Path) -> Path:
    """An MP4 where ffmpeg is installed, else a GIF (Pillow), of the frames' images."""
    from PIL import Image

    tick = time.perf_counter()
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg:
        path = out / f"film_{field}.mp4"
        with tempfile.TemporaryDirectory() as tmp:
            for i, image in enumerate(images):
                Image.fromarray(image).save(Path(tmp) / f"{i:04d}.png")
            subprocess.run([ffmpeg, "-y", "-loglevel", "error", "-framerate", "4", "-i", str(Path(tmp) / "%04d.png"),
                            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", str(path)], check=True)
    else:
        path = out / f"film_{field}.gif"
        pictures = [Image.fromarray(image).convert("P", palette=Image.ADAPTIVE) for image in images]
        pictures[0].save(path, save_all=True, append_images=pictures[1:], duration=400, loop=0)
    logger.info("animation of %d frames in %.1f s: %s", len(images), time.perf_counter() - tick, path.name)
    return path
