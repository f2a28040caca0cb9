"""Writes crates/fastgym-core/src/render/car_racing_glyphs.bin: the glyphs CarRacing's reward
text can use (``f"{reward:04.0f}"`` gives ``-`` and digits), as pygame 2.6's SDL_ttf renders
them in its default font (freesansbold.ttf) at size 42, shaded white on black.

SDL_ttf composes a string from its glyphs' coverage bitmaps: each glyph at the pen position
rounded down to a pixel, the pen moving by the glyph's (hinted, whole-pixel) advance plus the
font's kerning of the pair (freesansbold has a `kern` table, scaled to 26.6 fixed point, not
rounded to pixels), the surface as wide as the last glyph's end and as high as the font. This
script takes each glyph's bitmap and advance from pygame's own rendering of it alone, the
pair kerning from the font's `kern` table (fontTools), and checks that the composition gives
pygame's rendering of every string from -999 to 9999 and a spread of 5-digit ones, pixel for
pixel, before it writes anything.

The file (little-endian): the glyph count ``n`` and the height (u8 each), the ``n`` characters
(ASCII), for each glyph its width (u8) and advance in 1/64 pixel (u16), the ``n * n`` kernings
in 1/64 pixel (i16, row: the left glyph), then each glyph's coverage (``width * height`` bytes,
row by row). Run: ``.venv/bin/python scripts/car_racing_glyphs.py`` (pygame and fontTools).
"""

from __future__ import annotations

import os
import struct
import sys
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np  # noqa: E402
import pygame  # noqa: E402
from fontTools.ttLib import TTFont  # noqa: E402

CHARS = "-0123456789"
SIZE = 42
OUT = Path(__file__).resolve().parent.parent / "crates/fastgym-core/src/render/car_racing_glyphs.bin"


def coverage(font: pygame.font.Font, text: str) -> np.ndarray:
    """pygame's shaded rendering of ``text`` (white on black): its grey levels, rows first."""
    surface = font.render(text, True, (255, 255, 255), (0, 0, 0))
    return pygame.surfarray.array3d(surface)[:, :, 0].T.astype(np.int32)


def compose(text: str, glyphs: dict, advance: dict, kern: dict) -> np.ndarray:
    """The string as SDL_ttf composes it from the glyphs (saturating sums where they meet)."""
    pen, xs = 0, []
    for i, c in enumerate(text):
        xs.append(pen >> 6)
        pen += advance[c] + (kern[c, text[i + 1]] if i + 1 < len(text) else 0)
    height = glyphs[text[0]].shape[0]
    out = np.zeros((height, xs[-1] + glyphs[text[-1]].shape[1]), np.int32)
    for x, c in zip(xs, text, strict=True):
        g = glyphs[c]
        out[:, x : x + g.shape[1]] = np.minimum(out[:, x : x + g.shape[1]] + g, 255)
    return out


def main() -> int:
    pygame.font.init()
    path = os.path.join(os.path.dirname(pygame.__file__), pygame.font.get_default_font())
    font = pygame.font.Font(path, SIZE)
    glyphs = {c: coverage(font, c) for c in CHARS}
    advance = {c: font.metrics(c)[0][4] * 64 for c in CHARS}
    tt = TTFont(path)
    names = tt.getBestCmap()
    table = tt["kern"].kernTables[0].kernTable
    upem = tt["head"].unitsPerEm
    units = {(a, b): table.get((names[ord(a)], names[ord(b)]), 0) for a in CHARS for b in CHARS}
    texts = [f"{r:04.0f}" for r in range(-999, 10000)] + [f"{r:04.0f}" for r in range(10000, 100000, 97)]
    texts += [c * 6 for c in CHARS] + ["-" + c * 5 for c in CHARS]
    want = {t: coverage(font, t) for t in texts}
    # The kerning in 26.6: FreeType's and HarfBuzz's scalings differ only in how they round.
    roundings = {
        "nearest": lambda k: int(np.floor(k * SIZE * 64 / upem + 0.5)),
        "down": lambda k: int(np.floor(k * SIZE * 64 / upem)),
        "fixed 16.16": lambda k: (k * 176161 + 0x8000) >> 16 if k >= 0 else -((-k * 176161 + 0x8000) >> 16),
    }
    for name, rounding in roundings.items():
        kern = {p: rounding(k) for p, k in units.items()}
        bad = [t for t in texts if not np.array_equal(compose(t, glyphs, advance, kern), want[t])]
        if not bad:
            break
        print(f"kerning rounded {name}: {len(bad)} strings differ (first {bad[0]!r})", file=sys.stderr)
    else:
        print("no rounding of the kerning gives pygame's strings", file=sys.stderr)
        return 1
    out = bytearray(struct.pack("<BB", len(CHARS), SIZE))
    out += CHARS.encode("ascii")
    for c in CHARS:
        assert glyphs[c].shape[0] == SIZE
        out += struct.pack("<BH", glyphs[c].shape[1], advance[c])
    for a in CHARS:
        for b in CHARS:
            out += struct.pack("<h", kern[a, b])
    for c in CHARS:
        out += glyphs[c].astype(np.uint8).tobytes()
    OUT.write_bytes(bytes(out))
    print(f"{OUT}: {len(out)} bytes; kerning rounded {name}; {len(texts)} strings checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
