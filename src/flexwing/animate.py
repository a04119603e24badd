"""Animation of a run: the deflected wing over time against the rigid wing (GIF or MP4)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib import animation  # noqa: E402

from .plots import run as pr  # noqa: E402


def has_ffmpeg() -> bool:
    return shutil.which("ffmpeg") is not None


def default_output(ds: xr.Dataset) -> Path:
    return Path(f"{ds.attrs.get('model', 'wing')}.{'mp4' if has_ffmpeg() else 'gif'}")


def frame_indices(ds: xr.Dataset, fps: int, speed: float, start=None, end=None,
                  max_frames: int = 400) -> np.ndarray:
    """Sample indices of the frames: ``speed`` simulated seconds per second at ``fps``."""
    if fps < 1:
        raise ValueError(f"--fps = {fps}: must be an integer >= 1")
    if not speed > 0:
        raise ValueError(f"--speed = {speed}: must be > 0")
    if max_frames < 2:
        raise ValueError(f"--max-frames = {max_frames}: must be >= 2")
    t = ds.time.values
    t0 = t[0] if start is None else float(start)
    t1 = t[-1] if end is None else float(end)
    if not (t[0] <= t0 < t1 <= t[-1] + 1e-12):
        raise ValueError(f"--start/--end: need {t[0]:g} <= start < end <= {t[-1]:g} s "
                         f"(got {t0:g}, {t1:g})")
    n = int(min(max_frames, max(2, math.floor((t1 - t0) / speed * fps) + 1)))
    times = np.linspace(t0, t1, n)
    return np.unique(np.clip(np.searchsorted(t, times), 0, t.size - 1))


def animate(ds: xr.Dataset, out: str | Path | None = None, *, fps: int = 25, speed: float = 0.5,
            start=None, end=None, max_frames: int = 400, dpi: int = 90) -> Path:
    """Write the animation to ``out`` (``.gif`` with Pillow, ``.mp4`` with ffmpeg)."""
    out = Path(out) if out else default_output(ds)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out {str(out)!r}: the animation must be a .gif or .mp4 file")
    if suffix == ".mp4" and not has_ffmpeg():
        raise ValueError(f"--out {str(out)!r}: writing mp4 needs ffmpeg, which is not installed; "
                         "use a .gif file instead")
    idx = frame_indices(ds, fps, speed, start, end, max_frames)
    x, y = ds.x.values, ds.y.values
    rx, ry = ds.rigid_x.values, ds.rigid_y.values
    t = ds.time.values
    points = list(ds.point.values)

    with plt.rc_context(pr.STYLE):
        fig, ax = plt.subplots(figsize=(7.2, 5.4))
        pr.frame_xy(ax, x, y, rx, ry)
        ax.plot(0, 0, "ko", ms=4)
        step = max(1, (idx[-1] - idx[0]) // 1500)  # faint paths, thinned: redrawn every frame
        sel = slice(idx[0], idx[-1] + 1, step)
        for j, p in enumerate(points):
            ax.plot(x[sel, j], y[sel, j], color=pr.POINT_COLORS.get(p, "0.5"), lw=0.6, alpha=0.35)
        (rigid,) = ax.plot([], [], color=pr.RIGID_COLOR, lw=2.4, solid_capstyle="round",
                           label="rigid wing (Eq. 1)")
        (inner,) = ax.plot([], [], color=pr.WING_COLOR, lw=2.6)
        (outer,) = ax.plot([], [], color=pr.WING_COLOR, lw=1.7, label="flexible wing")
        markers = [ax.plot([], [], "o", ms=6, mfc=pr.POINT_COLORS.get(p, "0.5"), mec="black",
                           mew=0.7, label=p, zorder=5)[0] for p in points]
        f_f = float(ds.attrs.get("flapping_frequency_hz", 0.0))
        label = pr.model_label(ds)

        def caption(i):
            return f"{label}: t = {t[i]:.3f} s" + (f", $\\tilde t$ = {t[i] * f_f:.2f}" if f_f else "")

        title = ax.set_title(caption(idx[-1]))
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        fig.tight_layout()
        def draw(k):
            i = idx[k]
            rigid.set_data([0.0, rx[i, -1]], [0.0, ry[i, -1]])
            inner.set_data([0.0, x[i, 0]], [0.0, y[i, 0]])
            outer.set_data(*pr.wing_shape(ds, int(i)))
            for j, m in enumerate(markers):
                m.set_data([x[i, j]], [y[i, j]])
            title.set_text(caption(i))
            return [rigid, inner, outer, title, *markers]

        if suffix == ".gif":
            writer = animation.PillowWriter(fps=fps)
        else:
            writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
        out.parent.mkdir(parents=True, exist_ok=True)
        with writer.saving(fig, str(out), dpi):  # one draw per frame (FuncAnimation draws ~3)
            for k in range(len(idx)):
                draw(k)
                writer.grab_frame()
        plt.close(fig)
    return out
