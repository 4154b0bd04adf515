"""Animations of a run: GIF (through Pillow) or MP4 (H.264 through imageio-ffmpeg, the
extra ``[video]``), with progress per frame.

Fast by drawing as little as possible: the world, the goals and starts, the axes and the
legend are drawn once; each frame restores that picture, adds only the trails' new
segments (the trails accumulate in the restored picture, so a frame costs the same at the
end of a long run as at its start), then the robots, their rings, the games' links and the
clock (``blit``-style, on the Agg canvas directly); GIF frames share one palette.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from ..core.errors import InputError
from ..io.files import atomic_write
from .style import LABEL_MAX, MARK, figure_size, legend_handles, robot_colors
from .trajectories import draw_markers, draw_world, label_axes

__all__ = ["save_animation", "save_gif", "VIDEO_FORMATS", "require_format", "VideoError"]

VIDEO_FORMATS = ("mp4", "gif")
#: H.264 constant rate factor: 28 keeps thin trails and labels legible at a fraction of
#: the GIF's size (18 is "visually lossless", 51 the worst).
MP4_CRF = 28


class VideoError(InputError):
    """An animation format that cannot be written here (imageio-ffmpeg missing)."""


def require_format(fmt: str) -> None:
    """Raise ``VideoError`` (one line) if ``fmt`` cannot be written on this machine."""
    if fmt not in VIDEO_FORMATS:
        raise VideoError(f"unknown animation format {fmt!r}; choose mp4 or gif")
    if fmt == "mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise VideoError("MP4 needs imageio-ffmpeg: pip install 'fahpnav[video]' (or "
                             "write a GIF)") from None


def _ink(color) -> str:
    """Black or white, whichever reads on ``color`` (its relative luminance, Rec. 709)."""
    r, g, b, _ = to_rgba(color)
    return "black" if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.45 else "white"


class _Frames:
    """Renders frame ``f`` of a run as an (H, W, 3) uint8 array, in order."""

    def __init__(self, result, max_frames: int, dpi: int):
        s = self.s = result.scenario
        self.traj = traj = result.trajectories
        self.idx = np.unique(np.linspace(0, len(traj) - 1,
                                         min(max_frames, len(traj))).astype(int))
        w, h = figure_size(s.world.bounds, 6.0, extra_height=1.0)
        w, h = (2 * round(v * dpi / 2) / dpi for v in (w, h))  # even pixels (yuv420p)
        fig = self.fig = Figure(figsize=(w, h), dpi=dpi, layout="constrained")
        self.canvas = FigureCanvasAgg(fig)
        ax = self.ax = fig.subplots()
        draw_world(ax, s.world)
        label_axes(ax, s)
        colors = robot_colors(s.n)
        draw_markers(ax, s, colors)
        late = np.flatnonzero(~np.asarray(result.arrived, dtype=bool))
        events = result.collisions + result.obstacle_collisions
        heads = self.heads = getattr(result, "headings", None)
        kinds = {"path", "start", "goal", "game", "robot", "lidar"} \
            | ({"collision"} if events else set()) | ({"not_arrived"} if len(late) else set()) \
            | ({"heading"} if heads is not None else set())
        handles = legend_handles(kinds)
        fig.legend(*zip(*handles, strict=True), loc="outside lower center", ncol=3,
                   fontsize=7, frameon=False)
        radii = s.radii()
        start = traj[0]
        face = [to_rgba(c, 0.8) for c in colors]
        self.disks = EllipseCollection(2 * radii, 2 * radii, 0, units="xy", offsets=start,
                                       offset_transform=ax.transData, facecolors=face,
                                       edgecolors="black", linewidths=0.0, zorder=5)
        ranges = 2 * np.array([r.lidar.range for r in s.robots])
        self.rings = EllipseCollection(ranges, ranges, 0, units="xy", offsets=start,
                                       offset_transform=ax.transData, facecolors="none",
                                       edgecolors=[to_rgba(c, 0.5) for c in colors],
                                       linewidths=0.5, linestyles=":", zorder=3)
        thin = 0.6 if s.n >= 40 else 1.0
        self.trail = LineCollection([], colors=colors, linewidths=thin, zorder=2)
        self.links = LineCollection([], colors="black", linewidths=0.6, alpha=0.7, zorder=6)
        # each robot's heading: a line on its outer half (its number is at the centre), in
        # the ink of its number; a unicycle turning in place shows only by it
        self.radii = radii
        self.noses = LineCollection([], colors=[_ink(c) for c in colors], linewidths=1.6,
                                    zorder=7)
        self.hits = ax.plot([], [], zorder=7, **MARK["collision"])[0]
        self.late = ax.plot([], [], zorder=7, **MARK["not_arrived"])[0]
        for col in (self.disks, self.rings, self.trail, self.links, self.noses):
            ax.add_collection(col, autolim=False)
        self.title = ax.set_title(self._clock(len(traj) - 1, 99), fontsize=9)
        # each robot's number on it, as the tables and the start and goal markers give it
        # (a new user could not tell the moving disks apart); few robots only, as there
        self.ids = [ax.text(start[i, 0], start[i, 1], str(i), fontsize=6, ha="center", va="center",
                            color=_ink(colors[i]), fontweight="bold", zorder=8)
                    for i in range(s.n if s.n <= LABEL_MAX else 0)]
        self.dynamic = (self.disks, self.rings, self.trail, self.links, self.noses, self.hits,
                        self.late, self.title, *self.ids)
        for a in self.dynamic:
            a.set_animated(True)
        self.canvas.draw()  # lays out once; the layout is then frozen for every frame
        fig.set_layout_engine("none")
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        self.colors = colors
        self.games: dict[int, list[list[int]]] = {}
        for k, members in getattr(result, "game_log", []):
            self.games.setdefault(int(k), []).append(list(members))
        self.events = sorted((min(int(round(ev["t"] / s.dt)), len(traj) - 1), i)
                             for ev in events for i in ev.get("robots", [ev.get("robot")]))
        self.late_ids = late
        self.planner = result.planner
        self.prev = 0

    def _clock(self, k: int, games: int) -> str:
        return (f"{self.s.name} - {getattr(self, 'planner', '')}   t = {k * self.s.dt:.1f} s"
                + (f"   {games} game(s)" if games else ""))

    @property
    def size(self) -> tuple[int, int]:
        return self.canvas.get_width_height()

    def render(self, f: int) -> np.ndarray:
        k, traj, draw = int(self.idx[f]), self.traj, self.ax.draw_artist
        self.canvas.restore_region(self.background)
        if k > self.prev:  # the trails' new segments, kept in the background
            seg = traj[self.prev:k + 1].transpose(1, 0, 2)  # (N, steps, 2)
            self.trail.set_segments(list(seg))
            draw(self.trail)
            hits = [traj[kk, i] for kk, i in self.events if self.prev < kk <= k]
            if hits:
                self.hits.set_data(*np.array(hits).T)
                draw(self.hits)
            self.background = self.canvas.copy_from_bbox(self.fig.bbox)
            self.prev = k
        elif f == 0:
            hits = [traj[kk, i] for kk, i in self.events if kk == 0]
            if hits:
                self.hits.set_data(*np.array(hits).T)
                draw(self.hits)
                self.background = self.canvas.copy_from_bbox(self.fig.bbox)
        games = self.games.get(k, [])
        playing = sorted({i for g in games for i in g})
        widths = np.zeros(self.s.n)
        widths[playing] = 2.0
        self.disks.set_offsets(traj[k])
        self.disks.set_linewidth(widths.tolist())
        self.rings.set_offsets(traj[k])
        self.links.set_segments([traj[k, [a, b]] for g in games for a in g for b in g
                                 if a < b])
        self.title.set_text(self._clock(k, len(games)))
        for a in (self.rings, self.disks, self.links, self.title):
            draw(a)
        if self.heads is not None:
            self.noses.set_segments(list(_noses(traj[k], self.heads[k], self.radii)))
            draw(self.noses)
        for i, label in enumerate(self.ids):
            label.set_position(traj[k, i])
            draw(label)
        if f == len(self.idx) - 1 and len(self.late_ids):
            self.late.set_data(traj[k, self.late_ids, 0], traj[k, self.late_ids, 1])
            draw(self.late)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _noses(centers, headings, radii) -> np.ndarray:
    """(N, 2, 2) each robot's heading line: from half its radius out to its rim."""
    u = np.stack([np.cos(headings), np.sin(headings)], axis=1) * radii[:, None]
    return np.stack([centers + 0.45 * u, centers + u], axis=1)


def save_animation(result, path, fmt: str | None = None, *, fps: int = 15,
                   max_frames: int = 200, dpi: int = 80, progress=None) -> Path:
    """Animate a run into ``path`` (format from ``fmt`` or the suffix: gif or mp4),
    written atomically: robots to scale with their sensing range and trails; robots whose
    move a game settled in that cycle have a thick black rim and are joined by thin lines;
    overlaps and robots that did not arrive are marked (``style``). ``progress(done,
    total)`` is called after each frame."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".").lower()
    require_format(fmt)
    frames = _Frames(result, max_frames, dpi)
    total = len(frames.idx)

    def each():
        for f in range(total):
            yield frames.render(f)
            if progress is not None:
                progress(f + 1, total)

    if fmt == "gif":
        _write_gif(each(), path, fps)
    else:
        _write_mp4(each(), path, fps, frames.size)
    return path


def save_gif(result, path, **kw) -> Path:
    """``save_animation`` as a GIF."""
    return save_animation(result, path, "gif", **kw)


def _write_gif(frames, path: Path, fps: int) -> None:
    from PIL import Image

    it = iter(frames)
    first = Image.fromarray(next(it)).quantize(colors=255, method=Image.Quantize.MEDIANCUT)

    def rest():  # every frame in the first one's palette: no per-frame palette search
        for rgb in it:
            yield Image.fromarray(rgb).quantize(palette=first, dither=Image.Dither.NONE)

    buf = io.BytesIO()
    first.save(buf, format="GIF", save_all=True, append_images=rest(),
               duration=round(1000 / fps), loop=0)
    with atomic_write(path, "wb") as fh:
        fh.write(buf.getvalue())


def _write_mp4(frames, path: Path, fps: int, size) -> None:
    import imageio_ffmpeg

    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.mp4")
    try:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), size, fps=fps, codec="libx264", quality=None, macro_block_size=1,
            ffmpeg_log_level="error", output_params=["-crf", str(MP4_CRF)])
        writer.send(None)
        try:
            for rgb in frames:
                writer.send(np.ascontiguousarray(rgb).tobytes())
        finally:
            writer.close()
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
