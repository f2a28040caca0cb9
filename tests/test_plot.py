"""Tests for fastgym.plot: figures built from Blackjack value and policy dicts (Agg backend)."""

import io
import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pickle
import re

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
pytest.importorskip("seaborn")
matplotlib.use("Agg")  # before pyplot is imported anywhere below

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from fastgym.plot import CELL_VALUES_GID, DEALER_LABELS, plot_learning_curve, plot_policy, plot_v  # noqa: E402

SUMS = range(12, 22)
STATES = [(s, d, a) for s in range(4, 22) for d in range(1, 11) for a in (False, True)]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def value(s, d, a):
    """A smooth, recognisable value: each cell is distinct."""
    return round((s - 16) / 6 + (d - 5) / 50 + 0.01 * a, 4)


def optimal(s, d, a):
    """Sutton & Barto's Figure 5.2 policy (1 = HIT)."""
    if a:
        return int(s < (19 if d in (1, 9, 10) else 18))
    if s >= 17:
        return 0
    if 2 <= d <= 6:
        return int(s == 12 and d in (2, 3))
    return 1


def heatmap_axes(fig):
    """The heatmap panels (the axes holding a QuadMesh), in drawing order."""
    return [ax for ax in fig.axes if ax.collections and ax.get_title()]


def panel(fig, title):
    (ax,) = [ax for ax in heatmap_axes(fig) if ax.get_title().split("\n")[0] == title]
    return ax


def cell(ax, player_sum, dealer_card, sums=SUMS):
    """The colour-mapped value of one heatmap cell (masked if missing)."""
    data = ax.collections[0].get_array()
    assert data.shape == (len(sums), 10)
    return data[list(sums).index(player_sum), dealer_card - 1]


# --------------------------------------------------------------------------- plot_v


def test_plot_v_returns_figure_with_two_panels_and_colour_bar():
    V = {k: value(*k) for k in STATES}
    fig = plot_v(V, title="Test")
    assert isinstance(fig, Figure)
    assert len(fig.axes) == 3  # 2 heatmaps + 1 colour bar
    assert [ax.get_title() for ax in heatmap_axes(fig)] == ["Usable ace", "No usable ace"]
    assert fig.get_suptitle() == "Test"


def test_plot_v_cells_reflect_V_and_missing_is_masked():
    V = {k: value(*k) for k in STATES}
    del V[(13, 7, True)]
    fig = plot_v(V)
    usable = panel(fig, "Usable ace")
    no_ace = panel(fig, "No usable ace")
    assert cell(usable, 15, 4) == pytest.approx(V[(15, 4, 1)])
    assert cell(usable, 21, 1) == pytest.approx(V[(21, 1, True)])
    assert cell(no_ace, 12, 10) == pytest.approx(V[(12, 10, 0)])
    assert np.ma.is_masked(cell(usable, 13, 7))
    assert not np.ma.is_masked(cell(no_ace, 13, 7))
    assert "1 state missing" in usable.get_title()
    # The shared colour scale is -1..1 for both panels.
    for ax in (usable, no_ace):
        assert ax.collections[0].get_clim() == (-1.0, 1.0)


def test_plot_v_axes_dealer_a_to_10_and_sums_increasing_upwards():
    fig = plot_v({k: value(*k) for k in STATES})
    ax = panel(fig, "Usable ace")
    assert [t.get_text() for t in ax.get_xticklabels()] == list(DEALER_LABELS)
    assert DEALER_LABELS == ("A", "2", "3", "4", "5", "6", "7", "8", "9", "10")
    labels = [int(t.get_text()) for t in ax.get_yticklabels()]
    positions = list(ax.get_yticks())
    # Higher sums sit higher on the screen: y increases upward and with the sum.
    bottom, top = ax.get_ylim()
    assert bottom < top
    assert labels == sorted(labels) and positions == sorted(positions)
    assert labels == list(SUMS)


def cell_values(ax, sums=SUMS):
    """The values written on a heatmap panel: {(player_sum, dealer_card): (text, rgba)}."""
    (values,) = [c for c in ax.collections if c.get_gid() == CELL_VALUES_GID]
    offsets, colours = values.get_offsets(), values.get_facecolors()
    assert len(values.strings) == len(offsets) == len(values.get_paths()) == len(colours)
    cells = [(list(sums)[int(y - 0.5)], int(x - 0.5) + 1) for x, y in offsets]
    np.testing.assert_array_equal(offsets, [(d - 0.5, list(sums).index(s) + 0.5) for s, d in cells])  # centres
    return {cell: (text, tuple(rgba)) for cell, text, rgba in zip(cells, values.strings, colours)}


def test_plot_v_annotations_show_values():
    V = {k: value(*k) for k in STATES}
    fig = plot_v(V)
    written = cell_values(panel(fig, "No usable ace"))
    assert written[(20, 6)][0] == f"{V[(20, 6, False)]:.2f}"
    assert len(written) == 100
    ax = panel(fig, "No usable ace")
    # One collection, no text artist per cell: the panel's only texts are its 20 tick labels.
    assert list(ax.texts) == [*ax.tick_texts[0], *ax.tick_texts[1]] and len(ax.texts) == 20
    fig = plot_v(V, annot=False)
    assert not [c for c in panel(fig, "No usable ace").collections if c.get_gid() == CELL_VALUES_GID]


def _outline_of(text, prop):
    """The outline TextPath makes of ``text`` (vertices and codes), to compare up to a shift."""
    from matplotlib.textpath import TextPath

    path = TextPath((0, 0), text, size=prop.get_size_in_points(), prop=prop)
    return path.vertices, path.codes


def _assert_same_outline(path, text, prop, outline=None):
    """``path`` is ``TextPath``'s outline of ``text`` in ``prop`` (or ``outline``, it given as
    vertices and codes), up to a shift."""
    vertices, codes = _outline_of(text, prop) if outline is None else outline
    np.testing.assert_array_equal(path.codes, codes)
    shift = path.vertices[0] - vertices[0]
    np.testing.assert_allclose(path.vertices - shift, vertices, atol=1e-9)


@pytest.mark.slow
def test_values_written_are_V_at_their_cells_in_their_glyphs():
    """Every panel of plot_v with a reference writes, at each cell's centre, the value of V,
    of the reference or of their difference at that cell's state, as the outline of that very
    string in the font of a 7.5-point text, dark on light cells and white on dark ones."""
    from matplotlib.colors import to_rgba
    from matplotlib.font_manager import FontProperties

    rng = np.random.default_rng(7)
    exact = {k: value(*k) for k in STATES}
    V = {k: v + rng.normal(0, 0.05) for k, v in exact.items()}
    V[(14, 3, True)] = exact[(14, 3, True)] - 0.001  # a difference written "0.00", not "-0.00"
    del V[(19, 8, False)]  # not written on the learned and difference panels
    with pytest.warns(UserWarning, match="no value for 1 of the 200"):
        fig = plot_v(V, exact)
    prop = FontProperties(size=7.5)
    light, dark = to_rgba("w"), to_rgba(".15")
    for ace, name in ((1, "usable ace"), (0, "no usable ace")):
        panels = {
            "Learned: ": lambda s, d: f"{V[(s, d, ace)]:.2f}",
            "Reference: ": lambda s, d: f"{exact[(s, d, ace)]:.2f}",
            "Learned \u2212 reference: ": lambda s, d: f"{V[(s, d, ace)] - exact[(s, d, ace)]:+.2f}",
        }
        for prefix, expected in panels.items():
            ax = panel(fig, prefix + name)
            written = cell_values(ax)
            states = {(s, d) for s in SUMS for d in range(1, 11) if (s, d, ace) in V or prefix == "Reference: "}
            assert set(written) == states
            values = ax.collections[0]
            (cells,) = [c for c in ax.collections if c.get_gid() == CELL_VALUES_GID]
            for (s, d), (text, rgba) in written.items():
                want = expected(s, d)
                assert text == ("0.00" if want.lstrip("+-") == "0.00" else want)
                shade = np.array(values.to_rgba(values.get_array()[list(SUMS).index(s), d - 1])[:3])
                linear = np.where(shade <= 0.03928, shade / 12.92, ((shade + 0.055) / 1.055) ** 2.4)
                luminance = linear @ [0.2126, 0.7152, 0.0722]  # W3C relative luminance; seaborn's rule
                assert rgba == (dark if luminance > 0.408 else light)
            for path, text in zip(cells.get_paths(), cells.strings):
                _assert_same_outline(path, text, prop)
    assert cell_values(panel(fig, "Learned \u2212 reference: usable ace"))[(14, 3)][0] == "0.00"


def test_cell_values_follow_the_font_and_fall_back_to_whole_strings_where_a_font_kerns():
    """The outlines are those of the font a text would use (rcParams included); a string the
    font kerns (here "AV", which DejaVu Sans kerns) is outlined whole, as TextPath does."""
    from matplotlib.font_manager import FontProperties, findfont

    from fastgym.plot import _Outlines

    with matplotlib.rc_context({"font.family": "DejaVu Serif"}):
        fig = plot_v({k: value(*k) for k in STATES})
        prop = FontProperties(size=7.5)
        assert "Serif" in findfont(prop)
        (cells,) = [c for c in panel(fig, "Usable ace").collections if c.get_gid() == CELL_VALUES_GID]
        for path, text in zip(cells.get_paths(), cells.strings):
            _assert_same_outline(path, text, prop)
    prop = FontProperties(family="DejaVu Sans", size=7.5)
    outlines = _Outlines(prop, findfont(prop))
    _assert_same_outline(outlines.path("-0.25"), "-0.25", prop)
    assert not outlines.shaped  # digits, sign and point: put together from single glyphs
    _assert_same_outline(outlines.path("AV"), "AV", prop)
    assert outlines.shaped  # kerned: the whole-string outline
    _assert_same_outline(outlines.path("+0.75"), "+0.75", prop)


def test_outline_ink_boxes_and_one_kerning_check_per_kind_of_string():
    """The ink box of an outline is that of its curves (``Path.get_extents``), read off its
    end points when no control point lies outside them, as in the glyphs of the figures, and
    else measured; the kerning check takes the characters of one ``prepare`` (a panel's
    values, a panel's tick labels) as a set of its own, and one-character strings need none."""
    from matplotlib.font_manager import FontProperties, findfont
    from matplotlib.path import Path
    from matplotlib.textpath import TextPath

    from fastgym.plot import _ink_box, _Outlines

    prop = FontProperties(family="DejaVu Sans", size=100)
    for char in "0123456789.+-\u2212Alp":
        outline = TextPath((0, 0), char, size=100, prop=prop)
        np.testing.assert_allclose(_ink_box(outline), outline.get_extents().extents, atol=1e-9)
    bulge = Path([(0, 0), (5, 10), (10, 0)], [Path.MOVETO, Path.CURVE3, Path.CURVE3])  # the control point above
    np.testing.assert_allclose(_ink_box(bulge), [0, 0, 10, 5])
    assert _ink_box(Path(np.zeros((0, 2)))) is None
    outlines = _Outlines(prop, findfont(prop))
    outlines.prepare(["A", "2", "10", "12"])
    outlines.prepare(["+0.25", "-0.50"])
    assert outlines.placed == [frozenset("102"), frozenset("+0.25-")] and not outlines.kerned
    outlines.prepare(["AA"])  # DejaVu Sans kerns "AA"
    assert outlines.kerned == {frozenset("A")}
    _assert_same_outline(outlines.path("A"), "A", prop)  # alone, its glyph
    assert not outlines.shaped
    _assert_same_outline(outlines.path("AA"), "AA", prop)
    assert outlines.shaped  # the whole string's outline


def test_every_pair_stands_side_by_side_in_the_probe():
    from fastgym.plot import _every_pair

    for n in range(15):
        chars = [chr(ord("A") + i) for i in range(n)]
        probe = _every_pair(chars)
        assert {probe[i : i + 2] for i in range(len(probe) - 1)} == {a + b for a in chars for b in chars}
        assert len(probe) == (n * n + 1 if n else 0)  # each pair once: the shortest such string


@pytest.mark.parametrize("ace_true, ace_false", [(True, False), (1, 0), (np.int64(1), np.int64(0))])
def test_plot_v_bool_and_int_usable_ace_keys(ace_true, ace_false):
    V = {(np.int64(s), d, ace_true if a else ace_false): value(s, d, a) for s, d, a in STATES}
    fig = plot_v(V)
    assert cell(panel(fig, "Usable ace"), 17, 3) == pytest.approx(value(17, 3, 1))
    assert cell(panel(fig, "No usable ace"), 17, 3) == pytest.approx(value(17, 3, 0))


def test_plot_v_accepts_numpy_scalar_values_and_other_sums():
    V = {k: np.float32(value(*k)) for k in STATES}
    fig = plot_v(V, sums=range(4, 22))
    ax = panel(fig, "No usable ace")
    assert cell(ax, 5, 2, sums=range(4, 22)) == pytest.approx(value(5, 2, 0), abs=1e-6)


@pytest.mark.slow
def test_plot_v_with_reference_has_difference_row():
    exact = {k: value(*k) for k in STATES}
    V = {k: v + 0.03 for k, v in exact.items()}
    V[(18, 10, False)] = exact[(18, 10, False)] - 0.2
    del V[(12, 1, True)]
    fig = plot_v(V, exact)
    assert len(fig.axes) == 8  # 3 rows x 2 heatmaps + 2 colour bars
    assert len(heatmap_axes(fig)) == 6
    diff = panel(fig, "Learned \u2212 reference: no usable ace")
    assert cell(diff, 18, 10) == pytest.approx(-0.2)
    assert cell(diff, 15, 5) == pytest.approx(0.03)
    assert np.ma.is_masked(cell(panel(fig, "Learned \u2212 reference: usable ace"), 12, 1))
    assert cell(panel(fig, "Reference: usable ace"), 12, 1) == pytest.approx(exact[(12, 1, True)])
    assert diff.collections[0].get_clim() == pytest.approx((-0.2, 0.2))


def test_plot_v_rejects_action_values_with_a_hint():
    Q = {(15, 3, False): np.array([0.1, -0.2])}
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        plot_v(Q)
    with pytest.raises(ValueError, match="Blackjack observations"):
        plot_v({(15, 3): 0.5})


# --------------------------------------------------------------------------- plot_policy


def disagreement_markers(fig):
    return sum(len(c.get_offsets()) for ax in fig.axes for c in ax.collections if c.get_gid() == "disagreements")


def test_plot_policy_returns_figure_with_stick_hit_colour_bar():
    policy = {k: int(k[0] < 20) for k in STATES}
    fig = plot_policy(policy, title="Stick on 20")
    assert isinstance(fig, Figure)
    assert len(fig.axes) == 3  # 2 panels + colour bar
    bar = [ax for ax in fig.axes if ax not in heatmap_axes(fig)][0]
    assert [t.get_text() for t in bar.get_yticklabels()] == ["STICK", "HIT"]
    usable = panel(fig, "Usable ace")
    assert cell(usable, 20, 5) == 0 and cell(usable, 19, 5) == 1
    assert usable.collections[0].get_cmap().N == 2
    assert fig.get_suptitle() == "Stick on 20"


def test_plot_policy_numpy_actions_and_missing_states():
    policy = {k: np.int64(optimal(*k)) for k in STATES}
    del policy[(16, 10, False)]
    fig = plot_policy(policy)
    no_ace = panel(fig, "No usable ace")
    assert np.ma.is_masked(cell(no_ace, 16, 10))
    assert cell(no_ace, 16, 9) == 1 and cell(no_ace, 16, 6) == 0


@pytest.mark.parametrize("as_bool", [True, False])
def test_plot_policy_marks_exactly_the_disagreements(as_bool):
    reference = {k: optimal(*k) for k in STATES}
    changed = [(16, 10, False), (13, 2, False), (18, 9, True)]
    ace = bool if as_bool else int
    policy = {(s, d, ace(a)): np.int64(v) for (s, d, a), v in reference.items()}
    for s, d, a in changed:
        policy[(s, d, a)] = np.int64(1 - reference[(s, d, a)])
    # A state outside the chart and a missing state are not disagreements.
    policy[(8, 3, False)] = 1 - reference[(8, 3, False)]
    del policy[(12, 5, True)]

    fig = plot_policy(policy, reference, title="MC control")
    assert len(fig.axes) == 5  # 2 x 2 panels + colour bar
    assert disagreement_markers(fig) == 3
    assert re.search(r"\b3 disagreements\b", fig.get_suptitle())
    assert fig.get_suptitle().startswith("MC control")

    # The markers sit on the centres of the changed cells of the learned panels.
    for name, ace in (("Learned: usable ace", 1), ("Learned: no usable ace", 0)):
        ax = panel(fig, name)
        (markers,) = [c for c in ax.collections if c.get_gid() == "disagreements"]
        got = {(int(y - 0.5) + 12, int(x - 0.5) + 1) for x, y in markers.get_offsets()}
        assert got == {(s, d) for s, d, a in changed if a == ace}


def test_plot_policy_identical_reference_has_no_markers():
    reference = {k: optimal(*k) for k in STATES}
    fig = plot_policy(dict(reference), reference)
    assert disagreement_markers(fig) == 0
    assert "0 disagreements" in fig.get_suptitle()


def test_plot_policy_rejects_non_actions():
    with pytest.raises(ValueError, match="STICK"):
        plot_policy({(15, 3, False): 2})
    with pytest.raises(ValueError, match="STICK"):
        plot_policy({(15, 3, False): np.array([0.5, 0.5])})


# --------------------------------------------------------------------------- the fixed layout


def _assert_laid_out(fig):
    """Every axes' decorations (tick labels, labels, titles) lie inside the figure and off every
    other axes, and no two axes overlap: the fixed layout leaves room for what it holds."""
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    whole = fig.bbox
    boxes = [(ax, ax.get_window_extent(renderer), ax.get_tightbbox(renderer)) for ax in fig.axes]
    for _, _, tight in boxes:
        assert whole.x0 <= tight.x0 and tight.x1 <= whole.x1 and whole.y0 <= tight.y0 and tight.y1 <= whole.y1
    for i, (a, panel_a, tight_a) in enumerate(boxes):
        for b, panel_b, tight_b in boxes[i + 1 :]:
            assert not tight_a.overlaps(panel_b), (a.get_title(), b.get_title())
            assert not tight_b.overlaps(panel_a), (b.get_title(), a.get_title())
    return [ax for ax, _, _ in boxes]


@pytest.mark.parametrize("with_reference", [False, True])
def test_heatmap_figures_are_laid_out_once_without_a_layout_engine(with_reference):
    exact = {k: value(*k) for k in STATES}
    reference = {k: optimal(*k) for k in STATES}
    figures = [
        plot_v({k: v + 0.03 for k, v in exact.items()}, exact if with_reference else None, title="V", annot=False),
        plot_policy(reference, dict(reference) if with_reference else None, title="Policy"),
    ]
    for fig in figures:
        assert fig.get_layout_engine() is None  # nothing re-measures the texts at each draw
        axes = _assert_laid_out(fig)
        heatmaps = heatmap_axes(fig)
        bars = [ax for ax in axes if ax not in heatmaps]
        assert bars and all(bar.get_position().x0 > max(h.get_position().x1 for h in heatmaps) for bar in bars)
        # The suptitle sits above every panel's title.
        top = fig.transFigure.inverted().transform(fig._suptitle.get_window_extent().p0)[1]
        assert all(top >= fig.transFigure.inverted().transform(ax.title.get_window_extent().p1)[1] for ax in heatmaps)
    if with_reference:  # once: a taller range of sums stretches the rows, still laid out
        _assert_laid_out(plot_v(exact, exact, sums=range(4, 22), annot=False))


def _saved(fig, **kwargs):
    """The bytes ``fig.savefig`` writes, and how many times it drew the figure (draw events)."""
    import io

    draws = []
    cid = fig.canvas.mpl_connect("draw_event", lambda event: draws.append(event))
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, **kwargs)
    finally:
        fig.canvas.mpl_disconnect(cid)
    return buffer.getvalue(), len(draws)


@pytest.mark.slow
def test_savefig_tight_draws_a_fixed_layout_once_and_saves_what_matplotlib_saves():
    """Differential: savefig(bbox_inches="tight") of a heatmap figure to PNG skips matplotlib's
    first, measuring pass (one draw, not two) and writes the very bytes matplotlib's own
    two-pass save writes (``fixed_layout = False`` restores it), at any dpi; SVG and PDF files
    keep both passes and are matplotlib's bytes too."""
    exact = {k: value(*k) for k in STATES}
    policy = {k: optimal(*k) for k in STATES}
    flipped = {**policy, (12, 4, 0): 1 - policy[(12, 4, 0)]}
    partial = {k: v for k, v in exact.items() if k[1] != 7}
    cases = [
        (lambda: plot_v({k: v + 0.03 for k, v in exact.items()}, exact, title="V"), "png", 120),
        (lambda: plot_policy(flipped, title="P"), "svg", 72),
        (lambda: plot_policy(flipped, policy), "png", 72),
        (lambda: plot_policy(flipped, policy, title="P"), "pdf", 72),
        (lambda: plot_v(partial, sums=range(4, 22), annot=False, figsize=(9, 12)), "png", 100),
    ]
    stamp = {"svg": {"Date": None}, "pdf": {"CreationDate": None}, "png": None}
    import warnings

    from fastgym.plot import MissingStates

    for make, fmt, dpi in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingStates)
            fig = make()
        assert fig.fixed_layout
        kwargs = dict(format=fmt, dpi=dpi, bbox_inches="tight", metadata=stamp[fmt])
        with plt.rc_context({"svg.hashsalt": "fastgym"}):  # the same ids in both SVG files
            ours, ours_draws = _saved(fig, **kwargs)
            fig.fixed_layout = False
            theirs, their_draws = _saved(fig, **kwargs)
        assert (ours_draws, their_draws) == (1 if fmt == "png" else 2, 2), (fmt, dpi)
        assert ours == theirs, (fmt, dpi)
    # Any other figure (a layout engine, or drawn into a given figure) keeps both passes.
    curve = plot_learning_curve([1, 2, 3], [1, 2, 3])
    assert not curve.fixed_layout and _saved(curve, format="png", bbox_inches="tight")[1] == 2


@pytest.mark.slow
def test_saved_pixels_are_those_of_matplotlibs_own_save(tmp_path):
    """Differential: the PNG a heatmap figure saves (one draw, each tick label measured once
    per string and font, zlib's fastest level) decodes to the very pixels that matplotlib's
    own ``Figure.savefig`` of that figure writes (two passes for "tight", every text measured
    each time, PIL's default level), with "tight" or without, at several dpi (one a figure);
    with the user's own ``pil_kwargs`` the bytes are matplotlib's too. Afterwards the figure
    keeps no measurement (it pickles and draws as before)."""
    exact = {k: value(*k) for k in STATES}
    policy = {k: optimal(*k) for k in STATES}
    flipped = {**policy, (12, 4, 0): 1 - policy[(12, 4, 0)], (18, 9, 1): 1 - policy[(18, 9, 1)]}
    partial = {k: v + 0.02 for k, v in exact.items() if k != (15, 6, 1)}
    import warnings

    from fastgym.plot import MissingStates

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingStates)
        figures = [plot_v(partial, exact, title="V"), plot_policy(flipped, policy), plot_policy(flipped, title="P")]
    saves = (dict(dpi=120, bbox_inches="tight"), dict(dpi=72), dict(dpi=100, bbox_inches="tight"))
    for fig, kwargs in zip(figures, saves):
        ours, draws = _saved(fig, format="png", **kwargs)
        buffer = io.BytesIO()
        Figure.savefig(fig, buffer, format="png", **kwargs)  # matplotlib's savefig, not the lecture's
        theirs = buffer.getvalue()
        assert draws == 1 and ours != theirs  # another zlib level, the same image:
        mine, native = (plt.imread(io.BytesIO(data), format="png") for data in (ours, theirs))
        assert mine.shape == native.shape
        np.testing.assert_array_equal(mine, native)
        assert fig.text_boxes is None
        pickle.loads(pickle.dumps(fig))
    chosen = dict(format="png", dpi=90, bbox_inches="tight", pil_kwargs={"compress_level": 9})
    buffer = io.BytesIO()
    Figure.savefig(figures[2], buffer, **chosen)
    assert _saved(figures[2], **chosen)[0] == buffer.getvalue()
    # The format comes from the file name, as matplotlib finds it: no PNG options for a PDF.
    figures[1].savefig(tmp_path / "policy.pdf")
    assert (tmp_path / "policy.pdf").read_bytes()[:5] == b"%PDF-"
    figures[1].savefig(tmp_path / "policy")  # no extension: rcParams["savefig.format"], PNG
    assert (tmp_path / "policy.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _with_matplotlib_ticks(fig):
    """``fig`` with each heatmap's tick labels made as matplotlib ``Tick``s, the way
    ``_heatmap`` made them before they were plain texts (``tick_params`` of length 0, then
    ``set_xticks``/``set_yticks`` with labels), and its axis labels placed by matplotlib's own
    ``Axis`` layout again."""
    for ax in heatmap_axes(fig):
        xs, ys = ax.tick_texts
        x_at, y_at = ax.get_xticks(), ax.get_yticks()
        x_labels, y_labels = [t.get_text() for t in xs], [t.get_text() for t in ys]
        for text in (*xs, *ys):
            text.remove()
        ax.tick_texts = ((), ())
        ax.tick_params(axis="both", length=0, labelsize=9, bottom=False, left=False)
        ax.tick_params(axis="y", labelrotation=0)
        ax.set_xticks(x_at, labels=x_labels)
        ax.set_yticks(y_at, labels=y_labels, verticalalignment="center")
        # The labels' transforms are matplotlib's defaults; let the Axis place them again.
        ax.xaxis._autolabelpos = ax.yaxis._autolabelpos = True
        assert len(ax.xaxis.get_major_ticks()) == len(x_labels)
    return fig


def _drawn(fig, dpi):
    """The RGB pixels of ``fig`` drawn on its Agg canvas at ``dpi``."""
    fig.dpi = dpi
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def _box_slices(box, height):
    """Rows and columns of an image ``height`` pixels tall under display box ``box`` padded by
    two pixels."""
    box = box.padded(2)
    return slice(int(height - box.y1), int(np.ceil(height - box.y0))), slice(int(box.x0), int(np.ceil(box.x1)))


def _blurred(ink):
    """``ink`` averaged over each pixel's 3 x 3 neighbourhood: differences of anti-aliasing
    (a glyph's edge a fraction of a pixel further) mostly cancel, a different shape does not."""
    padded = np.pad(ink, 1)
    return sum(padded[i : i + ink.shape[0], j : j + ink.shape[1]] for i in range(3) for j in range(3)) / 9


def _assert_texts_alike(mine, theirs, boxes):
    """Image ``mine`` draws, under each of ``boxes`` (the display boxes of the texts of image
    ``theirs``), the same text as ``theirs`` within anti-aliasing: as much ink (within a
    quarter: unhinted shapes against hinted glyph bitmaps), centred on the same spot (within
    0.7 pixel; a text moved by a pixel is not) and of the same shape (the 3 x 3-blurred inks
    differ by less than 40% of the ink; a wrong size or weight does not). Returns the mask of
    the pixels outside every box, for the caller to compare exactly."""
    height = theirs.shape[0]
    outside = np.ones(theirs.shape[:2], dtype=bool)
    for box in boxes:
        rows, cols = _box_slices(box, height)
        outside[rows, cols] = False
        background = np.median(theirs[rows, cols].reshape(-1, 3), axis=0)
        ink_theirs, ink_mine = (np.abs(p[rows, cols].astype(float) - background).sum(axis=-1) for p in (theirs, mine))
        assert 0.75 < ink_mine.sum() / ink_theirs.sum() < 1.25, box
        (_, x_t, y_t), (_, x_m, y_m) = (_ink(p[rows, cols], background) for p in (theirs, mine))
        assert abs(x_m - x_t) < 0.7 and abs(y_m - y_t) < 0.7, (box, x_m - x_t, y_m - y_t)
        assert np.abs(_blurred(ink_mine) - _blurred(ink_theirs)).sum() < 0.4 * ink_theirs.sum(), box
    return outside


def _tick_label_boxes(fig):
    """The display boxes of the tick labels of ``fig``'s heatmaps, as last drawn."""
    renderer = fig.canvas.get_renderer()
    return [
        text.get_window_extent(renderer)
        for ax in heatmap_axes(fig)
        for text in (*ax.get_xticklabels(), *ax.get_yticklabels())
    ]


def _assert_outlines_of_tick_labels(fig):
    """Each heatmap of ``fig`` draws its tick labels as one collection of their strings'
    outlines (those ``TextPath`` makes in the labels' font and size), none as text."""
    from fastgym.plot import TICK_LABELS_GID

    expected = {}  # (string, font) -> TextPath's outline, vertices and codes
    for ax in heatmap_axes(fig):
        (outlines,) = [c for c in ax.collections if c.get_gid() == TICK_LABELS_GID]
        labels = [*ax.get_xticklabels(), *ax.get_yticklabels()]
        assert len(outlines.get_paths()) == len(labels) == len(outlines.get_offsets())
        for path, label in zip(outlines.get_paths(), labels):
            key = (label.get_text(), label.get_fontproperties())
            if key not in expected:
                expected[key] = _outline_of(*key)
            _assert_same_outline(path, *key, outline=expected[key])


@pytest.mark.slow
def test_tick_labels_are_texts_drawn_as_matplotlibs_ticks_within_anti_aliasing():
    """Differential: a heatmap's tick labels are plain texts (no ``Tick`` is made for them),
    drawn as the outlines of their strings, and its axis labels are placed by
    ``HeatmapAxes``; drawn, the figure has the very pixels of the same figure with
    matplotlib's ``Tick``s and ``Axis`` label layout instead everywhere but under the tick
    labels, and under each the same text within anti-aliasing (:func:`_assert_texts_alike`),
    with one- and two-digit sums (labels of different widths) and a two-line title; saved
    tight, the same crop. ``get_xticklabels``/``get_yticklabels`` and ``get_xticks``/
    ``get_yticks`` give the same strings, positions and text properties as the Ticks'."""
    import warnings

    from fastgym.plot import MissingStates

    exact = {k: value(*k) for k in STATES}
    policy = {k: optimal(*k) for k in STATES}
    flipped = {**policy, (12, 4, 0): 1 - policy[(12, 4, 0)], (18, 9, 1): 1 - policy[(18, 9, 1)]}
    partial = {k: v + 0.02 for k, v in exact.items() if k != (15, 6, 1)}
    makers = [
        lambda: plot_v(partial, title="V", sums=range(4, 22)),
        lambda: plot_policy(flipped, policy),
        lambda: plot_policy(flipped, title="P"),
    ]
    props = ("fontsize", "color", "horizontalalignment", "verticalalignment", "rotation", "fontfamily")
    for make in makers:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingStates)
            ours, native = make(), _with_matplotlib_ticks(make())
        for ax, theirs in zip(heatmap_axes(ours), heatmap_axes(native)):
            assert ax.xaxis.get_majorticklocs().size == 0 and ax.yaxis.get_majorticklocs().size == 0
            for mine, tick in (
                (ax.get_xticklabels(), theirs.get_xticklabels()),
                (ax.get_yticklabels(), theirs.get_yticklabels()),
            ):
                assert [t.get_text() for t in mine] == [t.get_text() for t in tick]
                for a, b in zip(mine, tick):  # their getters (properties() would measure each text)
                    assert [getattr(a, f"get_{k}")() for k in props] == [getattr(b, f"get_{k}")() for k in props]
            np.testing.assert_array_equal(ax.get_xticks(), theirs.get_xticks())
            np.testing.assert_array_equal(ax.get_yticks(), theirs.get_yticks())
            assert (ax.get_xlabel(), ax.get_ylabel()) == ("Dealer showing", "Player sum")
        mine, theirs = _drawn(ours, 100), _drawn(native, 100)
        _assert_outlines_of_tick_labels(ours)
        outside = _assert_texts_alike(mine, theirs, _tick_label_boxes(native))
        np.testing.assert_array_equal(mine[outside], theirs[outside])
        # What savefig(bbox_inches="tight") crops to: the same box.
        boxes = [fig.get_tightbbox(fig.canvas.get_renderer()).extents for fig in (ours, native)]
        np.testing.assert_array_equal(*boxes)


def test_tick_label_comparison_fails_on_a_moved_missing_or_other_label():
    """:func:`_assert_texts_alike` tells a tick label moved by one pixel, one not drawn, and
    one of another size or weight from matplotlib's."""
    policy = {k: optimal(*k) for k in STATES}
    ours, native = plot_policy(policy), _with_matplotlib_ticks(plot_policy(policy))
    theirs = _drawn(native, 100)
    boxes = _tick_label_boxes(native)
    mine = _drawn(ours, 100)
    _assert_texts_alike(mine, theirs, boxes)
    rows, cols = _box_slices(boxes[10], theirs.shape[0])  # the label "12" of the first panel
    for axis in (0, 1):
        moved = mine.copy()
        moved[rows, cols] = np.roll(mine[rows, cols], 1, axis=axis)
        with pytest.raises(AssertionError):
            _assert_texts_alike(moved, theirs, boxes)
    label = heatmap_axes(ours)[0].get_yticklabels()[0]
    for change, undo in (
        (lambda: label.set_visible(False), lambda: label.set_visible(True)),
        (lambda: label.set_fontsize(10), lambda: label.set_fontsize(9)),
        (lambda: label.set_fontweight("bold"), lambda: label.set_fontweight("normal")),
    ):
        change()
        with pytest.raises(AssertionError):
            _assert_texts_alike(_drawn(ours, 100), theirs, boxes)
        undo()


def test_tick_labels_measured_once_per_string_in_a_save_as_matplotlib_measures_them():
    """While a heatmap figure is saved (``text_boxes`` set), its tick labels' window extents
    are the very boxes matplotlib's ``Text.get_window_extent`` gives, at 72, 100 and 120 dpi,
    from one layout per string and font (20 strings: A..10 and the sums), not per label; and
    each heatmap's tight box (which does not measure its tick labels again) is the very box
    of matplotlib's ``Axes.get_tightbbox``, which measures every child."""
    from matplotlib.axes import Axes
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.text import Text

    fig = plot_v({k: value(*k) for k in STATES}, reference={k: value(*k) + 0.01 for k in STATES})
    labels = [text for ax in heatmap_axes(fig) for texts in ax.tick_texts for text in texts]
    assert len(labels) == 6 * 20
    for dpi in (72, 100, 120):
        fig.dpi = dpi
        renderer = RendererAgg(int(fig.bbox.width), int(fig.bbox.height), dpi)
        fig.text_boxes = {}
        try:
            ours = [label.get_window_extent(renderer).extents for label in labels]
            assert len(fig.text_boxes) == 20
        finally:
            del fig.text_boxes
        theirs = [Text.get_window_extent(label, renderer).extents for label in labels]
        np.testing.assert_array_equal(ours, theirs)
        # Outside a save every call measures the text, as matplotlib does.
        np.testing.assert_array_equal([label.get_window_extent(renderer).extents for label in labels], theirs)
        long = heatmap_axes(fig)[0].get_xticklabels()[-1]
        long.set_text("10, and a label that sticks out")  # so the labels' boxes count
        fig.text_boxes = {}
        try:
            for ax in heatmap_axes(fig):
                mine = ax.get_tightbbox(renderer).extents  # places the axis labels first
                np.testing.assert_array_equal(mine, Axes.get_tightbbox(ax, renderer).extents)
            assert heatmap_axes(fig)[0].get_tightbbox(renderer).x1 == long.get_window_extent(renderer).x1
        finally:
            del fig.text_boxes
            long.set_text("10")


def _png(data):
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)


def test_saved_heatmaps_clip_nothing():
    """Every drawn pixel of a saved heatmap figure lies inside the image, off its margin: with
    bbox_inches="tight" a band of pad_inches around the image is blank and the crop is tight
    (ink within two pixels of that band on every side); saved as laid out (no "tight"), the
    fixed layout's own margins are blank. This includes the cell values, which are outside
    matplotlib's layout (``set_in_layout(False)``) and so not measured by "tight". Each kind
    of figure is saved both ways, each save of a figure of its own built alike (so that what
    one save might leave on a figure cannot hide a fault of the other)."""
    exact = {k: value(*k) for k in STATES}
    policy = {k: optimal(*k) for k in STATES}
    flipped = {**policy, (12, 4, 0): 1 - policy[(12, 4, 0)]}
    dpi, pad = 100, 0.1
    makers = (
        lambda: plot_v({k: v + 0.03 for k, v in exact.items()}, exact, title="V"),
        lambda: plot_policy(flipped, policy),
    )
    for make, tight in ((make, tight) for make in makers for tight in (True, False)):
        kwargs = dict(bbox_inches="tight", pad_inches=pad) if tight else {}
        fig = make()  # (a build costs about a third of a save)
        image = _png(_saved(fig, format="png", dpi=dpi, **kwargs)[0])
        plt.close(fig)
        ink = np.abs(image - 255).sum(axis=-1) > 0
        rows, cols = np.nonzero(ink)
        margin = int(pad * dpi) - 1 if tight else 2
        height, width = ink.shape
        assert rows.min() >= margin and cols.min() >= margin
        assert rows.max() < height - margin and cols.max() < width - margin
        if tight:
            band = int(pad * dpi) + 2
            assert rows.min() <= band and cols.min() <= band
            assert rows.max() >= height - 1 - band and cols.max() >= width - 1 - band


# --------------------------------------------------------------------------- plot_learning_curve


def test_learning_curve_single_run_line_only():
    x = np.arange(1, 11) * 100
    y = np.linspace(-0.5, -0.1, 10)
    fig = plot_learning_curve(x, y, label="MC")
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    ax = fig.axes[0]
    (line,) = ax.lines
    np.testing.assert_allclose(line.get_ydata(), y)
    assert not ax.collections  # no band
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["MC"]


def band_limits(ax):
    """Lower and upper edge of the (single) fill_between band."""
    (poly,) = ax.collections
    vertices = poly.get_paths()[0].vertices
    return vertices[:, 1].min(), vertices[:, 1].max()


def test_learning_curve_runs_mean_and_95_band():
    rng = np.random.default_rng(0)
    x = np.arange(5)
    runs = rng.normal(size=(4, 5))
    fig = plot_learning_curve(x, runs)
    ax = fig.axes[0]
    np.testing.assert_allclose(ax.lines[0].get_ydata(), runs.mean(axis=0))
    half = 3.182 * runs.std(axis=0, ddof=1) / 2  # t(0.975, 3 dof) * sem with 4 runs
    low, high = band_limits(ax)
    assert low == pytest.approx((runs.mean(axis=0) - half).min())
    assert high == pytest.approx((runs.mean(axis=0) + half).max())


def test_learning_curve_band_options_and_shared_axes():
    x = np.arange(3)
    runs = np.array([[0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]])
    fig = plot_learning_curve(x, runs, band="percentile", label="a")
    ax = fig.axes[0]
    assert band_limits(ax) == pytest.approx((0.05, 3.95))
    again = plot_learning_curve(x, runs[0], ax=ax, band=(runs[0] - 1, runs[0] + 1), label="b")
    assert again is fig and len(ax.lines) == 2 and len(ax.collections) == 2
    plot_learning_curve(x, runs, ax=ax, band=False)
    assert len(ax.collections) == 2
    with pytest.raises(ValueError, match="n = len"):
        plot_learning_curve(x, np.zeros(4))
    with pytest.raises(ValueError, match="band"):
        plot_learning_curve(x, runs, band="sideways")


# --------------------------------------------------------------------------- all figures


def _all_figures():
    exact = {k: value(*k) for k in STATES}
    reference = {k: optimal(*k) for k in STATES}
    return [
        plot_v(exact),
        plot_v(exact, exact),
        plot_policy(reference),
        plot_policy(reference, reference),
        plot_learning_curve([1, 2, 3], [[1, 2, 3], [2, 3, 4]]),
    ]


@pytest.mark.slow
def test_figures_are_pyplot_figures_that_save_to_png_and_pickle(tmp_path):
    for i, fig in enumerate(_all_figures()):
        assert plt.fignum_exists(fig.number)  # so plt.show() shows them in a script
        clone = pickle.loads(pickle.dumps(fig))
        assert len(clone.axes) == len(fig.axes)
        path = tmp_path / f"figure{i}.png"
        fig.savefig(path)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_draws_into_given_figure():
    fig = Figure()
    sub_v, sub_policy = fig.subfigures(1, 2)
    assert plot_v({k: value(*k) for k in STATES}, fig=sub_v) is fig
    assert plot_policy({k: optimal(*k) for k in STATES}, fig=sub_policy) is fig
    assert len(fig.axes) == 6


def test_module_does_not_change_the_backend():
    import importlib

    import fastgym.plot

    before = matplotlib.get_backend()
    importlib.reload(fastgym.plot)
    assert matplotlib.get_backend() == before


NOTEBOOK_CHECK = r"""
from IPython.core.interactiveshell import InteractiveShell
from IPython.utils.capture import capture_output

class Shell(InteractiveShell):
    def enable_gui(self, gui=None):
        pass

shell = Shell.instance()
shell.run_cell("%matplotlib inline")
shell.run_cell("from fastgym.plot import plot_v")
shell.run_cell("V = {(s, d, 1): 0.5 for s in range(12, 22) for d in range(1, 11)}")
for code in ["plot_v(V)", "fig = plot_v(V)", "fig = plot_v(V); fig"]:
    with capture_output() as cap:
        result = shell.run_cell(code)
    assert result.success
    shown = sum("image/png" in out.data for out in cap.outputs)
    # A notebook also renders the cell's value; the base shell only prints its text, so ask the
    # formatter what a notebook would show (our figure shows itself instead, returning nothing).
    with capture_output():
        shown += "image/png" in shell.display_formatter.format(result.result)[0]
    print(shown)
"""


@pytest.mark.slow
def test_notebook_shows_a_returned_figure_once():
    """With the inline backend, `plot_v(V)` as a cell's last line draws one picture, not two."""
    import subprocess
    import sys

    pytest.importorskip("IPython")
    pytest.importorskip("matplotlib_inline")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", NOTEBOOK_CHECK], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["1", "1", "1"], out.stdout + out.stderr


# --------------------------------------------------------------------------- what is missing


def test_empty_or_off_chart_tables_are_refused_with_what_is_missing():
    with pytest.raises(ValueError, match=r"V is empty: there is no state value to draw"):
        plot_v({})
    with pytest.raises(ValueError, match=r"policy is empty: there is no state action to draw"):
        plot_policy({})
    with pytest.raises(ValueError, match=r"reference is empty"):
        plot_v({k: value(*k) for k in STATES}, {})
    low = {(s, d, a): 0.1 for s in range(4, 12) for d in range(1, 11) for a in (0, 1)}
    with pytest.raises(ValueError, match=r"none of the 160 states of V is on the chart .*sums run 4\.\.11; pass sums="):
        plot_v(low)
    fig = plot_v(low, sums=range(4, 12))  # shown when asked for
    assert cell(panel(fig, "No usable ace"), 7, 3, sums=range(4, 12)) == pytest.approx(0.1)


def test_a_partial_table_warns_naming_the_missing_states():
    from fastgym.plot import MissingStates

    V = {k: value(*k) for k in STATES if not (k[0] == 13 and k[2])}  # no usable-ace 13s
    with pytest.warns(MissingStates, match=r"V has no value for 10 of the 200 states on the chart") as caught:
        fig = plot_v(V)
    message = str(caught[0].message)
    assert "(13, 1, 1), (13, 2, 1)" in message and "and 2 more" in message
    assert caught[0].filename == __file__  # points at the caller's line
    assert "10 states missing" in panel(fig, "Usable ace").get_title()
    policy = {k: optimal(*k) for k in STATES}
    del policy[(16, 10, False)]
    with pytest.warns(
        MissingStates, match=r"policy has no action for 1 of the 200 states on the chart, drawn hatched: \(16, 10, 0\)$"
    ):
        plot_policy(policy)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a complete table draws silently
        plot_v({k: value(*k) for k in STATES})
        plot_policy({k: optimal(*k) for k in STATES})


# --------------------------------------------------------------------------- seaborn's picture


def _seaborn_panel(ax, data, sums, *, cmap, vmin, vmax, annot, fmt):
    """What fastgym.plot drew with seaborn before it drew its heatmaps itself."""
    import seaborn as sns

    sns.heatmap(
        data,
        ax=ax,
        cmap=cmap,
        vmin=vmin,
        vmax=vmax,
        annot=annot,
        fmt=fmt,
        annot_kws={"fontsize": 7.5},
        cbar=False,
        square=True,
        linewidths=0.5,
        linecolor="white",
        xticklabels=DEALER_LABELS,
        yticklabels=list(sums),
    )
    ax.invert_yaxis()
    for text in ax.texts:
        if text.get_text().lstrip("+-") == f"{0:{fmt.lstrip('+')}}":
            text.set_text(text.get_text().lstrip("+-"))
    ax.set_xlabel("Dealer showing")
    ax.set_ylabel("Player sum")
    ax.tick_params(axis="both", length=0, labelsize=9)
    ax.tick_params(axis="y", labelrotation=0)
    ax.patch.set_facecolor("#f4f4f4")  # the missing cells' hatched background
    ax.patch.set_hatch("///")
    ax.patch.set_edgecolor("#c8c8c8")
    if hasattr(ax.patch, "set_hatchcolor"):
        ax.patch.set_hatchcolor("#c8c8c8")
    ax.set_title("T\n(1 state missing, hatched)", fontsize=11)


def _ink(patch, background):
    """Ink of a text in an RGB patch: how far each pixel is from the cell's colour."""
    weight = np.abs(patch.astype(float) - background).sum(axis=-1)
    rows, cols = np.indices(weight.shape)
    total = weight.sum()
    return total, (weight * cols).sum() / total, (weight * rows).sum() / total


@pytest.mark.parametrize(
    "cmap, vmin, vmax, annot, fmt",
    [("RdBu", -1.0, 1.0, True, ".2f"), ("PuOr_r", -0.2, 0.2, True, "+.2f"), ("RdBu", -1.0, 1.0, False, "")],
)
def test_heatmap_is_the_picture_seaborn_drew(cmap, vmin, vmax, annot, fmt):
    """Differential: a panel drawn by fastgym.plot is seaborn.heatmap's: its tick labels the
    same texts within anti-aliasing (:func:`_assert_texts_alike`), and without values, pixel
    for pixel elsewhere. With values: the same strings at the same cell centres in the same
    colours, and the same pixels everywhere but where seaborn's texts are; there fastgym's outlines are as
    wide as the texts (within 1.5 pixels: hinted glyphs are whole pixels wide) and put as much ink (within a fifth: shapes against
    hinted glyph bitmaps) centred on the same spot (within 0.6 pixel)."""
    pytest.importorskip("seaborn")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import to_rgba

    from fastgym.plot import HeatmapAxes, _heatmap

    rng = np.random.default_rng(3)
    data = rng.uniform(vmin, vmax, size=(10, 10)).round(3)
    data[2, 3] = np.nan
    data[5, 5] = -0.001  # written "0.00" / "+0.00" without a sign
    pictures, written, boxes = [], [], []
    for draw in ("seaborn", "fastgym"):
        fig = Figure(figsize=(5, 5), dpi=100)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0.15, 0.15, 0.8, 0.8), axes_class=HeatmapAxes if draw == "fastgym" else None)
        kw = dict(cmap=cmap, vmin=vmin, vmax=vmax, annot=annot, fmt=fmt)
        if draw == "seaborn":
            _seaborn_panel(ax, data, SUMS, **kw)
        else:
            _heatmap(ax, data, list(SUMS), title="T", **kw)
        fig.canvas.draw()
        pictures.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        if draw == "seaborn":
            label_boxes = _tick_label_boxes(fig)
            texts = ax.texts
            written.append(sorted((t.get_position(), t.get_text(), to_rgba(t.get_color())) for t in texts))
            renderer = fig.canvas.get_renderer()
            boxes = [t.get_window_extent(renderer).padded(2) for t in texts]
            widths = {t.get_position(): t.get_window_extent(renderer).width for t in texts}
        elif annot:
            assert list(ax.texts) == [*ax.tick_texts[0], *ax.tick_texts[1]]  # no text per cell
            (values,) = [c for c in ax.collections if c.get_gid() == CELL_VALUES_GID]
            rgba = [tuple(c) for c in values.get_facecolors()]
            written.append(sorted((tuple(xy), t, c) for xy, t, c in zip(values.get_offsets(), values.strings, rgba)))
            for xy, path in zip(values.get_offsets(), values.get_paths()):  # the text's size, in pixels
                assert path.get_extents().width * fig.dpi / 72 == pytest.approx(widths[tuple(xy)], abs=1.5)
    seaborn, ours = pictures
    outside = _assert_texts_alike(ours, seaborn, label_boxes)  # the tick labels, within anti-aliasing
    if not annot:
        np.testing.assert_array_equal(seaborn[outside], ours[outside])
        return
    assert written[0] == written[1] and len(written[0]) == 99  # strings, places, colours
    height = seaborn.shape[0]
    for box in boxes:
        rows = slice(int(height - box.y1), int(np.ceil(height - box.y0)))
        cols = slice(int(box.x0), int(np.ceil(box.x1)))
        outside[rows, cols] = False
        background = np.median(seaborn[rows, cols].reshape(-1, 3), axis=0)
        (ink_s, x_s, y_s), (ink_o, x_o, y_o) = (_ink(p[rows, cols], background) for p in (seaborn, ours))
        assert 0.8 < ink_o / ink_s < 1.25
        assert abs(x_o - x_s) < 0.6 and abs(y_o - y_s) < 0.6
    np.testing.assert_array_equal(seaborn[outside], ours[outside])


def test_figure_5_1_says_plotting_before_each_picture(tmp_path):
    """The Figure 5.1 script says "plotting ..." before it draws each of its two pictures: first
    thing on stdout, and again before the RMSE curve (after the runs that curve needs)."""
    import subprocess
    import sys
    from pathlib import Path

    pytest.importorskip("fastgym._core")
    script = Path(__file__).resolve().parent.parent / "examples" / "sutton_barto" / "figure_5_1.py"
    argv = [sys.executable, str(script), "--budget", "0.001", "--rmse-episodes", "100,1000", "--out", str(tmp_path)]
    out = subprocess.run(argv, capture_output=True, text=True, timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "plotting ..." and lines.count("plotting ...") == 2
    second = lines.index("plotting ...", 1)
    assert any("RMSE" in line for line in lines[1:second])  # the first picture's numbers, then the curve's
    assert (tmp_path / "figure_5_1.png").exists() and (tmp_path / "figure_5_1_rmse.png").exists()
