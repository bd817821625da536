"""The explorer's figure: |F_T| of three mount models, comfort, sag, modes, Campbell.

:class:`ExplorerFigure` draws a snapshot of the explorer (any object with the
attributes of :class:`mountopt.explorer.state.Snapshot`) into one matplotlib
figure on the Agg canvas and returns PNG bytes. Moving a slider only moves
lines: the axes, ticks and static shading are drawn once and restored from a
saved background (blitting), and the moving artists are drawn on top. When a
curve leaves its axis range, that axes alone gets a new range and is redrawn
into the background; a change of structure (mount model, constraint limits)
redraws the whole figure.

matplotlib is imported when a figure is created.
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np

__all__ = ["ExplorerFigure", "COMFORT_BANDS"]

COMFORT_BANDS = ((0.315, "#d8f0d8"), (0.63, "#eef6d0"), (1.0, "#fbf3c8"), (1.6, "#fde3c0"),
                 (2.5, "#f9cfc0"), (math.inf, "#f2b8b8"))
"""Upper limits [m/s²] and colours of the ISO 2631-1 Annex C comfort ranges."""
_COLORS = {"spring": "#1f77b4", "chain": "#d62728", "rod": "#2ca02c", "problem": "#9467bd"}
_OK, _BAD = "#2a7f2a", "#c0392b"
_RESONANCE_LINES = 24
"""Dashed lines kept for the mounts' internal resonances (their number varies with D, h)."""


def _db(level: Any) -> np.ndarray:
    """20·log10 of a level re 1 (floored at 1e-12)."""
    return 20.0 * np.log10(np.maximum(np.asarray(level, dtype=float), 1e-12))


class ExplorerFigure:
    """One figure of the explorer's views, redrawn by blitting.

    Parameters
    ----------
    mount_models : sequence of str
        The |F_T| curves (one line each).
    size : (float, float)
        Figure size [inch].
    dpi : float
    """

    def __init__(self, mount_models: Any, size: tuple[float, float] = (10.0, 6.4),
                 dpi: float = 80.0) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        self.fig = Figure(figsize=size, dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        gs = self.fig.add_gridspec(3, 2, height_ratios=(3.2, 1.0, 1.0), hspace=0.9, wspace=0.25,
                                   left=0.08, right=0.98, top=0.95, bottom=0.08)
        self.ax_force = self.fig.add_subplot(gs[0, 0])
        self.ax_campbell = self.fig.add_subplot(gs[0, 1])
        self.ax_comfort = self.fig.add_subplot(gs[1, 0])
        self.ax_sag = self.fig.add_subplot(gs[1, 1])
        self.ax_modes = self.fig.add_subplot(gs[2, :])
        self.mount_models = list(mount_models)
        self.lines = {m: self.ax_force.plot([], [], color=_COLORS.get(m, "k"), label=m,
                                            animated=True)[0] for m in self.mount_models}
        self.ax_force.set_yscale("log")
        self.ax_force.set_xlabel("f [Hz]")
        self.ax_force.legend(loc="lower right", fontsize=8)
        self.comfort_marker = self.ax_comfort.axvline(0.0, color="k", lw=3, animated=True)
        self.sag_bar = self.ax_sag.barh([0], [0.0], height=0.6, color=_OK, animated=True)[0]
        self.mode_lines = [self.ax_modes.axvline(0.0, color="k", lw=2, animated=True)
                           for _ in range(3)]
        self.campbell_artists: list[Any] = []
        self._colorbar: Any = None
        self._key: Any = None
        self._background: Any = None
        self.full_draws = 0
        self.axes_redraws = 0

    # ------------------------------------------------------------------ layout
    def _layout(self, snap: Any) -> None:
        """Axis ranges and static content of every view for ``snap`` (a full draw follows)."""
        for lay in (self._layout_force, self._layout_sag, self._layout_modes,
                    self._layout_campbell):
            lay(snap)
        self._layout_comfort(max(3.0, 2.0 * float(snap.comfort)))
        self._key = self._range_key(snap)

    def _layout_force(self, snap: Any) -> None:
        f = np.asarray(snap.frequency)
        ys = [np.asarray(v) for v in snap.force.values()]
        lo = min(float(np.min(y)) for y in ys)
        hi = max(float(np.max(y)) for y in ys)
        ax = self.ax_force
        ax.set_xlim(float(f[0]), float(f[-1]))
        ax.set_ylim(lo / 10.0, hi * 10.0)            # room to move before a rescale
        ax.set_ylabel(f"|F_T| [{snap.force_unit}]")
        ax.set_title("transmitted force to the frame", fontsize=10)
        for m, line in self.lines.items():
            line.set_linewidth(2.2 if m == snap.mount_model else 1.0)

    def _layout_sag(self, snap: Any) -> None:
        limit = snap.sag_limit
        top = max(2.5 * float(snap.sag), 1.6 * (limit or 0.0)) * 1e3
        a = self.ax_sag
        a.clear()
        a.set_xlim(0.0, top)
        a.set_ylim(-0.6, 0.6)
        a.set_yticks([])
        a.set_xlabel("static sag [mm]")
        a.set_title("static sag against its limit", fontsize=10)
        if limit is not None:
            a.axvline(limit * 1e3, color=_BAD, ls="--")
        a.add_patch(self.sag_bar)

    def _layout_modes(self, snap: Any) -> None:
        am = self.ax_modes
        am.clear()
        lo_w, hi_w = snap.mode_window
        fm = np.asarray(snap.modes)
        fmax = max(float(np.max(fm)) * 2.0, (hi_w or 0.0) * 2.0, 1.0)
        am.set_xlim(0.0, fmax)
        am.set_yticks([])
        am.set_xlabel("f [Hz]")
        am.set_title("powertrain rigid-body modes on the mounts (window of the problem)",
                     fontsize=10)
        am.axvspan(lo_w or 0.0, hi_w or fmax, color="#d8f0d8")
        for line in self.mode_lines:
            am.add_line(line)

    def _layout_comfort(self, top: float) -> None:
        a = self.ax_comfort
        a.clear()
        left = 0.0
        for hi, color in COMFORT_BANDS:
            a.axvspan(left, min(hi, top), color=color)
            left = hi
            if hi >= top:
                break
        a.set_xlim(0.0, top)
        a.set_yticks([])
        a.set_xlabel("a_w [m/s²] (ISO 2631-1 Wk)")
        a.set_title("ride comfort", fontsize=10)
        a.add_line(self.comfort_marker)

    def _layout_campbell(self, snap: Any) -> None:
        """Order lines (colour: the largest mount force in dB re 1 N), the band, the
        mounts' internal resonances and the explorer's speed."""
        a = self.ax_campbell
        a.clear()
        self.campbell_artists = []
        cv = snap.campbell
        if cv is None:
            a.set_xticks([])
            a.set_yticks([])
            a.text(0.5, 0.5, "Campbell diagram:\nthe vehicle has no motor orders",
                   ha="center", va="center", transform=a.transAxes, color="0.4")
            return
        f, V = np.asarray(cv["frequency"]), np.asarray(cv["road_speed"])
        db = _db(cv["level"])
        lo, hi = cv["band"]
        a.axvspan(lo, hi, color="0.93", zorder=0)
        top = hi * 1.25
        for k, fk in zip(cv["orders"], f):
            a.plot(fk, V, color="0.75", lw=0.6, zorder=1)
            j = int(np.searchsorted(fk, top)) - 1
            if 0 <= j < fk.size and fk[0] < top:
                a.annotate(f"{k:g}", (fk[j], V[j]), fontsize=7, color="0.3",
                           xytext=(2, -8), textcoords="offset points")
        vmax = float(np.ceil(np.max(db) / 10.0) * 10.0 + 10.0)
        sc = a.scatter(np.ravel(f), np.tile(V, f.shape[0]), c=np.ravel(db), s=14,
                       cmap="viridis", vmin=vmax - 80.0, vmax=vmax, zorder=2, animated=True)
        if self._colorbar is None:
            self._colorbar = self.fig.colorbar(sc, ax=a, pad=0.01, fraction=0.05)
            self._colorbar.set_label("max |F_S| [dB re 1 N]", fontsize=8)
        else:
            self._colorbar.update_normal(sc)
        a.set_xlim(0.0, top)
        a.set_ylim(0.0, float(V[-1]) * 1.02)
        a.set_xlabel("f [Hz]")
        a.set_ylabel("road speed [m/s]")
        a.set_title("Campbell diagram: motor orders (mount resonances dashed)", fontsize=10)
        self.campbell_artists = [sc, a.axhline(snap.speed, color="k", lw=1.2, animated=True)]
        self.campbell_artists += [a.axvline(0.0, color=_BAD, lw=0.9, ls="--", animated=True)
                                  for _ in range(_RESONANCE_LINES)]   # a pool: see update

    @staticmethod
    def _range_key(snap: Any) -> Any:
        cv = snap.campbell
        return (snap.mount_model, cv is None, snap.sag_limit, tuple(snap.mode_window))

    def _stale(self, snap: Any) -> list[Any]:
        """The axes whose range no longer holds ``snap``'s data, with their layouts."""
        out = []
        lo, hi = self.ax_force.get_ylim()
        ys = [np.asarray(v) for v in snap.force.values()]
        if min(float(np.min(y)) for y in ys) < lo or max(float(np.max(y)) for y in ys) > hi:
            out.append((self.ax_force, self._layout_force))
        if float(snap.comfort) > self.ax_comfort.get_xlim()[1]:
            out.append((self.ax_comfort,
                        lambda s: self._layout_comfort(max(3.0, 2.0 * float(s.comfort)))))
        if max(float(snap.sag), 0.0) * 1e3 > self.ax_sag.get_xlim()[1]:
            out.append((self.ax_sag, self._layout_sag))
        if float(np.max(snap.modes)) > self.ax_modes.get_xlim()[1]:
            out.append((self.ax_modes, self._layout_modes))
        return out

    def _redraw_axes(self, axes: list[Any]) -> None:
        """Redraw the static content of ``axes`` alone into the saved background."""
        from matplotlib.patches import Rectangle
        renderer = self.canvas.get_renderer()
        self.canvas.restore_region(self._background)
        for ax in axes:
            box = ax.get_tightbbox(renderer).padded(2.0)
            patch = Rectangle((box.x0, box.y0), box.width, box.height, transform=None,
                              facecolor=self.fig.get_facecolor(), edgecolor="none")
            patch.set_figure(self.fig)
            patch.draw(renderer)
            ax.draw(renderer)                        # animated artists are left out
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)

    # ------------------------------------------------------------------ drawing
    def _update_artists(self, snap: Any) -> None:
        f = np.asarray(snap.frequency)
        for m, line in self.lines.items():
            y = snap.force.get(m)
            line.set_data(f, np.asarray(y) if y is not None else np.full(f.shape, np.nan))
        self.comfort_marker.set_xdata([snap.comfort, snap.comfort])
        ok = snap.sag_limit is None or snap.sag <= snap.sag_limit
        self.sag_bar.set_width(max(float(snap.sag), 0.0) * 1e3)
        self.sag_bar.set_color(_OK if ok else _BAD)
        lo_w, hi_w = snap.mode_window
        for line, fm in zip(self.mode_lines, np.asarray(snap.modes)):
            inside = (lo_w is None or fm >= lo_w) and (hi_w is None or fm <= hi_w)
            line.set_xdata([fm, fm])
            line.set_color(_OK if inside else _BAD)
        if self.campbell_artists:
            cv = snap.campbell
            self.campbell_artists[0].set_array(np.ravel(_db(cv["level"])))
            self.campbell_artists[1].set_ydata([snap.speed, snap.speed])
            res = np.asarray(cv["resonances"])[:_RESONANCE_LINES]
            for i, line in enumerate(self.campbell_artists[2:]):
                x = res[i] if i < res.size else np.nan       # unused lines draw nothing
                line.set_xdata([x, x])

    def _animated(self) -> list[tuple[Any, Any]]:
        out = [(self.ax_force, line) for line in self.lines.values()]
        out += [(self.ax_comfort, self.comfort_marker), (self.ax_sag, self.sag_bar)]
        out += [(self.ax_modes, line) for line in self.mode_lines]
        out += [(self.ax_campbell, a) for a in self.campbell_artists]
        return out

    def draw(self, snap: Any) -> bytes:
        """Draw ``snap`` and return the figure as PNG bytes."""
        if self._background is None or self._key != self._range_key(snap):
            self._layout(snap)
            self.canvas.draw()                       # animated artists are left out
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
            self.full_draws += 1
        elif stale := self._stale(snap):
            for _, lay in stale:
                lay(snap)
            self._redraw_axes([ax for ax, _ in stale])
            self.axes_redraws += 1
        else:
            self.canvas.restore_region(self._background)
        self._update_artists(snap)
        for ax, artist in self._animated():
            ax.draw_artist(artist)
        return self.png()

    def png(self) -> bytes:
        """The canvas as PNG (fast zlib level: the image changes on every move)."""
        from PIL import Image
        w, h = self.canvas.get_width_height()
        im = Image.frombuffer("RGBA", (w, h), self.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        buf = io.BytesIO()
        im.convert("RGB").save(buf, format="PNG", compress_level=1)
        return buf.getvalue()
