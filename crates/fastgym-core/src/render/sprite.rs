//! Gymnasium's own pictures, and what pygame 2.6 does with them: the PNG sprites shipped
//! inside the installed gymnasium package (`gymnasium/envs/toy_text/img/...` and
//! `gymnasium/envs/classic_control/assets/clockwise.png`), decoded here and handled as
//! pygame handles the surfaces `pygame.image.load` makes of them (32-bit, straight
//! alpha): `pygame.transform.scale` (its nearest-neighbour stretch), `smoothscale` (its
//! SSE area-averaging shrink and bilinear expand), `flip`, and `Surface.blit` onto an
//! opaque surface (pygame's own blend, `d + (((s - d) * a + s) >> 8)`).
//!
//! Nothing is copied into fastgym: [`set_asset_root`] names the installed gymnasium
//! package (the bindings do this when the module loads) and each picture is read and
//! decoded once, on first use, then kept.

use super::canvas::{Canvas, Rgb};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, RwLock};

/// A picture with straight (not premultiplied) alpha: `height` rows of `width` pixels,
/// 4 bytes (R, G, B, A) each, top row first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sprite {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
}

/// Why a picture could not be had.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpriteError {
    /// No gymnasium package was named (see [`set_asset_root`]).
    NoRoot,
    /// The file could not be read.
    Read { path: String, reason: String },
    /// The file is not a PNG this decoder reads.
    Decode { path: String, reason: String },
}

impl fmt::Display for SpriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpriteError::NoRoot => {
                write!(f, "the gymnasium package whose pictures fastgym draws was not found")
            }
            SpriteError::Read { path, reason } => {
                write!(f, "cannot read Gymnasium's picture {path}: {reason} (reinstall gymnasium)")
            }
            SpriteError::Decode { path, reason } => {
                write!(f, "cannot decode Gymnasium's picture {path}: {reason} (reinstall gymnasium)")
            }
        }
    }
}

impl std::error::Error for SpriteError {}

impl Sprite {
    /// A fully transparent picture.
    pub fn new(width: usize, height: usize) -> Sprite {
        Sprite { width, height, rgba: vec![0; width * height * 4] }
    }

    /// Decodes a PNG into 8-bit RGBA (palettes and grey expanded, 16-bit channels cut to
    /// their high byte, an opaque alpha added where the file has none).
    pub fn decode_png(bytes: &[u8]) -> Result<Sprite, String> {
        let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        decoder.set_transformations(png::Transformations::normalize_to_color8() | png::Transformations::ALPHA);
        let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
        let size = reader.output_buffer_size().ok_or("the picture is too large")?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
        let (width, height) = (info.width as usize, info.height as usize);
        buf.truncate(info.buffer_size());
        let rgba = match info.color_type {
            png::ColorType::Rgba => buf,
            png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0], p[1]]).collect(),
            other => return Err(format!("unexpected colour type {other:?} after expansion")),
        };
        if rgba.len() != width * height * 4 {
            return Err(format!("decoded {} bytes for a {width}x{height} picture", rgba.len()));
        }
        Ok(Sprite { width, height, rgba })
    }

    fn at(&self, x: usize, y: usize) -> [u8; 4] {
        let i = (y * self.width + x) * 4;
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2], self.rgba[i + 3]]
    }

    /// `pygame.transform.scale(surface, (width, height))`: pygame's `stretch`, which
    /// steps through the source with integer error terms (an exact doubling, which pygame
    /// hands to `scale2xraw`, gives the same pixels).
    pub fn scaled(&self, width: usize, height: usize) -> Sprite {
        let mut out = Sprite::new(width, height);
        if width == 0 || height == 0 || self.width == 0 || self.height == 0 {
            return out;
        }
        let (sw2, sh2) = (2 * self.width as i64, 2 * self.height as i64);
        let (dw2, dh2) = (2 * width as i64, 2 * height as i64);
        let mut h_err = sh2 - dh2;
        let mut sy = 0usize;
        for y in 0..height {
            let mut w_err = sw2 - dw2;
            let mut sx = 0usize;
            for x in 0..width {
                let p = self.at(sx.min(self.width - 1), sy.min(self.height - 1));
                let o = (y * width + x) * 4;
                out.rgba[o..o + 4].copy_from_slice(&p);
                while w_err >= 0 {
                    sx += 1;
                    w_err -= dw2;
                }
                w_err += sw2;
            }
            while h_err >= 0 {
                sy += 1;
                h_err -= dh2;
            }
            h_err += sh2;
        }
        out
    }

    /// `pygame.transform.flip(surface, flip_x, flip_y)`.
    pub fn flipped(&self, flip_x: bool, flip_y: bool) -> Sprite {
        let mut out = Sprite::new(self.width, self.height);
        for y in 0..self.height {
            let sy = if flip_y { self.height - 1 - y } else { y };
            for x in 0..self.width {
                let sx = if flip_x { self.width - 1 - x } else { x };
                let o = (y * self.width + x) * 4;
                out.rgba[o..o + 4].copy_from_slice(&self.at(sx, sy));
            }
        }
        out
    }

    /// `pygame.transform.smoothscale(surface, (width, height))` with the SSE filters
    /// pygame 2.6 picks on x86-64: rows first, then columns, each shrunk by averaging
    /// areas in 2^-14 fixed point or expanded by bilinear interpolation.
    pub fn smoothscaled(&self, width: usize, height: usize) -> Sprite {
        if width == 0 || height == 0 {
            return Sprite::new(width, height);
        }
        if width == self.width && height == self.height {
            return self.clone();
        }
        let rows = if width < self.width {
            shrink(&self.rgba, self.width, width, self.height, true)
        } else if width > self.width {
            expand(&self.rgba, self.width, width, self.height, true)
        } else {
            self.rgba.clone()
        };
        let rgba = if height < self.height {
            shrink(&rows, self.height, height, width, false)
        } else if height > self.height {
            expand(&rows, self.height, height, width, false)
        } else {
            rows
        };
        Sprite { width, height, rgba }
    }
}

/// The steps of pygame's `filter_shrink_X_SSE` / `filter_shrink_Y_SSE` from `src_len` to
/// `dst_len` (fewer) pixels along a line, which are the same for every line: each source
/// pixel either adds whole to the output pixel being summed, or ends it, weighted by its
/// part `cut` (in 2^-14), the rest of it starting the next. The arithmetic is the MMX
/// code's, in 16-bit lanes, channel by channel.
struct Shrink {
    recip: u16,
    dst_len: usize,
    /// Per source pixel: 0 if it adds whole, else its part in the output pixel it ends.
    cut: Vec<u16>,
    /// Per output pixel, the source pixel that ends it and its part (the source ends at
    /// least `dst_len` output pixels; what follows the last of them is never written).
    ends: Vec<(usize, u16)>,
}

fn mulhi(a: u16, b: u16) -> u16 {
    ((a as u32 * b as u32) >> 16) as u16
}

fn pack(v: u16) -> u8 {
    (v as i16).clamp(0, 255) as u8
}

impl Shrink {
    fn new(src_len: usize, dst_len: usize) -> Shrink {
        let space = (0x4000 * src_len / dst_len) as u32;
        let recip = (0x4000_0000 / space) as u16;
        let mut counter = space;
        let mut cut = Vec::with_capacity(src_len);
        let mut ends = Vec::with_capacity(dst_len);
        for k in 0..src_len {
            if counter > 0x4000 {
                cut.push(0);
                counter -= 0x4000;
            } else {
                cut.push(counter as u16);
                if ends.len() < dst_len {
                    ends.push((k, counter as u16));
                }
                counter = counter.wrapping_add(space).wrapping_sub(0x4000);
            }
        }
        Shrink { recip, dst_len, cut, ends }
    }

    /// The source pixel `s` (one lane per value) that ends an output pixel: that pixel's
    /// values from the running sums `acc` go to `out` (if any), and `acc` restarts with
    /// the rest of `s`.
    #[inline(always)]
    fn end(&self, cut: u16, s: &[u8], acc: &mut [u16], out: Option<&mut [u8]>) {
        let frac = 0x4000u16.wrapping_sub(cut);
        match out {
            Some(out) => {
                for ((a, &v), o) in acc.iter_mut().zip(s).zip(out) {
                    let v = (v as u16) << 2;
                    *o = pack(mulhi(mulhi(v, cut).wrapping_add(*a), self.recip));
                    *a = mulhi(v, frac);
                }
            }
            None => {
                for (a, &v) in acc.iter_mut().zip(s) {
                    *a = mulhi((v as u16) << 2, frac);
                }
            }
        }
    }
}

/// The row pass of [`Shrink`] for `N`-channel pixels, with its buffers: each row's whole
/// pixels are summed run by run, then every output pixel is ended at once, lane by lane
/// (the sum carried into an output pixel is the part the pixel before it left over).
struct ShrinkLine<const N: usize> {
    steps: Shrink,
    /// Per lane (output pixel and channel): the ending pixel's part, and the rest.
    cut: Vec<u16>,
    frac: Vec<u16>,
    /// Per lane, for the row at hand: the whole pixels' sum, the ending pixel's value
    /// (times 4) and its part left over.
    sums: Vec<u16>,
    ends: Vec<u16>,
    rest: Vec<u16>,
    /// For RGB lines (`N` = 3): the first byte and the length in pixels of each of the
    /// first runs that [`short_runs_rgb`] sums (at most 10 pixels, 33 bytes from the
    /// first within the line).
    short: Vec<(usize, usize)>,
}

impl<const N: usize> ShrinkLine<N> {
    fn new(src_len: usize, dst_len: usize) -> ShrinkLine<N> {
        let steps = Shrink::new(src_len, dst_len);
        let cut: Vec<u16> = steps.ends.iter().flat_map(|&(_, c)| [c; N]).collect();
        let frac = cut.iter().map(|&c| 0x4000u16.wrapping_sub(c)).collect();
        let lanes = cut.len();
        let mut short = Vec::new();
        let mut k = 0;
        for &(end, _) in &steps.ends {
            if !(N == 3 && SHORT_RUNS_BY_SIMD && end - k <= 10 && k * 3 + 33 <= src_len * 3) {
                break;
            }
            short.push((k * 3, end - k));
            k = end + 1;
        }
        ShrinkLine { steps, cut, frac, sums: vec![0; lanes], ends: vec![0; lanes], rest: vec![0; lanes], short }
    }

    /// One line of `N`-channel pixels, contiguous, into `out` (`dst_len` pixels); `prev`, if
    /// given, must be the line of the call before (whose sums the buffers still hold).
    fn line(&mut self, src: &[u8], prev: Option<&[u8]>, out: &mut [u8]) {
        // Short RGB runs first, in a few vector instructions each, then the rest.
        assert_eq!(src.len(), self.steps.cut.len() * N, "ShrinkLine: the line's length");
        let prev = prev.filter(|p| p.len() == src.len());
        let done = self.short.len();
        let mut k = self.short.last().map_or(0, |&(b, n)| b / 3 + n + 1);
        short_runs_rgb(&self.short, src, prev, &mut self.sums, &mut self.ends);
        let lanes = self.sums.chunks_exact_mut(N).zip(self.ends.chunks_exact_mut(N)).skip(done);
        for (&(end, _), (sums, ends)) in self.steps.ends[done..].iter().zip(lanes) {
            let run = &src[k * N..end * N];
            // A run of one colour (most of a frame's) sums as its count times the colour,
            // which in 16 wrapping bits is the same.
            if run.len() > N && run[N..] == run[..run.len() - N] {
                let n = (end - k) as u16;
                for (a, &v) in sums.iter_mut().zip(run) {
                    *a = (v as u16).wrapping_mul(n);
                }
            } else {
                let mut acc = [0u16; N];
                for s in run.chunks_exact(N) {
                    for ch in 0..N {
                        acc[ch] = acc[ch].wrapping_add(s[ch] as u16);
                    }
                }
                sums.copy_from_slice(&acc);
            }
            for (e, &v) in ends.iter_mut().zip(&src[end * N..(end + 1) * N]) {
                *e = (v as u16) << 2;
            }
            k = end + 1;
        }
        for ((r, &v), &f) in self.rest.iter_mut().zip(&self.ends).zip(&self.frac) {
            *r = mulhi(v, f);
        }
        let recip = self.steps.recip;
        let lanes = self.sums.len();
        for i in 0..lanes.min(out.len()) {
            let carried = if i >= N { self.rest[i - N] } else { 0 };
            let here = mulhi(self.ends[i], self.cut[i]).wrapping_add(carried.wrapping_add(self.sums[i]));
            out[i] = pack(mulhi(here, recip));
        }
    }
}

/// Whether [`short_runs_rgb`] sums a line's first short RGB runs (SSE2, on x86-64 only).
/// Elsewhere [`ShrinkLine::new`] gives it no runs, so the run loop sums every run, and the
/// function only checks that it was given none.
const SHORT_RUNS_BY_SIMD: bool = cfg!(target_arch = "x86_64");

/// Per run length of 0 to 10 RGB pixels, the masks [`short_runs_rgb`] reads 32 bytes
/// with: the run's red bytes, its green bytes, and all its bytes.
#[cfg(target_arch = "x86_64")]
#[repr(C, align(16))]
struct RunMasks([[[u8; 32]; 3]; 11]);

#[cfg(target_arch = "x86_64")]
static RUN_MASKS: RunMasks = {
    let mut m = [[[0u8; 32]; 3]; 11];
    let mut n = 0;
    while n < 11 {
        let mut b = 0;
        while b < 3 * n {
            if b % 3 < 2 {
                m[n][b % 3][b] = 0xff;
            }
            m[n][2][b] = 0xff;
            b += 1;
        }
        n += 1;
    }
    RunMasks(m)
};

/// The row pass's first runs of RGB pixels, `runs` (each run's first byte in `src` and
/// its length in pixels, at most 10, 33 bytes from its first in `src`): each run's
/// channel sums into `sums` (exact, so the wrapping ones: each is below 2^13) and its
/// ending pixel times 4 into `end_values`. Each channel's bytes of the 32 from the run's
/// first are masked and summed by `psadbw`, blue as all the run's bytes less red and
/// green. A run whose 33 bytes are those of the line before (`prev`, whose sums the
/// buffers hold) keeps them.
#[cfg(target_arch = "x86_64")]
fn short_runs_rgb(runs: &[(usize, usize)], src: &[u8], prev: Option<&[u8]>, sums: &mut [u16], end_values: &mut [u16]) {
    use std::arch::x86_64::*;
    assert!(prev.is_none_or(|p| p.len() == src.len()));
    let lanes = sums.chunks_exact_mut(3).zip(end_values.chunks_exact_mut(3));
    for (&(b, n), (sums, end_values)) in runs.iter().zip(lanes) {
        assert!(b + 33 <= src.len());
        let masks = &RUN_MASKS.0[n];
        // SAFETY: SSE2 is part of x86-64. Every load reads 16 of the 33 bytes from `b`,
        // which (asserted above) are within `src` and `prev`, or of a mask array; `n` is
        // at most 10 (a mask's index), so the ending pixel's bytes `3 n .. 3 n + 3` are
        // among the 33.
        unsafe {
            let a = src.as_ptr().add(b);
            let lo = _mm_loadu_si128(a.cast());
            let hi = _mm_loadu_si128(a.add(16).cast());
            if let Some(prev) = prev {
                let p = prev.as_ptr().add(b);
                let same_lo = _mm_cmpeq_epi8(lo, _mm_loadu_si128(p.cast()));
                let same_hi = _mm_cmpeq_epi8(hi, _mm_loadu_si128(p.add(16).cast()));
                if *a.add(32) == *p.add(32) && _mm_movemask_epi8(_mm_and_si128(same_lo, same_hi)) == 0xffff {
                    continue;
                }
            }
            let zero = _mm_setzero_si128();
            let sum = |m: &[u8; 32]| {
                let (ml, mh) = (_mm_load_si128(m.as_ptr().cast()), _mm_load_si128(m.as_ptr().add(16).cast()));
                _mm_add_epi64(_mm_sad_epu8(_mm_and_si128(lo, ml), zero), _mm_sad_epu8(_mm_and_si128(hi, mh), zero))
            };
            // Red, green and all of them side by side in one word.
            let (r, g, all) = (sum(&masks[0]), sum(&masks[1]), sum(&masks[2]));
            let t = _mm_or_si128(r, _mm_or_si128(_mm_slli_epi64(g, 16), _mm_slli_epi64(all, 32)));
            let v = _mm_cvtsi128_si64(_mm_add_epi64(t, _mm_unpackhi_epi64(t, t))) as u64;
            let (r, g, all) = (v as u16, (v >> 16) as u16, (v >> 32) as u16);
            sums.copy_from_slice(&[r, g, all - r - g]);
            let e = a.add(3 * n);
            end_values.copy_from_slice(&[(*e as u16) << 2, (*e.add(1) as u16) << 2, (*e.add(2) as u16) << 2]);
        }
    }
}

/// Off x86-64 no run is summed here ([`SHORT_RUNS_BY_SIMD`]): `runs` is always empty.
#[cfg(not(target_arch = "x86_64"))]
fn short_runs_rgb(runs: &[(usize, usize)], _src: &[u8], _prev: Option<&[u8]>, _sums: &mut [u16], _end: &mut [u16]) {
    assert!(runs.is_empty(), "short_runs_rgb: no SIMD sums on this target (SHORT_RUNS_BY_SIMD)");
}

/// The column pass of [`Shrink`] over whole rows at once: rows are pushed top to bottom
/// and each output row is written to `out` as it is ended.
struct ShrinkRows {
    steps: Shrink,
    acc: Vec<u16>,
    k: usize,
    k_out: usize,
}

impl ShrinkRows {
    fn new(src_len: usize, dst_len: usize, row_len: usize) -> ShrinkRows {
        ShrinkRows { steps: Shrink::new(src_len, dst_len), acc: vec![0; row_len], k: 0, k_out: 0 }
    }

    fn push(&mut self, row: &[u8], out: &mut [u8]) {
        let cut = self.steps.cut[self.k];
        self.k += 1;
        if cut == 0 {
            for (a, &v) in self.acc.iter_mut().zip(row) {
                *a = a.wrapping_add(v as u16);
            }
            return;
        }
        let n = self.acc.len();
        let o = if self.k_out < self.steps.dst_len { Some(&mut out[self.k_out * n..][..n]) } else { None };
        self.steps.end(cut, row, &mut self.acc, o);
        self.k_out += 1;
    }
}

/// pygame's `filter_shrink_X_SSE` / `filter_shrink_Y_SSE` over `lines` lines of a
/// 4-channel buffer, from `src_len` to `dst_len` pixels along the lines (`along_x`: the
/// lines are rows; otherwise columns).
fn shrink(src: &[u8], src_len: usize, dst_len: usize, lines: usize, along_x: bool) -> Vec<u8> {
    let (width, height) = if along_x { (dst_len, lines) } else { (lines, dst_len) };
    let mut out = vec![0u8; width * height * 4];
    if along_x {
        let mut steps = ShrinkLine::<4>::new(src_len, dst_len);
        for (s, o) in src.chunks_exact(src_len * 4).zip(out.chunks_exact_mut(dst_len * 4)) {
            steps.line(s, None, o);
        }
    } else {
        let mut rows = ShrinkRows::new(src_len, dst_len, lines * 4);
        for row in src.chunks_exact(lines * 4) {
            rows.push(row, &mut out);
        }
    }
    out
}

/// `smoothscale` of an opaque RGB canvas to `width` x `height` pixels into `out` (RGB, row
/// by row), computing what [`Sprite::smoothscaled`] computes for the canvas as an opaque
/// sprite, without the alpha lane; `upside_down`: the canvas holds the picture upside
/// down (its last row is the picture's first). A shrink along both axes (CarRacing's
/// frames) runs row by row, each row shrunk and at once folded into the column sums.
pub fn smoothscale_rgb(c: &Canvas, upside_down: bool, width: usize, height: usize, out: &mut [u8]) {
    assert_eq!(out.len(), width * height * 3, "smoothscale_rgb: the output's size");
    if width == 0 || height == 0 {
        return;
    }
    if c.width == 0 || c.height == 0 {
        out.fill(0);
        return;
    }
    let lines = c.pixels.chunks_exact(c.width * 3);
    let lines: Box<dyn Iterator<Item = &[u8]>> = if upside_down { Box::new(lines.rev()) } else { Box::new(lines) };
    if !(width < c.width && height < c.height) {
        let mut rgba = Vec::with_capacity(c.width * c.height * 4);
        for p in lines.flat_map(|r| r.chunks_exact(3)) {
            rgba.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        let sprite = Sprite { width: c.width, height: c.height, rgba }.smoothscaled(width, height);
        for (o, p) in out.chunks_exact_mut(3).zip(sprite.rgba.chunks_exact(4)) {
            o.copy_from_slice(&p[..3]);
        }
        return;
    }
    let mut steps = ShrinkLine::<3>::new(c.width, width);
    let mut rows = ShrinkRows::new(c.height, height, width * 3);
    let mut line = vec![0u8; width * 3];
    let mut prev = None;
    for src in lines {
        // A row the same as the one before shrinks to the same line (and leaves the
        // buffers as they were).
        if prev != Some(src) {
            steps.line(src, prev, &mut line);
        }
        rows.push(&line, out);
        prev = Some(src);
    }
}

/// pygame's `filter_expand_X` / `filter_expand_Y` (bilinear, 16.16 fixed point).
fn expand(src: &[u8], src_len: usize, dst_len: usize, lines: usize, along_x: bool) -> Vec<u8> {
    let (width, height) = if along_x { (dst_len, lines) } else { (lines, dst_len) };
    let mut out = vec![0u8; width * height * 4];
    let src_width = if along_x { src_len } else { lines };
    let index = |line: usize, k: usize, w: usize| if along_x { (line * w + k) * 4 } else { (k * w + line) * 4 };
    for k in 0..dst_len {
        let i0 = k * (src_len - 1) / dst_len;
        let m1 = (0x10000 * ((k * (src_len - 1)) % dst_len) / dst_len) as u32;
        let m0 = 0x10000 - m1;
        let i1 = (i0 + 1).min(src_len - 1);
        for line in 0..lines {
            let (a, b) = (index(line, i0, src_width), index(line, i1, src_width));
            let o = index(line, k, width);
            for ch in 0..4 {
                out[o + ch] = ((src[a + ch] as u32 * m0 + src[b + ch] as u32 * m1) >> 16) as u8;
            }
        }
    }
    out
}

/// `surface.blit(sprite, (x, y))` onto an opaque surface, as pygame blends a 32-bit
/// picture with per-pixel alpha: each channel `d + (((s - d) * a + s) >> 8)`. Whatever
/// falls off the canvas is clipped.
pub fn blit(canvas: &mut Canvas, sprite: &Sprite, x: i64, y: i64) {
    let (cw, ch) = (canvas.width as i64, canvas.height as i64);
    let x0 = x.max(0);
    let y0 = y.max(0);
    let x1 = x.saturating_add(sprite.width as i64).min(cw);
    let y1 = y.saturating_add(sprite.height as i64).min(ch);
    for dy in y0..y1 {
        let sy = (dy - y) as usize;
        for dx in x0..x1 {
            let sx = (dx - x) as usize;
            let [r, g, b, a] = sprite.at(sx, sy);
            let i = (dy as usize * canvas.width + dx as usize) * 3;
            let d = &mut canvas.pixels[i..i + 3];
            let a = a as i32;
            for (dc, sc) in d.iter_mut().zip([r, g, b]) {
                let (s, dv) = (sc as i32, *dc as i32);
                *dc = ((((s - dv) * a + s) >> 8) + dv) as u8;
            }
        }
    }
}

/// Where the installed gymnasium package is, and the pictures read from it so far.
static ROOT: RwLock<Option<PathBuf>> = RwLock::new(None);
type Cache = HashMap<(String, usize, usize), Arc<Sprite>>;
static CACHE: Mutex<Option<Cache>> = Mutex::new(None);

/// Names the directory of the installed gymnasium package (the one holding `envs/`),
/// whose pictures the frames are drawn with. Pictures already read are forgotten.
pub fn set_asset_root(root: impl AsRef<Path>) {
    let mut guard = ROOT.write().unwrap_or_else(|e| e.into_inner());
    *guard = Some(root.as_ref().to_path_buf());
    drop(guard);
    *CACHE.lock().unwrap_or_else(|e| e.into_inner()) = None;
}

/// The directory named by [`set_asset_root`], if any.
pub fn asset_root() -> Option<PathBuf> {
    ROOT.read().unwrap_or_else(|e| e.into_inner()).clone()
}

fn cached(key: (String, usize, usize)) -> Option<Arc<Sprite>> {
    CACHE.lock().unwrap_or_else(|e| e.into_inner()).as_ref().and_then(|m| m.get(&key).cloned())
}

fn remember(key: (String, usize, usize), sprite: Sprite) -> Arc<Sprite> {
    let sprite = Arc::new(sprite);
    let mut guard = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    guard.get_or_insert_with(HashMap::new).insert(key, sprite.clone());
    sprite
}

/// Gymnasium's picture at `path` inside the gymnasium package (e.g.
/// `"envs/toy_text/img/agent.png"`), as `pygame.image.load` gives it.
pub fn asset(path: &str) -> Result<Arc<Sprite>, SpriteError> {
    let key = (path.to_string(), usize::MAX, usize::MAX);
    if let Some(s) = cached(key.clone()) {
        return Ok(s);
    }
    let root = asset_root().ok_or(SpriteError::NoRoot)?;
    let full = root.join(path);
    let shown = full.display().to_string();
    let bytes = std::fs::read(&full).map_err(|e| SpriteError::Read { path: shown.clone(), reason: e.to_string() })?;
    let sprite = Sprite::decode_png(&bytes).map_err(|reason| SpriteError::Decode { path: shown, reason })?;
    Ok(remember(key, sprite))
}

/// [`asset`] passed through `pygame.transform.scale` to `width` x `height` (kept too).
pub fn scaled_asset(path: &str, width: usize, height: usize) -> Result<Arc<Sprite>, SpriteError> {
    let key = (path.to_string(), width, height);
    if let Some(s) = cached(key.clone()) {
        return Ok(s);
    }
    let base = asset(path)?;
    if base.width == width && base.height == height {
        return Ok(base);
    }
    Ok(remember(key, base.scaled(width, height)))
}

/// The frame drawn instead of a scene whose pictures cannot be had: magenta, so that the
/// failure cannot pass for a picture (the error itself is raised by the bindings).
pub fn missing_picture_frame(width: usize, height: usize) -> Canvas {
    Canvas::filled(width, height, Rgb(255, 0, 255))
}

/// For the core's own tests: names the gymnasium package of the project's `.venv` (made
/// by `scripts/test` before `cargo test` runs) or of `FASTGYM_GYMNASIUM_DIR`, once.
/// False (with a note on stderr) when there is none, so that the tests needing
/// Gymnasium's pictures can say they did not run.
#[cfg(test)]
pub(crate) fn use_installed_gymnasium() -> bool {
    static FOUND: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FOUND.get_or_init(|| {
        let from_env = std::env::var_os("FASTGYM_GYMNASIUM_DIR").map(PathBuf::from);
        let venv_lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/lib");
        let from_venv = std::fs::read_dir(venv_lib).ok().and_then(|entries| {
            entries.flatten().map(|e| e.path().join("site-packages/gymnasium")).find(|p| p.join("envs").is_dir())
        });
        match from_env.or(from_venv) {
            Some(dir) => {
                set_asset_root(dir);
                true
            }
            None => {
                eprintln!("no gymnasium package found (.venv or FASTGYM_GYMNASIUM_DIR): frame tests skipped");
                false
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sprite(w: usize, h: usize) -> Sprite {
        let mut s = Sprite::new(w, h);
        for (i, p) in s.rgba.chunks_exact_mut(4).enumerate() {
            p.copy_from_slice(&[(i * 7) as u8, (i * 13) as u8, (i * 29) as u8, (i * 31) as u8]);
        }
        s
    }

    #[test]
    fn same_size_scale_is_a_copy_and_doubling_repeats_pixels() {
        let s = sprite(5, 3);
        assert_eq!(s.scaled(5, 3), s);
        let d = s.scaled(10, 6);
        for y in 0..6 {
            for x in 0..10 {
                assert_eq!(d.at(x, y), s.at(x / 2, y / 2));
            }
        }
        assert_eq!(s.scaled(0, 4).rgba.len(), 0);
    }

    #[test]
    fn flips_reverse_rows_and_columns() {
        let s = sprite(4, 3);
        let f = s.flipped(true, true);
        assert_eq!(f.at(0, 0), s.at(3, 2));
        assert_eq!(f.flipped(true, true), s);
        assert_eq!(s.flipped(false, false), s);
    }

    #[test]
    fn smoothscale_of_a_flat_picture_stays_flat() {
        let mut s = Sprite::new(329, 312);
        for p in s.rgba.chunks_exact_mut(4) {
            p.copy_from_slice(&[200, 100, 50, 255]);
        }
        let t = s.smoothscaled(57, 57);
        assert_eq!((t.width, t.height), (57, 57));
        // Area averaging in 2^-14 fixed point loses at most a grey level or two.
        assert!(t.rgba.chunks_exact(4).all(|p| (p[0] as i32 - 200).abs() <= 2 && p[3] >= 253));
    }

    #[test]
    fn smoothscale_of_a_canvas_is_that_of_the_opaque_sprite_either_way_up() {
        let mut c = Canvas::new(203, 171);
        for (i, p) in c.pixels.iter_mut().enumerate() {
            *p = (i.wrapping_mul(2_654_435_761) >> 13) as u8;
        }
        let rgba: Vec<u8> = c.pixels.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        let sprite = Sprite { width: c.width, height: c.height, rgba };
        let mut flipped = c.clone();
        flipped.flip_vertical();
        for (w, h) in [(96, 96), (31, 170), (203, 50), (250, 80), (7, 300)] {
            let want: Vec<u8> =
                sprite.smoothscaled(w, h).rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            let mut out = vec![1u8; w * h * 3];
            smoothscale_rgb(&c, false, w, h, &mut out);
            assert_eq!(out, want, "{w}x{h}");
            out.fill(1);
            smoothscale_rgb(&flipped, true, w, h, &mut out);
            assert_eq!(out, want, "{w}x{h} upside down");
        }
    }

    #[test]
    fn short_runs_are_given_to_the_simd_sums_only_where_they_exist() {
        // CarRacing's rows (1000 pixels to 96): runs of 10 or 11 pixels, the short ones first.
        let rgb = ShrinkLine::<3>::new(1000, 96);
        assert_eq!(!rgb.short.is_empty(), SHORT_RUNS_BY_SIMD);
        assert!(rgb.short.iter().all(|&(b, n)| n <= 10 && b + 33 <= 3000));
        assert!(ShrinkLine::<4>::new(1000, 96).short.is_empty());
    }

    #[test]
    fn blit_blends_by_alpha_and_clips() {
        let mut c = Canvas::filled(3, 2, Rgb(100, 100, 100));
        let mut s = Sprite::new(2, 2);
        s.rgba.copy_from_slice(&[255, 0, 0, 255, 255, 0, 0, 0, 0, 0, 255, 128, 9, 9, 9, 255]);
        blit(&mut c, &s, 2, 0);
        assert_eq!(c.pixel(2, 0), Some(Rgb(255, 0, 0)));
        assert_eq!(c.pixel(2, 1), Some(Rgb(50, 50, 178)));
        blit(&mut c, &s, -1, -1);
        assert_eq!(c.pixel(0, 0), Some(Rgb(9, 9, 9)));
        blit(&mut c, &s, i64::MAX, i64::MIN);
    }

    #[test]
    fn gymnasiums_pictures_decode_to_their_sizes() {
        if !use_installed_gymnasium() {
            return;
        }
        let agent = asset("envs/toy_text/img/agent.png").unwrap();
        assert_eq!((agent.width, agent.height, agent.rgba.len()), (40, 36, 40 * 36 * 4));
        // Transparent round the figure, opaque in it.
        assert_eq!(agent.at(0, 0)[3], 0);
        assert!(agent.rgba.chunks_exact(4).any(|p| p[3] == 255));
        assert!(Arc::ptr_eq(&agent, &asset("envs/toy_text/img/agent.png").unwrap()));
        let small = scaled_asset("envs/toy_text/img/agent.png", 20, 18).unwrap();
        assert_eq!(*small, agent.scaled(20, 18));
        match asset("envs/toy_text/img/no_such_picture.png") {
            Err(SpriteError::Read { path, .. }) => assert!(path.ends_with("no_such_picture.png")),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn decoding_rejects_what_is_not_a_png() {
        assert!(Sprite::decode_png(b"not a png").is_err());
        assert!(Sprite::decode_png(&[]).is_err());
    }
}
