"""Pictures for the Blackjack lecture: value heatmaps, policy charts and learning curves.

The functions take the plain dictionaries a tabular Monte Carlo algorithm produces, keyed by
Blackjack observations ``(player_sum, dealer_card, usable_ace)``::

    V = {(13, 10, False): -0.29, ...}          # state -> value
    policy = {(13, 10, False): 1, ...}         # state -> action (0 = STICK, 1 = HIT)

``usable_ace`` may be ``0``/``1`` or ``False``/``True`` (they hash equal); sums, cards and actions
may be Python or NumPy integers. Every function returns a :class:`matplotlib.figure.Figure` and
never calls ``plt.show()`` or changes the matplotlib backend. The heatmap panels are
``HeatmapAxes``, matplotlib's Axes whose tick labels are plain texts (``ax.get_xticklabels()``
and ``ax.get_xticks()`` return them and their places) rather than ``Tick`` objects, drawn as
the outlines of their strings (one collection per panel, ``gid="tick-labels"``), as the cell
values are.

matplotlib is an optional extra, ``pip install "fastgym[plot]"`` (which also brings seaborn, the
lecture's own import; this module draws its heatmaps with matplotlib alone). It is imported when a
function is first called, so ``import fastgym.plot`` works without it. This module does not need
the compiled ``fastgym._core`` extension.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np

__all__ = [
    "plot_v",
    "plot_policy",
    "plot_learning_curve",
    "MissingStates",
    "CELL_VALUES_GID",
    "TICK_LABELS_GID",
    "DEALER_CARDS",
    "DEALER_LABELS",
    "STICK",
    "HIT",
]

#: Dealer showing card, in column order. ``1`` is the ace.
DEALER_CARDS: tuple[int, ...] = tuple(range(1, 11))
#: Tick labels for :data:`DEALER_CARDS`.
DEALER_LABELS: tuple[str, ...] = ("A",) + tuple(str(card) for card in DEALER_CARDS[1:])
#: Blackjack actions.
STICK, HIT = 0, 1
#: Player sums shown by default: the range of Sutton & Barto's Figures 5.1 and 5.2.
DEFAULT_SUMS = range(12, 22)

# Panels, left to right: the usable-ace value of the observation and the panel title.
_ACE_PANELS: tuple[tuple[int, str], ...] = ((1, "Usable ace"), (0, "No usable ace"))

# Colours. Values are drawn red (lose) .. white (0) .. blue (win), a colour-blind-safe diverging
# map; differences use a second diverging map so they are not mistaken for values.
_VALUE_CMAP = "RdBu"
_DIFF_CMAP = "PuOr_r"
_VALUE_LIMIT = 1.0  # Blackjack returns, hence values, lie in [-1, 1] (no natural-blackjack bonus).
_STICK_COLOUR = "#3b6ea5"
_HIT_COLOUR = "#f2b56b"
_MISSING_FACE = "#f4f4f4"
_MISSING_HATCH_COLOUR = "#c8c8c8"
_CELL_INCHES = 0.42  # side of one heatmap cell in the default figure size
_MISSING_LISTED = 8  # missing states named in the warning

# Two-sided 95% quantiles of Student's t for 1..30 degrees of freedom (any statistics table);
# above 30 the Cornish-Fisher expansion around the normal quantile is accurate to 1e-3.
_T975 = (
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
)  # fmt: skip
_Z975 = 1.959964

_INSTALL_HINT = 'fastgym.plot needs matplotlib, in the optional "plot" extra: pip install "fastgym[plot]"'


class MissingStates(UserWarning):
    """A value or policy dict lacks some of the chart's states (they are drawn hatched)."""


# --------------------------------------------------------------------------- lazy imports


def _pyplot():
    """Import pyplot on first use, with an install hint if matplotlib is missing."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise ImportError(f"{_INSTALL_HINT} ({exc})") from exc
    return plt


_FIGURE_CLASS = None


def _figure_class():
    """A Figure subclass that Jupyter shows exactly once, also when it is a cell's value.

    The notebook's inline backend draws every open pyplot figure when a cell ends, and a plain
    Figure returned as the cell's value is drawn a second time. This subclass draws itself as PNG
    when displayed and, under the inline backend, leaves pyplot (as the inline backend does after
    drawing), so it is drawn once however the cell uses it. Under other backends (Qt, ipympl, ...)
    a figure that pyplot still shows in its window is not drawn again in the cell.
    """
    global _FIGURE_CLASS
    if _FIGURE_CLASS is None:
        from matplotlib.figure import Figure

        class LectureFigure(Figure):
            """A :class:`matplotlib.figure.Figure` that Jupyter displays once.

            While such a figure is saved, a heatmap's tick labels (:class:`TickLabel`) are
            measured once per string, font, alignment and resolution, not each time the save
            asks for their boxes (twice each: the tight box, and the axis labels beside them).

            The heatmap figures of :func:`plot_v` and :func:`plot_policy` (``fixed_layout``:
            their axes are placed once, with no layout engine) are also drawn once, not twice,
            by ``savefig(..., bbox_inches="tight")`` to a PNG file of a plain Agg canvas (the
            pyplot Agg backend, the notebook's inline backend) at a given dpi: matplotlib first
            draws the whole figure with drawing switched off so that every artist updates its
            position, then measures it, then draws it. Nothing in a fixed layout moves at draw
            time (measuring the figure updates the ticks, titles and aspect itself), so this
            class measures it with the public ``Figure.get_tightbbox`` at the save's dpi, pads
            the box by ``pad_inches`` as matplotlib does, and saves that box: the same file,
            byte for byte, with one draw (:func:`_tight_box`). Every lecture figure (the
            learning curves too) writes PNG files of an Agg canvas at zlib's fastest level (the
            same pixels; a file about 8% larger for :func:`plot_v`, a third larger for the flat
            colours of :func:`plot_policy`) unless ``pil_kwargs`` says otherwise.
            """

            #: Set on the heatmap figures, whose axes :func:`_panel_axes` placed once.
            fixed_layout = False
            #: While the figure is saved, the layout boxes of its :class:`TickLabel` texts.
            text_boxes = None

            def savefig(self, fname, *, transparent=None, **kwargs) -> None:
                png = _agg_saves_png(self, fname, kwargs)
                if "pil_kwargs" not in kwargs and png:
                    kwargs["pil_kwargs"] = {"compress_level": _PNG_COMPRESS_LEVEL}
                self.text_boxes = {}  # while saving: TickLabel's layout boxes (nothing moves meanwhile)
                try:
                    if png and self.fixed_layout and self.get_layout_engine() is None:
                        box = _tight_box(self, kwargs)
                        if box is not None:
                            kwargs["bbox_inches"] = box
                    super().savefig(fname, transparent=transparent, **kwargs)
                finally:
                    del self.text_boxes

            def _ipython_display_(self) -> None:
                import io

                import matplotlib
                import matplotlib.pyplot as plt
                from IPython.display import display

                # pyplot's: closing a figure takes its manager from its canvas.
                manager = getattr(self.canvas, "manager", None)
                managed = manager is not None and plt.fignum_exists(manager.num)
                if managed:
                    if "inline" in str(matplotlib.get_backend()):
                        plt.close(self)  # else the end-of-cell flush would draw it again
                    elif matplotlib.is_interactive():
                        return  # shown in its own window already
                buffer = io.BytesIO()
                self.savefig(buffer, format="png", bbox_inches="tight")
                # PNG for notebooks, the usual repr for terminals.
                display({"image/png": buffer.getvalue(), "text/plain": repr(self)}, raw=True)

        LectureFigure.__module__ = __name__
        LectureFigure.__qualname__ = "LectureFigure"
        _FIGURE_CLASS = LectureFigure
    return _FIGURE_CLASS


#: zlib's level for the PNG files of the lecture's figures: the fastest. The pixels are the same
#: at any level; PIL's default (6) takes a third to a half longer for a file 8-25% smaller.
_PNG_COMPRESS_LEVEL = 1


def _agg_saves_png(fig, fname, kwargs) -> bool:
    """Whether ``fig.savefig(fname, **kwargs)`` writes a PNG file with the Agg canvas (whose
    ``print_png`` takes ``pil_kwargs``; a cairo canvas's does not): the figure's canvas is Agg's
    (pyplot's Agg, QtAgg, TkAgg, the notebook's inline backend) and no ``backend`` is asked for.
    The format by matplotlib's rule: the format given, else the file name's extension, else
    ``rcParams["savefig.format"]``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if kwargs.get("backend") is not None or not isinstance(fig.canvas, FigureCanvasAgg):
        return False
    fmt = kwargs.get("format")
    if fmt is None:
        import matplotlib

        if isinstance(fname, (str, os.PathLike)) and os.path.splitext(os.fspath(fname))[1]:
            fmt = os.path.splitext(os.fspath(fname))[1][1:]
        else:
            fmt = matplotlib.rcParams["savefig.format"]
    return str(fmt).lower() == "png"


def _tight_box(fig, kwargs):
    """The box ``fig.savefig(**kwargs)`` saves for ``bbox_inches="tight"`` (``kwargs`` also
    holding a numeric ``dpi``, or ``rcParams["savefig.dpi"]`` one), in inches: the figure's
    tight box measured by the public ``Figure.get_tightbbox`` with the Agg renderer of the
    save's resolution (``FigureCanvasAgg.get_renderer``), padded by ``pad_inches`` (default
    ``rcParams["savefig.pad_inches"]``), as matplotlib's ``savefig`` documents it. None (the
    save then measures the figure itself, after its first pass) for any other save: no
    "tight", a canvas that is not exactly Agg's (a GUI canvas, whose window the dpi change
    would resize), or ``dpi="figure"``, whose resolution matplotlib may take from elsewhere."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    bbox = kwargs.get("bbox_inches")
    if bbox is None:
        bbox = matplotlib.rcParams["savefig.bbox"]
    if not (isinstance(bbox, str) and bbox == "tight") or type(fig.canvas) is not FigureCanvasAgg:
        return None
    dpi = kwargs.get("dpi")
    if dpi is None:
        dpi = matplotlib.rcParams["savefig.dpi"]
    if isinstance(dpi, str):
        return None
    pad = kwargs.get("pad_inches")
    if pad is None or (isinstance(pad, str) and pad == "layout"):  # "layout": no layout engine here
        pad = matplotlib.rcParams["savefig.pad_inches"]
    original = fig.dpi
    fig.dpi = dpi
    try:
        box = fig.get_tightbbox(fig.canvas.get_renderer(), bbox_extra_artists=kwargs.get("bbox_extra_artists"))
    finally:
        fig.dpi = original
    return box.padded(pad)


def __getattr__(name: str):
    # Lets pickle find the lazily defined figure class as ``fastgym.plot.LectureFigure``.
    if name == "LectureFigure":
        return _figure_class()
    if name == "HeatmapAxes":
        return _heatmap_axes_class()
    if name == "TickLabel":
        return _tick_label_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _new_figure(figsize: tuple[float, float], layout: str | None = "constrained"):
    """A pyplot figure of the lecture's class. The heatmap figures pass ``layout=None``: they
    place their axes once themselves (:func:`_panel_axes`), as no layout engine needs to
    measure their hundreds of texts again at every draw."""
    plt = _pyplot()
    fig = plt.figure(FigureClass=_figure_class(), figsize=figsize, layout=layout)
    fig.fixed_layout = layout is None
    return fig


def _root_figure(artist):
    """The top-level Figure of an Axes, Figure or SubFigure (matplotlib 3.7 .. 3.11)."""
    try:
        return artist.get_figure(root=True)
    except TypeError:  # matplotlib < 3.10: no ``root`` argument, ``.figure`` is the root
        return artist.figure


# --------------------------------------------------------------------------- tables -> grids


def _state_key(key: Any, what: str) -> tuple[int, int, int]:
    """``(player_sum, dealer_card, usable_ace)`` with plain ints, ace as 0/1."""
    try:
        player_sum, dealer_card, usable_ace = key
        player_sum, dealer_card = int(player_sum), int(dealer_card)
        ace = int(usable_ace)
    except (TypeError, ValueError):
        raise ValueError(
            f"{what} keys must be Blackjack observations (player_sum, dealer_card, usable_ace); got {key!r}"
        ) from None
    if ace not in (0, 1):
        raise ValueError(f"usable_ace in {what} key {key!r} must be 0/1 or False/True, got {usable_ace!r}")
    return player_sum, dealer_card, ace


def _as_value(value: Any, key: Any) -> float:
    array = np.asarray(value)
    if array.size != 1:
        raise ValueError(
            f"V[{key!r}] must be one number, got an array of shape {array.shape}; "
            "for action values Q use e.g. {s: max(q) for s, q in Q.items()}"
        )
    return float(array.reshape(()))


def _as_action(value: Any, key: Any) -> float:
    array = np.asarray(value)
    if array.size == 1:
        action = array.reshape(()).item()
        if action in (STICK, HIT):  # also accepts True/False and 0.0/1.0
            return float(action)
    raise ValueError(f"policy[{key!r}] must be an action, {STICK} (STICK) or {HIT} (HIT); got {value!r}")


def _check_sums(sums: Any) -> list[int]:
    rows = [int(s) for s in sums]
    if not rows:
        raise ValueError("sums must contain at least one player sum")
    if rows != sorted(set(rows)):
        raise ValueError(f"sums must be increasing and distinct, got {list(sums)!r}")
    return rows


def _grids(table: Mapping, sums: list[int], convert, what: str) -> dict[int, np.ndarray]:
    """One ``len(sums) x 10`` array per usable-ace value; row i is ``sums[i]``; NaN = missing.

    An empty table, or one with no state on the chart, is an error (there is nothing to draw);
    a table that lacks some of the chart's states draws them hatched and warns, naming them.
    """
    if not isinstance(table, Mapping):
        raise TypeError(f"{what} must be a dict keyed by Blackjack observations, got {type(table).__name__}")
    noun = "action" if what == "policy" or what.endswith("policy") else "value"
    chart = f"player sums {sums[0]}..{sums[-1]} by dealer cards A..10, with and without a usable ace"
    if not table:
        raise ValueError(
            f"{what} is empty: there is no state {noun} to draw "
            f"(expected a dict {{(player_sum, dealer_card, usable_ace): {noun}}} over the {chart})"
        )
    row_of = {s: i for i, s in enumerate(sums)}
    grids = {ace: np.full((len(sums), len(DEALER_CARDS)), np.nan) for ace, _ in _ACE_PANELS}
    off_chart: list[int] = []
    for key, value in table.items():
        player_sum, dealer_card, ace = _state_key(key, what)
        row = row_of.get(player_sum)
        if row is None or not 1 <= dealer_card <= len(DEALER_CARDS):
            off_chart.append(player_sum)  # outside the chart (e.g. sums below 12, or terminal sums above 21)
            continue
        grids[ace][row, dealer_card - 1] = convert(value, key)
    if len(off_chart) == len(table):
        raise ValueError(
            f"none of the {len(table)} states of {what} is on the chart ({chart}): its player sums run "
            f"{min(off_chart)}..{max(off_chart)}; pass sums= to show those"
        )
    missing = [
        (sums[int(row)], int(col) + 1, ace)
        for ace, _ in _ACE_PANELS
        for row, col in zip(*np.nonzero(np.isnan(grids[ace])))
    ]
    if missing:
        shown = ", ".join(str(state) for state in sorted(missing)[:_MISSING_LISTED])
        more = f" and {len(missing) - _MISSING_LISTED} more" if len(missing) > _MISSING_LISTED else ""
        warnings.warn(
            f"{what} has no {noun} for {len(missing)} of the {2 * len(sums) * len(DEALER_CARDS)} states on "
            f"the chart, drawn hatched: {shown}{more}",
            MissingStates,
            stacklevel=3,
        )
    return grids


# --------------------------------------------------------------------------- drawing helpers


def _relative_luminance(rgba: np.ndarray) -> np.ndarray:
    """W3C relative luminance of RGBA rows (sRGB channels linearised, then weighted)."""
    rgb = np.asarray(rgba, dtype=float)[:, :3]
    linear = np.where(rgb <= 0.03928, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    return linear @ np.array([0.2126, 0.7152, 0.0722])


def _heatmap(ax, data: np.ndarray, sums: list[int], *, cmap, vmin, vmax, annot, fmt, title):
    """One heatmap panel: dealer card across, player sum increasing upwards, missing hatched.

    The picture is the one ``seaborn.heatmap(..., square=True, linewidths=0.5)`` draws (cells
    with white edges, no spines, ticks at the cell centres, each value written in dark grey or
    white, whichever reads better on its colour), drawn directly with matplotlib: seaborn
    draws the whole figure once per heatmap to see whether tick labels overlap, which makes a
    figure of six annotated heatmaps take tens of seconds. The values are written as the
    outlines of their text (:func:`_cell_values`), the same glyphs and places as seaborn's
    texts, rasterised as shapes instead of hinted glyph bitmaps. The tick labels are plain
    texts at the tick labels' places, with no ``Tick`` made (:func:`_tick_labels`), drawn as
    outlines too: the same strings and places as ticks of length 0 with labels, differing
    within anti-aliasing.
    """
    from matplotlib import colormaps

    n_rows, n_cols = data.shape
    for spine in ax.spines.values():
        spine.set_visible(False)
    mesh = ax.pcolormesh(
        np.ma.masked_where(np.isnan(data), data),
        cmap=colormaps[cmap] if isinstance(cmap, str) else cmap,
        vmin=vmin,
        vmax=vmax,
        linewidths=0.5,
        edgecolor="white",
    )
    ax.set(xlim=(0, n_cols), ylim=(0, n_rows))  # row 0 (smallest sum) at the bottom, as in the book
    ax.set_aspect("equal")
    _tick_labels(ax, list(DEALER_LABELS), [str(s) for s in sums])
    ax.set_xlabel("Dealer showing")
    ax.set_ylabel("Player sum")
    if annot:
        mesh.update_scalarmappable()
        dark = _relative_luminance(mesh.get_facecolors()) > 0.408
        zero = f"{0:{fmt.lstrip('+')}}"
        cells, strings, colours = [], [], []
        for (row, col), value in np.ndenumerate(data):
            if np.isnan(value):
                continue
            text = f"{value:{fmt}}"
            if text.lstrip("+-") == zero:  # "-0.00" and "+0.00" read as a sign that is not there
                text = zero
            cells.append((col + 0.5, row + 0.5))
            strings.append(text)
            colours.append(".15" if dark[row * n_cols + col] else "w")
        if cells:
            ax.add_collection(_cell_values(ax, cells, strings, colours), autolim=False)
    missing = int(np.isnan(data).sum())
    if missing:
        # Missing cells are not drawn; the hatched background shows through.
        ax.patch.set_facecolor(_MISSING_FACE)
        ax.patch.set_hatch("///")
        ax.patch.set_edgecolor(_MISSING_HATCH_COLOUR)
        if hasattr(ax.patch, "set_hatchcolor"):  # matplotlib >= 3.10
            ax.patch.set_hatchcolor(_MISSING_HATCH_COLOUR)
        title = f"{title}\n({missing} state{'s' if missing != 1 else ''} missing, hatched)"
    # At a fixed height (where automatic placement puts it, with no ticks on top): automatic
    # placement measures the tick labels of the axes at every draw.
    ax.set_title(title, fontsize=11, y=1.0)
    return mesh


#: Size of a heatmap's tick labels, in points.
_TICK_LABEL_SIZE = 9


def _tick_labels(ax, x_labels: list[str], y_labels: list[str]) -> None:
    """Label the columns and rows of heatmap axes ``ax`` (a :func:`_heatmap_axes_class`; other
    axes get matplotlib's ticks) at the cell centres, as ``ax.set_xticks(centres, labels=...)``
    with ticks of length 0 would, but with one plain :class:`~matplotlib.text.Text` per label
    instead of a ``Tick`` (three lines and two texts each, made, copied and updated at every
    draw; most of the time it takes to build a heatmap figure). Each text has a tick label's
    properties (size, colour, pad, alignment, transform) and so the same box; the axes draws
    them as their outlines, in one collection (:func:`_outline_tick_labels`: a text drawn by
    FreeType is laid out and rasterised at every draw, about a millisecond a text here, most
    of a save's time); the axis labels are placed where matplotlib
    places them, below (left of) the labels' boxes and the spine by ``labelpad``, at every
    draw and measurement (:meth:`HeatmapAxes._place_axis_labels`). ``ax.get_xticklabels()``,
    ``get_yticklabels()``, ``get_xticks()`` and ``get_yticks()`` return these labels and their
    positions."""
    import matplotlib as mpl
    from matplotlib.collections import PathCollection
    from matplotlib.transforms import IdentityTransform, blended_transform_factory

    if not isinstance(ax, _heatmap_axes_class()):  # other axes: matplotlib's ticks
        ax.tick_params(axis="both", length=0, labelsize=_TICK_LABEL_SIZE, bottom=False, left=False)
        ax.tick_params(axis="y", labelrotation=0)
        ax.set_xticks(np.arange(len(x_labels)) + 0.5, labels=x_labels)
        ax.set_yticks(np.arange(len(y_labels)) + 0.5, labels=y_labels, verticalalignment="center")
        return
    ax.set_xticks([])
    ax.set_yticks([])
    rc: Any = mpl.rcParams  # looked up by computed names
    made = []
    for name, labels in (("xtick", x_labels), ("ytick", y_labels)):
        pad = rc[f"{name}.major.pad"]  # plus the tick's length (0) times its direction's factor
        colour = rc[f"{name}.labelcolor"]
        if isinstance(colour, str) and colour == "inherit":
            colour = rc[f"{name}.color"]
        if name == "xtick":
            transform, va, ha = ax.get_xaxis_text1_transform(pad)
        else:
            transform, _, ha = ax.get_yaxis_text1_transform(pad)
            va = "center"
        texts = []
        for i, label in enumerate(labels):
            x, y = (i + 0.5, 0) if name == "xtick" else (0, i + 0.5)
            text = _tick_label_class()(
                x,
                y,
                label,
                fontsize=_TICK_LABEL_SIZE,
                color=colour,
                rotation=0,
                verticalalignment=va,
                horizontalalignment=ha,
                transform=transform,
                clip_on=False,
            )
            ax.add_artist(text)  # clip_on=False: the axes' clip path it gets does not clip it
            texts.append(text)
        made.append(texts)
    ax.tick_texts = (tuple(made[0]), tuple(made[1]))
    # Drawn, as outlines, by one collection (filled at each draw from the labels' boxes); the
    # texts stay the labels, measured as before, and draw nothing themselves.
    outlines = PathCollection(
        [],
        sizes=[1.0],  # paths in points, scaled by dpi / 72 as text is
        offsets=np.zeros((0, 2)),
        offset_transform=IdentityTransform(),
        transform=IdentityTransform(),
        edgecolors="none",
        linewidths=0.0,
        zorder=3,  # as text
        gid=TICK_LABELS_GID,
        clip_on=False,
    )
    outlines.set_in_layout(False)  # the texts are measured in its place
    ax.add_collection(outlines, autolim=False)
    ax.tick_outlines = outlines
    # The axis labels keep matplotlib's transforms; their positions are set at each draw.
    ax.xaxis.set_label_coords(0.5, 0, transform=blended_transform_factory(ax.transAxes, IdentityTransform()))
    ax.yaxis.set_label_coords(0, 0.5, transform=blended_transform_factory(IdentityTransform(), ax.transAxes))


_TICK_LABEL = None


def _tick_label_class():
    """The Text class of a heatmap's tick labels (:func:`_tick_labels`)."""
    global _TICK_LABEL
    if _TICK_LABEL is None:
        from matplotlib.artist import allow_rasterization
        from matplotlib.text import Text
        from matplotlib.transforms import IdentityTransform

        class TickLabel(Text):
            """A :class:`~matplotlib.text.Text` (a heatmap's tick label) that, while its
            figure is saved (``LectureFigure.text_boxes``), is laid out once per string,
            font, alignment, rotation and resolution: its window extent is that layout's box,
            measured by ``Text.get_window_extent`` of a copy at the display origin, moved to
            the text's display position, as ``Text.get_window_extent`` moves it (the same
            floats). Outside a save, and for texts that wrap, use TeX or have several lines,
            it is measured as any text. A label that its axes' draw outlined
            (``HeatmapAxes.outlined_labels``, :func:`_outlined`) draws nothing itself."""

            def get_window_extent(self, renderer=None, dpi=None):
                fig = self.get_figure(root=True)
                boxes = getattr(fig, "text_boxes", None)
                text = self.get_text()
                if (
                    boxes is None
                    or renderer is None
                    or dpi is not None
                    or not self.get_visible()
                    or not text
                    or "\n" in text
                    or self.get_wrap()
                    or self.get_usetex()
                ):
                    return super().get_window_extent(renderer, dpi)
                prop = self.get_fontproperties()
                key = (
                    type(renderer),
                    getattr(renderer, "dpi", None),
                    fig.dpi,
                    text,
                    prop,
                    self.get_parse_math(),
                    self.get_linespacing(),
                    self.get_rotation(),
                    self.get_rotation_mode(),
                    self.get_horizontalalignment(),
                    self.get_verticalalignment(),
                )
                layout = boxes.get(key)
                if layout is None:
                    origin = Text(
                        0,
                        0,
                        text,
                        fontproperties=prop,
                        parse_math=self.get_parse_math(),
                        linespacing=self.get_linespacing(),
                        rotation=self.get_rotation(),
                        rotation_mode=self.get_rotation_mode(),
                        horizontalalignment=self.get_horizontalalignment(),
                        verticalalignment=self.get_verticalalignment(),
                        transform=IdentityTransform(),
                    )
                    origin.set_figure(fig)
                    layout = boxes[key] = origin.get_window_extent(renderer)
                x, y = self.get_transform().transform(self.get_unitless_position())
                return layout.translated(x, y)

            @allow_rasterization
            def draw(self, renderer) -> None:
                if self in getattr(self.axes, "outlined_labels", ()):  # drawn by its axes' outlines
                    self.stale = False
                    return
                super().draw(renderer)

        TickLabel.__module__ = __name__
        TickLabel.__qualname__ = "TickLabel"
        _TICK_LABEL = TickLabel
    return _TICK_LABEL


_HEATMAP_AXES = None


def _label_boxes(texts, renderer) -> list:
    """The visible texts of ``texts`` (the tick labels of one axis) and their window boxes,
    whose union with the spine's is where matplotlib's ``Axis`` places its label beside."""
    return [(text, text.get_window_extent(renderer)) for text in texts if text.get_visible()]


def _least(boxes, coordinate: int) -> float:
    """The least x (``coordinate`` 0) or y (1) of the corners of ``boxes``: the x0 (y0) of
    ``Bbox.union(boxes)``, the same float, without its four reductions per box."""
    return float(np.min([box.get_points()[:, coordinate] for box in boxes]))


#: The ``gid`` of the collection that draws a heatmap's tick labels.
TICK_LABELS_GID = "tick-labels"


def _outlined(text) -> bool:
    """Whether ``text``, a visible heatmap tick label (one of its axes' ``tick_texts``, as
    ``HeatmapAxes._place_axis_labels`` returns them), is drawn as an outline (by the collection
    ``HeatmapAxes.tick_outlines``) rather than as a text: one that is one-line, plain (no TeX,
    no ``$`` math, no wrapping) and unrotated. Any other label is drawn as the
    :class:`~matplotlib.text.Text` it is."""
    string = text.get_text()
    return (
        bool(string)
        and "\n" not in string
        and not ("$" in string and text.get_parse_math())
        and not text.get_usetex()
        and not text.get_wrap()
        and text.get_rotation() == 0
    )


def _outlines_for(prop) -> _Outlines:
    """The cached :class:`_Outlines` of the font a text of FontProperties ``prop`` uses, at
    ``TextPath``'s own scale (100 points; ``path(text, size)`` scales them), one for every size:
    the cell values and the tick labels share their digits' outlines and one kerning check."""
    from matplotlib.font_manager import findfont

    font_file = findfont(prop)
    unit = prop.copy()
    unit.set_size(_OUTLINE_SCALE)
    outlines = _OUTLINES.get((unit, font_file))
    if outlines is None:
        outlines = _OUTLINES[(unit, font_file)] = _Outlines(unit, font_file)
    return outlines


#: The size, in points, at which :func:`_outlines_for` outlines (TextPath's FONT_SCALE).
_OUTLINE_SCALE = 100.0


def _outline_tick_labels(ax, placed) -> None:
    """Fill ``ax.tick_outlines`` with the outline of each tick label of ``placed`` (pairs of a
    label and its window box, this draw's) that :func:`_outlined` says the axes draws, and
    set ``ax.outlined_labels`` to those labels (which then draw nothing themselves): the
    label's string in its font and size, its ink centred horizontally and its line box
    vertically on the centre of the label's box (the box matplotlib lays the text out in), in
    the label's colour. The glyphs are unhinted shapes instead of hinted bitmaps: the same
    strings at the same places, differing within anti-aliasing."""
    from matplotlib.colors import to_rgba

    chosen = [(text, box) for text, box in placed if _outlined(text)]
    ax.outlined_labels = frozenset(text for text, _ in chosen)
    by_font: dict[Any, list[str]] = {}
    for text, _ in chosen:
        by_font.setdefault(text.get_fontproperties(), []).append(text.get_text())
    for prop, strings in by_font.items():
        _outlines_for(prop).prepare(strings)  # one kerning check per font for all its strings
    ax.tick_outlines.set_paths(
        [
            _outlines_for(prop).path(text.get_text(), prop.get_size_in_points())
            for text, prop in ((text, text.get_fontproperties()) for text, _ in chosen)
        ]
    )
    ax.tick_outlines.set_offsets(np.reshape([((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2) for _, b in chosen], (-1, 2)))
    ax.tick_outlines.set_facecolor([to_rgba(text.get_color(), text.get_alpha()) for text, _ in chosen])


def _measuring_renderer(fig):
    """The renderer that measures ``fig`` when none is given: its canvas's (Agg, cairo), else an
    Agg renderer of the figure's size and dpi, the one matplotlib measures a figure with whose
    canvas has none (it saves PNG, with Agg, by default)."""
    get_renderer = getattr(fig.canvas, "get_renderer", None)
    if get_renderer is not None:
        return get_renderer()
    from matplotlib.backends.backend_agg import RendererAgg

    return RendererAgg(int(fig.bbox.width), int(fig.bbox.height), fig.dpi)


def _heatmap_axes_class():
    """The Axes class of the heatmap panels: matplotlib's, with tick labels that are plain
    texts (:func:`_tick_labels`)."""
    global _HEATMAP_AXES
    if _HEATMAP_AXES is None:
        from matplotlib.artist import allow_rasterization
        from matplotlib.axes import Axes
        from matplotlib.transforms import Bbox

        class HeatmapAxes(Axes):
            """Axes of one heatmap panel. Its tick labels are :class:`~matplotlib.text.Text`
            artists in ``tick_texts`` (x, y), not ``Tick``s; the ``get_*ticklabels`` and
            ``get_*ticks`` methods return them and their positions. Before it is drawn or
            measured, the axis labels are placed as matplotlib places them: ``labelpad``
            points below (left of) the union of the tick labels' boxes and the spine."""

            tick_texts = ((), ())  # (x labels, y labels)

            def get_xticklabels(self, minor=False, which=None):
                if minor or not self.tick_texts[0]:
                    return super().get_xticklabels(minor=minor, which=which)
                return [text for text in self.tick_texts[0] if text.get_visible()]

            def get_yticklabels(self, minor=False, which=None):
                if minor or not self.tick_texts[1]:
                    return super().get_yticklabels(minor=minor, which=which)
                return [text for text in self.tick_texts[1] if text.get_visible()]

            def get_xticks(self, *, minor=False):
                if minor or not self.tick_texts[0]:
                    return super().get_xticks(minor=minor)
                return np.array([text.get_position()[0] for text in self.tick_texts[0]])

            def get_yticks(self, *, minor=False):
                if minor or not self.tick_texts[1]:
                    return super().get_yticks(minor=minor)
                return np.array([text.get_position()[1] for text in self.tick_texts[1]])

            #: The collection that draws the tick labels as outlines (:func:`_outlined`).
            tick_outlines = None
            #: The tick labels that the last draw drew as outlines (they draw nothing then).
            outlined_labels = frozenset()

            def _place_axis_labels(self, renderer, call_axes_locator=True) -> list:
                """Place the axis labels where matplotlib places them, after the aspect has
                fixed the axes' position (as ``Axes.draw`` and ``Axes.get_tightbbox`` do
                first; doing it again is a no-op); the visible tick labels and their boxes."""
                locator = self.get_axes_locator()
                self.apply_aspect(locator(self, renderer) if locator is not None and call_axes_locator else None)
                dpi = _root_figure(self).dpi
                xs, ys = self.tick_texts
                placed = []
                if xs:
                    boxes = _label_boxes(xs, renderer)
                    y0 = _least([*(box for _, box in boxes), self.spines["bottom"].get_window_extent()], 1)
                    x, _ = self.xaxis.label.get_position()
                    self.xaxis.label.set_position((x, y0 - self.xaxis.labelpad * dpi / 72))
                    placed += boxes
                if ys:
                    boxes = _label_boxes(ys, renderer)
                    x0 = _least([*(box for _, box in boxes), self.spines["left"].get_window_extent()], 0)
                    _, y = self.yaxis.label.get_position()
                    self.yaxis.label.set_position((x0 - self.yaxis.labelpad * dpi / 72, y))
                    placed += boxes
                return placed

            @allow_rasterization
            def draw(self, renderer) -> None:
                placed = self._place_axis_labels(renderer)
                if self.tick_outlines is not None:
                    _outline_tick_labels(self, placed)
                super().draw(renderer)

            def get_tightbbox(self, renderer=None, *, call_axes_locator=True, bbox_extra_artists=None, **kwargs):
                """Matplotlib's tight box of the axes, after placing the axis labels. The tick
                labels just measured to place them (unclipped, in the layout, on linear
                scales: those whose tight box is their window box) are not measured again:
                the box of the other artists, as ``Axes.get_tightbbox`` measures them,
                united with theirs (the same floats: a union is a minimum and a maximum)."""
                if renderer is None:
                    renderer = _measuring_renderer(_root_figure(self))
                placed = self._place_axis_labels(renderer, call_axes_locator)
                kwargs["call_axes_locator"] = call_axes_locator
                if (
                    bbox_extra_artists is not None
                    or not self.get_visible()
                    or (self.get_xscale(), self.get_yscale()) != ("linear", "linear")
                ):
                    return super().get_tightbbox(renderer, bbox_extra_artists=bbox_extra_artists, **kwargs)
                measured = [(text, box) for text, box in placed if text.get_in_layout() and not text.get_clip_on()]
                known = {text for text, _ in measured}
                others = [artist for artist in self.get_default_bbox_extra_artists() if artist not in known]
                box = super().get_tightbbox(renderer, bbox_extra_artists=others, **kwargs)
                # Kept as Axes.get_tightbbox keeps its artists' boxes.
                boxes = [b for _, b in measured if 0 < b.width < np.inf and 0 < b.height < np.inf]
                return Bbox.union([box, *boxes]) if boxes else box

        HeatmapAxes.__module__ = __name__
        HeatmapAxes.__qualname__ = "HeatmapAxes"
        _HEATMAP_AXES = HeatmapAxes
    return _HEATMAP_AXES


#: The ``gid`` of the collection that writes a heatmap's cell values.
CELL_VALUES_GID = "cell-values"
_ANNOT_FONTSIZE = 7.5  # points, as seaborn's ``annot_kws={"fontsize": 7.5}``


class _Outlines:
    """Text outlines of one font at one size, in points, cached per string (and scaled to
    other sizes: :meth:`path`).

    A string's outline is put together from one outline per character, each placed at the sum
    of the advances before it (the font's unhinted advance widths), which is what
    :class:`matplotlib.textpath.TextPath` makes of the whole string when the font neither kerns
    nor shapes those characters. That is checked once per set of characters (those of the
    strings of one :meth:`prepare`: a panel's values, a panel's tick labels), against
    ``TextPath`` of a string in which every ordered pair of them stands side by side
    (:func:`_every_pair`); a string whose characters no set that passed holds, and which does
    not pass itself (the font kerns or shapes some pair of it), gets ``TextPath`` of the whole
    string instead (slower, the same outlines). The sets are kept apart: DejaVu Sans kerns
    some pairs of the tick labels' and the values' characters taken together.
    """

    def __init__(self, prop, font_file: str):
        from matplotlib.font_manager import get_font

        self.prop = prop
        self.size = prop.get_size_in_points()
        self.font = get_font(font_file)
        self.glyphs: dict[str, tuple[Any, float, Any]] = {}  # char -> (outline, advance, ink's box)
        self.strings: dict[str, Any] = {}  # string -> outline centred as ha=va="center" text
        self.scaled: dict[tuple[str, float], Any] = {}  # (string, other size) -> that outline scaled
        self.placed: list[frozenset[str]] = []  # sets of characters placed without kerning
        self.kerned: set[frozenset[str]] = set()  # sets of characters that the font kerns or shapes
        self.shaped = False  # some string is outlined whole (its font kerns or shapes it)
        _, lp_y0, _, lp_y1 = _ink_box(self._whole("lp"))  # the line box of matplotlib's text layout
        self.lp_height, self.lp_descent = lp_y1 - lp_y0, max(-lp_y0, 0.0)

    def _whole(self, text: str):
        from matplotlib.textpath import TextPath

        return TextPath((0, 0), text, size=self.size, prop=self.prop)

    def _glyph(self, char: str):
        glyph = self.glyphs.get(char)
        if glyph is None:
            from matplotlib.ft2font import LoadFlags

            self.font.set_size(100.0, 72)  # TextPath's scale: 100 points at 72 dpi
            advance = self.font.load_char(ord(char), flags=LoadFlags.NO_HINTING).horiAdvance / 64
            outline = self._whole(char)
            ink = _ink_box(outline)  # once per character
            glyph = self.glyphs[char] = (outline, advance * self.size / 100.0, ink)
        return glyph

    def _composed(self, text: str):
        """Vertices, codes and the ink's box ``[x0, y0, x1, y1]`` of ``text``, put together."""
        vertices, codes, boxes, x = [], [], [], 0.0
        for char in text:
            outline, advance, ink = self._glyph(char)
            vertices.append(outline.vertices + (x, 0.0))
            codes.append(outline.codes)
            if ink is not None:
                boxes.append(ink + (x, 0.0, x, 0.0))
            x += advance
        if boxes:
            stacked = np.array(boxes)
            ink = np.concatenate([stacked[:, :2].min(axis=0), stacked[:, 2:].max(axis=0)])
        else:
            ink = np.zeros(4)
        return np.concatenate(vertices), np.concatenate(codes), ink

    def _composable(self, chars: frozenset[str]) -> bool:
        return any(chars <= placed for placed in self.placed)

    def prepare(self, strings) -> None:
        """Check at once the characters of those of ``strings`` that have several, unless a
        set already checked holds them (one check per kind of string, not per string; a
        one-character string is its character's outline, which needs no check)."""
        chars = frozenset("".join(text for text in strings if len(text) > 1))
        if not chars or chars in self.kerned or self._composable(chars):
            return
        probe = _every_pair(sorted(chars))
        whole = self._whole(probe)
        vertices, codes, _ = self._composed(probe)
        same = (
            vertices.shape == whole.vertices.shape
            and np.array_equal(codes, whole.codes)
            and np.allclose(vertices, whole.vertices, rtol=0, atol=1e-6 * self.size)
        )
        if same:
            self.placed.append(chars)
        else:
            self.kerned.add(chars)

    def path(self, text: str, size: float | None = None):
        """The outline of ``text`` at ``size`` points (default this font's size), in points,
        its ink centred horizontally on the origin and its line box (matplotlib's: at least as
        tall as ``"lp"``) centred vertically. Another size scales this size's outline, as
        ``TextPath`` scales one outline of the font to every size."""
        if size is not None and size != self.size:
            scaled = self.scaled.get((text, size))
            if scaled is None:
                from matplotlib.path import Path

                unit = self.path(text)
                scaled = self.scaled[(text, size)] = Path(unit.vertices * (size / self.size), unit.codes)
            return scaled
        path = self.strings.get(text)
        if path is not None:
            return path
        from matplotlib.path import Path

        self.prepare([text])
        if len(text) > 1 and not self._composable(frozenset(text)):
            self.shaped = True
            whole = self._whole(text)
            vertices, codes, ink = whole.vertices.copy(), whole.codes, _ink_box(whole)
            if ink is None:
                ink = np.zeros(4)
        else:
            vertices, codes, ink = self._composed(text)
        x0, y0, x1, y1 = ink
        height = max(y1 - y0, self.lp_height)
        descent = max(-y0, self.lp_descent)
        path = self.strings[text] = Path(vertices - ((x0 + x1) / 2, height / 2 - descent), codes)
        return path


def _ink_box(path):
    """The box ``[x0, y0, x1, y1]`` of the curves of ``path`` (not of their control points),
    None for a path with no segment. Each segment passes through its end point and lies within
    the hull of its control points, so when every control point lies within the box of the
    end points, that box is the curves' (fonts put a point at each extreme of a glyph, so it
    mostly is); otherwise ``Path.get_extents``, exact and slow (a Bezier object per segment,
    several milliseconds a glyph here)."""
    from matplotlib.path import Path

    ends, controls = [], []
    for vertices, code in path.iter_segments(simplify=False, curves=True):
        if code == Path.CLOSEPOLY:
            continue
        ends.append(vertices[-2:])
        if len(vertices) > 2:
            controls.append(vertices[:-2].reshape(-1, 2))
    if not ends:
        return None
    points = np.array(ends)
    box = np.concatenate([points.min(axis=0), points.max(axis=0)])
    if controls:
        off = np.concatenate(controls)
        if (off < box[:2]).any() or (off > box[2:]).any():
            return path.get_extents().extents
    return box


def _every_pair(chars: list[str]) -> str:
    """A shortest string in which each ordered pair of ``chars`` (distinct) stands side by side:
    a de Bruijn sequence of order 2 (each character, then it before each later one, for each
    character in turn: the Lyndon words of length 1 and 2 in order), and its first character
    again to close the cycle. ``len(chars) ** 2 + 1`` characters, half of all pairs written
    out, so the check outlines half as many glyphs."""
    if not chars:
        return ""
    cycle = "".join(a + "".join(a + b for b in chars[i + 1 :]) for i, a in enumerate(chars))
    return cycle + chars[0]


_OUTLINES: dict[tuple[Any, str], _Outlines] = {}


def _cell_values(ax, cells, strings, colours):
    """One collection that writes ``strings[i]`` centred on cell centre ``cells[i]`` (data
    coordinates) in ``colours[i]``: the text outlines of the font an ``ax.text(...,
    fontsize=7.5)`` would use, as filled paths. One artist for the whole panel instead of one
    :class:`~matplotlib.text.Text` per cell: each text would be laid out with HarfBuzz and its
    glyphs rasterised with FreeType at every draw, most of a figure's drawing time.

    Sizes in points scale with the figure's dpi, as text does (``sizes=[1]`` makes a
    :class:`~matplotlib.collections.PathCollection` scale its paths by ``dpi / 72``). The
    collection has ``gid`` :data:`CELL_VALUES_GID` and holds the strings, in the order of its
    offsets, as its ``strings`` attribute.
    """
    from matplotlib.collections import PathCollection
    from matplotlib.font_manager import FontProperties
    from matplotlib.transforms import IdentityTransform

    outlines = _outlines_for(FontProperties(size=_ANNOT_FONTSIZE))
    outlines.prepare(strings)
    values = PathCollection(
        [outlines.path(text, _ANNOT_FONTSIZE) for text in strings],
        sizes=[1.0],
        offsets=np.asarray(cells, dtype=float),
        offset_transform=ax.transData,
        transform=IdentityTransform(),
        facecolors=colours,
        edgecolors="none",
        linewidths=0.0,
        zorder=3,  # as text: above the cells
        gid=CELL_VALUES_GID,
    )
    # Inside its cells, so it cannot change the layout: out of the layout, neither a layout
    # engine of a given figure nor savefig(bbox_inches="tight") measures it.
    values.set_in_layout(False)
    values.strings = tuple(strings)
    return values


def _nice_limit(x: float) -> float:
    """The smallest of 1, 2, 5 times a power of ten that is >= x (0.1 for no data)."""
    if not np.isfinite(x) or x <= 0:
        return 0.1
    exponent = math.floor(math.log10(x))
    for step in (1, 2, 5, 10):
        limit = step * 10.0**exponent
        if limit >= x * (1 - 1e-12):
            return limit
    return 10.0 ** (exponent + 1)  # pragma: no cover


# The fixed layout of the heatmap figures, in inches (a cell is _CELL_INCHES square): margins
# for the tick labels and axis labels, the gap between the two columns of panels, and per row
# of panels the room for its title above and its tick labels and x label below.
_LEFT, _COLUMN_GAP, _BAR_GAP, _RIGHT = 0.75, 0.8, 0.25, 1.2
_BAR_MAX_WIDTH = 0.35  # a colour bar's width at most (a tall figure's would grow with its height)
_ROW_ABOVE, _ROW_BELOW, _TOP, _BOTTOM = 0.4, 0.9, 0.5, 0.1
_LEGEND_INCHES = 0.3  # below plot_policy's panels with a reference: the legend of its X marks


def _grid_size(n_rows: int, n_sums: int, bottom: float = _BOTTOM) -> tuple[float, float]:
    panel_width = len(DEALER_CARDS) * _CELL_INCHES
    width = _LEFT + 2 * panel_width + _COLUMN_GAP + _BAR_GAP + _RIGHT
    height = _TOP + n_rows * (n_sums * _CELL_INCHES + _ROW_ABOVE + _ROW_BELOW) + bottom
    return width, height


def _panel_axes(fig, n_rows: int, n_sums: int, bars, bottom: float = _BOTTOM):
    """``n_rows`` x 2 heatmap axes and one colour-bar axes per ``(first_row, last_row, shrink,
    aspect)`` of ``bars``, placed once at fixed positions (the layout of :func:`_grid_size`'s
    figure, as fractions of ``fig``, so a figure of another size stretches it evenly and the
    cells stay square). The bars are as ``fig.colorbar(..., shrink=, aspect=)`` would make
    them beside those rows. No layout engine: nothing is measured at draw time."""
    width, height = _grid_size(n_rows, n_sums, bottom)
    panel_w, panel_h = len(DEALER_CARDS) * _CELL_INCHES, n_sums * _CELL_INCHES
    row_h = panel_h + _ROW_ABOVE + _ROW_BELOW

    def rect(x, y_top, w, h):  # inches from the top left -> figure fractions
        return (x / width, 1 - (y_top + h) / height, w / width, h / height)

    axes = np.empty((n_rows, 2), dtype=object)
    for row in range(n_rows):
        y_top = _TOP + row * row_h + _ROW_ABOVE
        for col in range(2):
            axes[row, col] = fig.add_axes(
                rect(_LEFT + col * (panel_w + _COLUMN_GAP), y_top, panel_w, panel_h), axes_class=_heatmap_axes_class()
            )
    bar_axes = []
    for first, last, shrink, aspect in bars:
        span_top = _TOP + first * row_h + _ROW_ABOVE
        span = (last - first) * row_h + panel_h
        bar_h = shrink * span
        bar_axes.append(
            fig.add_axes(
                rect(
                    _LEFT + 2 * panel_w + _COLUMN_GAP + _BAR_GAP,
                    span_top + (span - bar_h) / 2,
                    min(bar_h / aspect, _BAR_MAX_WIDTH),
                    bar_h,
                )
            )
        )
    return axes, bar_axes


# --------------------------------------------------------------------------- public API


def plot_v(
    V: Mapping,
    reference: Mapping | None = None,
    *,
    title: str | None = None,
    sums: Sequence[int] = DEFAULT_SUMS,
    annot: bool = True,
    fig=None,
    figsize: tuple[float, float] | None = None,
):
    """Heatmaps of a Blackjack state-value function, with and without a usable ace.

    Parameters
    ----------
    V : dict
        State values ``{(player_sum, dealer_card, usable_ace): value}``. States absent from ``V``
        are drawn hatched (not as 0), the panel title says how many are missing and a
        :class:`MissingStates` warning names them. An empty ``V``, or one with no state on the
        chart, raises ValueError.
    reference : dict, optional
        Values to compare with, e.g. the exact values from dynamic programming. Adds a second row
        with ``reference`` and a third with the difference ``V - reference``.
    title : str, optional
        Figure title.
    sums : sequence of int, default ``range(12, 22)``
        Player sums to show, as rows increasing upwards (Sutton & Barto, Figure 5.1, show 12..21;
        below 12 hitting is always safe).
    annot : bool, default True
        Write each value in its cell (two decimals; the difference row with a sign), dark on
        light cells and white on dark ones. The values of a panel are one
        :class:`~matplotlib.collections.PathCollection` of text outlines (``gid="cell-values"``,
        the strings in its ``strings`` attribute, in the order of its offsets, the cell
        centres), not one text artist per cell, which makes a figure several times faster to
        draw: in SVG and PDF files they are shapes, not selectable text.
    fig : Figure or SubFigure, optional
        Draw into this (empty) figure instead of a new pyplot figure.
    figsize : (float, float), optional
        Size of the new figure in inches; by default it fits the number of rows.

    Returns
    -------
    matplotlib.figure.Figure
        Columns "Usable ace" and "No usable ace"; dealer card A..10 across, player sum up. Values
        share one diverging colour scale from -1 (red) to 1 (blue) and one colour bar; the
        difference row has its own symmetric scale. Axes: 2 heatmaps + 1 colour bar, or with
        ``reference`` 6 heatmaps + 2 colour bars.

    Examples
    --------
    >>> V = {(s, d, a): (s - 16) / 6 for s in range(12, 22) for d in range(1, 11) for a in (0, 1)}
    >>> fig = plot_v(V, title="Stick on 20 or 21")
    >>> fig.savefig("v.png")  # doctest: +SKIP
    """
    _pyplot()  # the install hint first, if matplotlib is missing
    rows = _check_sums(sums)
    learned = _grids(V, rows, _as_value, "V")
    row_specs = [("", learned, _VALUE_CMAP, -_VALUE_LIMIT, _VALUE_LIMIT, ".2f")]
    if reference is not None:
        exact = _grids(reference, rows, _as_value, "reference")
        diff = {ace: learned[ace] - exact[ace] for ace, _ in _ACE_PANELS}
        gaps = np.abs(np.stack(list(diff.values())))
        limit = _nice_limit(float(np.nanmax(gaps)) if np.isfinite(gaps).any() else 0.0)
        row_specs = [
            ("Learned: ", learned, _VALUE_CMAP, -_VALUE_LIMIT, _VALUE_LIMIT, ".2f"),
            ("Reference: ", exact, _VALUE_CMAP, -_VALUE_LIMIT, _VALUE_LIMIT, ".2f"),
            ("Learned \u2212 reference: ", diff, _DIFF_CMAP, -limit, limit, "+.2f"),
        ]

    # One colour bar for the value rows, one for the difference row.
    value_rows = 1 if reference is None else 2
    bars = [(0, value_rows - 1, 0.8, 25)] + ([(2, 2, 0.8, 12)] if reference is not None else [])
    if fig is None:
        fig = _new_figure(figsize or _grid_size(len(row_specs), len(rows)), layout=None)
    axes, bar_axes = _panel_axes(fig, len(row_specs), len(rows), bars)
    meshes = []
    for (prefix, grids, cmap, vmin, vmax, fmt), row_axes in zip(row_specs, axes):
        for (ace, name), ax in zip(_ACE_PANELS, row_axes):
            mesh = _heatmap(
                ax,
                grids[ace],
                rows,
                cmap=cmap,
                vmin=vmin,
                vmax=vmax,
                annot=annot,
                fmt=fmt,
                title=f"{prefix}{name.lower() if prefix else name}",
            )
        meshes.append(mesh)
    bar = fig.colorbar(meshes[0], cax=bar_axes[0])
    bar.set_label("State value")
    if reference is not None:
        bar = fig.colorbar(meshes[2], cax=bar_axes[1])
        bar.set_label("Difference")
    if title:
        fig.suptitle(title, fontsize=13)
    return _root_figure(fig)


def plot_policy(
    policy: Mapping,
    reference: Mapping | None = None,
    *,
    title: str | None = None,
    sums: Sequence[int] = DEFAULT_SUMS,
    fig=None,
    figsize: tuple[float, float] | None = None,
):
    """The STICK/HIT chart of a Blackjack policy, with and without a usable ace.

    Parameters
    ----------
    policy : dict
        Actions ``{(player_sum, dealer_card, usable_ace): action}`` with action ``0`` (STICK) or
        ``1`` (HIT), e.g. ``{s: np.argmax(q) for s, q in Q.items()}``. Missing states are hatched
        and named in a :class:`MissingStates` warning; an empty policy raises ValueError.
    reference : dict, optional
        The policy to compare with, e.g. the exact optimal policy. It is drawn beside ``policy``;
        states where both are defined and differ get an ``X`` on the learned panel, and the number
        of such states is added to the title.
    title : str, optional
        Figure title (default "Policy", or "Learned policy vs reference" with ``reference``).
    sums : sequence of int, default ``range(12, 22)``
        Player sums to show, as rows increasing upwards (Sutton & Barto, Figure 5.2). Only the
        states shown are compared with ``reference``.
    fig : Figure or SubFigure, optional
        Draw into this (empty) figure instead of a new pyplot figure.
    figsize : (float, float), optional
        Size of the new figure in inches.

    Returns
    -------
    matplotlib.figure.Figure
        Without ``reference``: columns "Usable ace", "No usable ace" and a colour bar (3 axes).
        With ``reference``: rows "Usable ace", "No usable ace", columns learned and reference, and a
        colour bar (5 axes). The ``X`` markers are one scatter collection per learned panel with
        ``gid="disagreements"``.

    Examples
    --------
    >>> states = [(s, d, a) for s in range(12, 22) for d in range(1, 11) for a in (0, 1)]
    >>> policy = {state: int(state[0] < 20) for state in states}  # stick on 20 or 21
    >>> fig = plot_policy(policy, title="Stick on 20 or 21")
    >>> fig = plot_policy(policy, reference=optimal)  # doctest: +SKIP
    """
    _pyplot()
    from matplotlib.colors import LinearSegmentedColormap
    from matplotlib.lines import Line2D

    rows = _check_sums(sums)
    cmap = LinearSegmentedColormap.from_list("stick_hit", [_STICK_COLOUR, _HIT_COLOUR], N=2)
    learned = _grids(policy, rows, _as_action, "policy")
    exact = None if reference is None else _grids(reference, rows, _as_action, "reference")

    n_rows = 1 if exact is None else len(_ACE_PANELS)
    bottom = _BOTTOM if exact is None else _LEGEND_INCHES  # room for the legend of the X
    if fig is None:
        fig = _new_figure(figsize or _grid_size(n_rows, len(rows), bottom), layout=None)
    bar = (0, n_rows - 1, 0.5 if exact is None else 0.3, 6)
    axes, (bar_axes,) = _panel_axes(fig, n_rows, len(rows), [bar], bottom)
    if exact is None:
        for (ace, name), ax in zip(_ACE_PANELS, axes[0]):
            mesh = _heatmap(ax, learned[ace], rows, cmap=cmap, vmin=STICK, vmax=HIT, annot=False, fmt="", title=name)
        heading = title or "Policy"
    else:
        disagreements = compared = 0
        for (ace, name), (ax_learned, ax_exact) in zip(_ACE_PANELS, axes):
            mesh, _ = (
                _heatmap(
                    ax,
                    grid[ace],
                    rows,
                    cmap=cmap,
                    vmin=STICK,
                    vmax=HIT,
                    annot=False,
                    fmt="",
                    title=f"{side}: {name.lower()}",
                )
                for ax, grid, side in ((ax_learned, learned, "Learned"), (ax_exact, exact, "Reference"))
            )
            both = ~np.isnan(learned[ace]) & ~np.isnan(exact[ace])
            differ = both & (learned[ace] != exact[ace])
            compared += int(both.sum())
            disagreements += int(differ.sum())
            row_idx, col_idx = np.nonzero(differ)
            # Cell (row i, column j) spans [j, j+1] x [i, i+1] in heatmap coordinates.
            ax_learned.scatter(
                col_idx + 0.5,
                row_idx + 0.5,
                marker="X",
                s=120,
                c="black",
                edgecolors="white",
                linewidths=1.0,
                zorder=3,
                gid="disagreements",
            )
        heading = (
            f"{title or 'Learned policy vs reference'}: {disagreements} "
            f"disagreement{'s' if disagreements != 1 else ''} in {compared} states"
        )
        marker = Line2D(
            [],
            [],
            linestyle="none",
            marker="X",
            markersize=11,
            color="black",
            markeredgecolor="white",
            label="differs from reference",
        )
        fig.legend(handles=[marker], loc="lower center", frameon=False)

    bar = fig.colorbar(mesh, cax=bar_axes, ticks=[0.25, 0.75])
    bar.set_ticklabels(["STICK", "HIT"])
    bar.ax.tick_params(length=0, labelsize=10)
    bar.outline.set_visible(False)
    fig.suptitle(heading, fontsize=13)
    return _root_figure(fig)


_BAND_ERROR = 'band must be "ci", "percentile", False or (lower, upper); got {band!r}'


def _t975(dof: int) -> float:
    """Two-sided 95% quantile of Student's t with ``dof`` degrees of freedom."""
    if dof <= len(_T975):
        return _T975[dof - 1]
    z = _Z975
    return z + (z**3 + z) / (4 * dof) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * dof**2)


def plot_learning_curve(
    x: Sequence[float],
    y,
    *,
    label: str | None = None,
    ax=None,
    band: str | Literal[False] | tuple | None = None,
    xlabel: str | None = "Episodes",
    ylabel: str | None = None,
    color=None,
    clip: tuple[float | None, float | None] | None = None,
    band_label: str | None = None,
):
    """A learning curve: a line, with an optional band across independent runs.

    Parameters
    ----------
    x : sequence of float, length n
        Checkpoints, e.g. episodes played.
    y : array, shape (n,) or (runs, n)
        The metric at each checkpoint; with several runs the line is their mean.
    label : str, optional
        Legend entry (a legend is drawn when given).
    ax : matplotlib.axes.Axes, optional
        Draw into these axes, e.g. to put several curves on one plot; a new figure otherwise.
    band : {None, "ci", "percentile", False} or (lower, upper), optional
        The shaded band. ``"ci"`` (the default for 2-D ``y`` with >= 2 runs): 95% confidence
        interval of the mean, ``mean +- t * std / sqrt(runs)``. ``"percentile"``: the 2.5th to
        97.5th percentile of the runs. ``False``: no band. A pair of arrays of length n: draw
        exactly that band.
    xlabel, ylabel : str, optional
        Axis labels.
    color : matplotlib colour, optional
        Line and band colour (the next colour of the axes' cycle by default).
    clip : (low, high), optional
        The feasible range of the metric (``None`` for no bound on that side), e.g. ``(0, 1)``
        for an agreement or ``(0, None)`` for an error: the band is cut to it, as no run can
        lie outside it.
    band_label : str, optional
        The band's legend entry (one grey swatch for all the bands of the axes that share
        it). By default it says what the band is: "95% CI of the mean (Student's t, 5 runs)",
        "2.5-97.5th percentile of 5 runs", with ", clipped to [0, 1]" when ``clip`` cut it.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> episodes = np.arange(1, 11) * 1000
    >>> runs = -0.1 - 0.5 / np.sqrt(episodes) + 0.02 * np.random.default_rng(0).normal(size=(8, 10))
    >>> fig = plot_learning_curve(episodes, runs, label="constant-alpha MC", ylabel="Mean return")
    """
    _pyplot()
    xs = np.asarray(x, dtype=float)
    ys = np.asarray(y, dtype=float)
    if ys.ndim not in (1, 2) or ys.shape[-1] != xs.shape[0] or xs.ndim != 1:
        raise ValueError(f"y must have shape (n,) or (runs, n) with n = len(x) = {xs.shape[0]}; got {ys.shape}")
    runs = ys.reshape(-1, xs.shape[0])
    mean = np.nanmean(runs, axis=0) if runs.shape[0] > 1 else runs[0]

    lower = upper = None
    if band is None:
        band = "ci" if runs.shape[0] > 1 else False
    if isinstance(band, str):
        if runs.shape[0] < 2:
            raise ValueError(f"band={band!r} needs y with at least 2 runs, got shape {ys.shape}")
        if band == "ci":
            count = np.sum(~np.isnan(runs), axis=0)
            sem = np.nanstd(runs, axis=0, ddof=1) / np.sqrt(count)
            half = np.array([_t975(int(c) - 1) if c >= 2 else np.nan for c in count]) * sem
            lower, upper = mean - half, mean + half
        elif band == "percentile":
            lower, upper = np.nanpercentile(runs, [2.5, 97.5], axis=0)
        else:
            raise ValueError(_BAND_ERROR.format(band=band))
    elif band is not False and band is not None:
        try:
            lower, upper = (np.asarray(b, dtype=float) for b in band)
        except (TypeError, ValueError):
            raise ValueError(_BAND_ERROR.format(band=band)) from None
        if lower.shape != xs.shape or upper.shape != xs.shape:
            raise ValueError(f"band arrays must have shape {xs.shape}, got {lower.shape} and {upper.shape}")

    if lower is not None:
        description = band_label
        if description is None:
            n_runs = runs.shape[0]
            description = {
                "ci": f"95% CI of the mean (Student's t, {n_runs} runs)",
                "percentile": f"2.5-97.5th percentile of {n_runs} runs",
            }.get(band if isinstance(band, str) else "", "band")
        if clip is not None:
            low, high = clip
            floor = -np.inf if low is None else float(low)
            ceiling = np.inf if high is None else float(high)
            lower, upper = (np.clip(np.asarray(edge, dtype=float), floor, ceiling) for edge in (lower, upper))
            if band_label is None:
                description += f", clipped to {_interval(low, high)}"

    if ax is None:
        fig = _new_figure((6.4, 4.0))
        ax = fig.subplots()
    (line,) = ax.plot(xs, mean, label=label, color=color, linewidth=1.8)
    if lower is not None:
        ax.fill_between(
            xs, lower, upper, color=line.get_color(), alpha=0.25, linewidth=0, label=description, gid=_BAND_GID
        )
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if label is not None or lower is not None:
        _legend(ax)
    return _root_figure(ax)


_BAND_GID = "fastgym-band"


def _interval(low: float | None, high: float | None) -> str:
    left = "(-inf" if low is None else f"[{low:g}"
    right = "inf)" if high is None else f"{high:g}]"
    return f"{left}, {right}"


def _legend(ax) -> None:
    """The axes' legend: its labelled lines, then one neutral swatch per kind of band."""
    from matplotlib.patches import Patch

    handles, labels, seen = [], [], set()
    for handle, text in zip(*ax.get_legend_handles_labels()):
        if text in seen:
            continue
        seen.add(text)
        if getattr(handle, "get_gid", lambda: None)() == _BAND_GID:
            handle = Patch(facecolor="0.5", alpha=0.25, linewidth=0)
        handles.append(handle)
        labels.append(text)
    bands = [i for i, h in enumerate(handles) if isinstance(h, Patch)]
    order = [i for i in range(len(handles)) if i not in bands] + bands  # the lines first
    ax.legend([handles[i] for i in order], [labels[i] for i in order], frameon=False)
