"""Fitting ``c + A sin(2 pi f t + phi)`` to a window of samples, with the frequency found online.

The frequency comes from the peak of a zero-padded, Hann-windowed FFT of the window inside
``[f_min, f_max]``, refined by a bounded 1-D search (Brent's method, compiled) on the residual sum of squares of the
linear least-squares fit of ``c + a sin(w t) + b cos(w t)`` — so it is not locked to FFT bins.
Offset, amplitude ``sqrt(a² + b²)`` and phase ``atan2(b, a)`` come from that linear fit. The
periodic part is kept only when it is significant: the F statistic of the three extra parameters
against an offset-only fit must reach ``min_f_statistic`` (white noise alone, searched over all
frequencies of a 10 s window, stays below about 10).
"""

from __future__ import annotations

from dataclasses import dataclass

import functools
import math

import numpy as np
from numba import njit

from drake_a1._jit import nested_kernel

# Fewer samples than this give an offset-only fit.
MIN_SAMPLES = 8


@dataclass(frozen=True)
class SinusoidFit:
    """``offset + amplitude sin(2 pi frequency t + phase)``; amplitude 0 when not significant."""

    offset: float
    amplitude: float = 0.0
    frequency: float = 0.0  # Hz
    phase: float = 0.0  # rad, at t = 0
    f_statistic: float = 0.0

    def __call__(self, times: np.ndarray) -> np.ndarray:
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(times) + self.phase)

    def as_array(self) -> np.ndarray:
        return np.array([self.offset, self.amplitude, self.frequency, self.phase])


# With uniformly spaced samples the sines and cosines of a trial frequency come from the angle-
# addition recurrence, re-anchored on the exact value every this many samples (the recurrence's
# rounding stays below 1e-14 there).
_ANCHOR_EVERY = 32


@njit(cache=True)
def _linear_fit(tau: np.ndarray, y: np.ndarray, omega: float, step: float = 0.0) -> tuple[np.ndarray, float]:
    """Coefficients [c, a, b] of c + a sin(w tau) + b cos(w tau) and the residual sum of squares,
    from the 3 × 3 normal equations solved in closed form (cheap inside a 1-D search).

    `step` > 0 says the samples are uniformly spaced by it (see `uniform_step`): then only every
    `_ANCHOR_EVERY`-th sine and cosine is computed, the others by rotating by ``w·step``.
    """
    n = float(len(tau))
    s1 = c1 = ss = cc = sc = r0 = r1 = r2 = yy = 0.0
    rotate_sin, rotate_cos = math.sin(omega * step), math.cos(omega * step)
    sin = cos = 0.0
    for i in range(len(tau)):
        if step <= 0.0 or i % _ANCHOR_EVERY == 0:
            sin, cos = math.sin(omega * tau[i]), math.cos(omega * tau[i])
        else:
            sin, cos = sin * rotate_cos + cos * rotate_sin, cos * rotate_cos - sin * rotate_sin
        s1 += sin
        c1 += cos
        ss += sin * sin
        cc += cos * cos
        sc += sin * cos
        r0 += y[i]
        r1 += y[i] * sin
        r2 += y[i] * cos
        yy += y[i] * y[i]
    # Cramer's rule on [[n, s1, c1], [s1, ss, sc], [c1, sc, cc]] [c, a, b] = [r0, r1, r2].
    m00, m01, m02 = ss * cc - sc * sc, c1 * sc - s1 * cc, s1 * sc - c1 * ss
    det = n * m00 + s1 * m01 + c1 * m02
    coefficients = np.zeros(3)
    if abs(det) < 1e-12 * max(n, 1.0) ** 3:
        # The sinusoid's columns are (near) collinear with the offset's (a frequency near 0 for the
        # window): the least-squares fit is the offset alone, with no sinusoid (F statistic 0).
        coefficients[0] = r0 / n
    else:
        m11, m12, m22 = n * cc - c1 * c1, c1 * s1 - n * sc, n * ss - s1 * s1
        coefficients[0] = (m00 * r0 + m01 * r1 + m02 * r2) / det
        coefficients[1] = (m01 * r0 + m11 * r1 + m12 * r2) / det
        coefficients[2] = (m02 * r0 + m12 * r1 + m22 * r2) / det
    rss = max(yy - (coefficients[0] * r0 + coefficients[1] * r1 + coefficients[2] * r2), 0.0)
    return coefficients, rss


@nested_kernel
def _refine_frequency(tau: np.ndarray, y: np.ndarray, low: float, high: float, xatol: float, step: float = 0.0,
                      max_iterations: int = 100) -> float:
    """The frequency in [low, high] (Hz) of the least residual of `_linear_fit` (`step` as there):
    Brent's bounded minimisation (golden-section steps, parabolic ones where the parabola is trusted)."""
    golden = 0.5 * (3.0 - math.sqrt(5.0))
    sqrt_eps = math.sqrt(2.2e-16)
    a, b = low, high
    x = w = v = a + golden * (b - a)
    fx = _linear_fit(tau, y, 2 * math.pi * x, step)[1]
    fw = fv = fx
    d = e = 0.0
    for _ in range(max_iterations):
        middle = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - middle) <= tol2 - 0.5 * (b - a):
            break
        golden_step = True
        if abs(e) > tol1:
            # The parabola through (x, fx), (w, fw), (v, fv); its vertex at x + p / q.
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            e_previous, e = e, d
            if abs(p) < abs(0.5 * q * e_previous) and q * (a - x) < p < q * (b - x):
                d = p / q
                if (x + d - a) < tol2 or (b - x - d) < tol2:
                    d = tol1 if x < middle else -tol1
                golden_step = False
        if golden_step:
            e = (b - x) if x < middle else (a - x)
            d = golden * e
        u = x + (d if abs(d) >= tol1 else (tol1 if d > 0.0 else -tol1))
        fu = _linear_fit(tau, y, 2 * math.pi * u, step)[1]
        if fu <= fx:
            if u < x:
                b = x
            else:
                a = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x


def _median_interval(times: np.ndarray) -> float:
    """The median spacing of the sample times (robust to a gap left by a dropped sample): `np.median`'s
    value (the middle spacing, or the mean of the two middle ones), without its checks, for finite
    times (as `_finite_fits` has them)."""
    spacings = np.diff(times)
    middle = len(spacings) // 2
    if len(spacings) % 2:
        return float(np.partition(spacings, middle)[middle])
    ordered = np.partition(spacings, (middle - 1, middle))
    return float((ordered[middle - 1] + ordered[middle]) / 2)


@njit(cache=True)
def uniform_step(tau: np.ndarray) -> float:
    """The spacing of `tau` if every sample sits within 1e-9 of a spacing of the uniform grid from
    the first to the last, else 0 (a gap, e.g. left by a dropped sample)."""
    n = len(tau)
    if n < 2:
        return 0.0
    step = (tau[n - 1] - tau[0]) / (n - 1)
    if not step > 0.0:
        return 0.0
    for i in range(n):
        if abs(tau[i] - (tau[0] + i * step)) > 1e-9 * step:
            return 0.0
    return step


@functools.lru_cache(maxsize=8)
def _hann(n: int) -> np.ndarray:
    return np.hanning(n)


@nested_kernel
def _f_statistic(rss_offset: float, rss: float, n: int) -> float:
    """F statistic of the three sinusoid parameters against an offset-only fit."""
    return ((rss_offset - rss) / 3.0) / max(rss / max(n - 4, 1), 1e-300)


def offset_only(samples: np.ndarray) -> SinusoidFit:
    return SinusoidFit(offset=float(np.mean(samples)) if len(samples) else 0.0)


@njit(cache=True)
def _window_statistics(samples: np.ndarray) -> tuple[float, np.ndarray, float, float]:
    """Mean, the centred samples, their sum of squares and the scale max(1, max |y|)."""
    n = len(samples)
    mean = 0.0
    scale = 1.0
    for i in range(n):
        mean += samples[i]
        scale = max(scale, abs(samples[i]))
    mean /= n
    centred = np.empty(n)
    total = 0.0
    for i in range(n):
        centred[i] = samples[i] - mean
        total += centred[i] * centred[i]
    return mean, centred, total, scale


@njit(cache=True)
def _band_peak(spectrum: np.ndarray, length: int, dt: float, f_min: float, f_max: float) -> float:
    """The frequency of the largest bin of an rfft of `length` points at spacing `dt` within
    [f_min, f_max] (the first of equal ones), or −1 if no bin is in the band."""
    peak, best = -1.0, -1.0
    for k in range(len(spectrum)):
        frequency = k / (length * dt)
        if f_min <= frequency <= f_max and spectrum[k] > best:
            peak, best = frequency, spectrum[k]
    return peak


@nested_kernel
def _significance(tau: np.ndarray, samples: np.ndarray, rss_offset: float, coefficients: np.ndarray, rss: float,
                  omega: float, block: int) -> float:
    """The F statistic of the fit ``c + a sin(w tau) + b cos(w tau)`` (`coefficients` [c, a, b],
    residual `rss`) against the offset alone: of the samples themselves for `block` ≤ 1; else the
    larger of that and the F statistic of their means over consecutive blocks of `block` samples,
    counted back from the newest (the oldest left over are dropped), fit and data averaged alike
    (none for fewer than MIN_SAMPLES blocks). The samples' test is the more sensitive where the
    rest is white; the blocks' where it lies far above the band."""
    n = len(samples)
    f_samples = _f_statistic(rss_offset, rss, n)
    count = n // block if block > 1 else 0
    if count < MIN_SAMPLES:
        return f_samples
    start = n - count * block
    means = np.empty(count)
    fitted = np.empty(count)
    for j in range(count):
        data = model = 0.0
        for i in range(start + j * block, start + (j + 1) * block):
            data += samples[i]
            model += coefficients[1] * math.sin(omega * tau[i]) + coefficients[2] * math.cos(omega * tau[i])
        means[j] = data / block
        fitted[j] = coefficients[0] + model / block
    mean = means.mean()
    block_rss_offset = block_rss = 0.0
    for j in range(count):
        block_rss_offset += (means[j] - mean) ** 2
        block_rss += (means[j] - fitted[j]) ** 2
    return max(f_samples, _f_statistic(block_rss_offset, block_rss, count))


@njit(cache=True)
def _refined_fit(times: np.ndarray, samples: np.ndarray, rss_offset: float, peak: float, dt: float, f_min: float,
                 f_max: float, min_f_statistic: float, block: int) -> np.ndarray:
    """From the FFT peak: [offset, amplitude, frequency, phase, F statistic, significant (0/1)];
    the F statistic of the samples' means over blocks of `block` (`_significance`)."""
    n = len(samples)
    result = np.zeros(6)
    # Times are taken from the window's end so that the fit is well conditioned.
    t_ref = times[n - 1]
    tau = np.empty(n)
    for i in range(n):
        tau[i] = times[i] - t_ref
    step = uniform_step(tau)
    # A peak far from significant is not worth refining: refinement within a bin of a zero-padded
    # peak lowers the residual only a little.
    peak_coefficients, peak_rss = _linear_fit(tau, samples, 2 * math.pi * peak, step)
    peak_f_statistic = _significance(tau, samples, rss_offset, peak_coefficients, peak_rss, 2 * math.pi * peak, block)
    if peak_f_statistic < 0.5 * min_f_statistic:
        result[4] = peak_f_statistic
        return result
    # Refined: Brent's bounded search on the least-squares residual within one natural bin.
    width = 1.0 / (n * dt)
    low, high = max(f_min, peak - width), min(f_max, peak + width)
    frequency = _refine_frequency(tau, samples, low, high, 1e-5 * max(peak, 1e-3), step) if high > low else peak
    omega = 2 * math.pi * frequency
    coefficients, rss = _linear_fit(tau, samples, omega, step)
    f_statistic = _significance(tau, samples, rss_offset, coefficients, rss, omega, block)
    if not (math.isfinite(f_statistic) and f_statistic >= min_f_statistic):
        result[4] = f_statistic if math.isfinite(f_statistic) else 0.0
        return result
    a, b = coefficients[1], coefficients[2]
    # a sin(w tau) + b cos(w tau) = A sin(w tau + p), and w tau = w t − w t_ref; p wrapped to (−pi, pi].
    phase = math.atan2(b, a) - omega * t_ref
    phase = math.atan2(math.sin(phase), math.cos(phase))
    result[0], result[1], result[2], result[3] = coefficients[0], math.hypot(a, b), frequency, phase
    result[4], result[5] = f_statistic, 1.0
    return result


def in_band_block(f_max: float, dt: float) -> int:
    """Samples per block of the in-band F test: the most that span a third of the shortest period
    searched, ``1 / (3 f_max)`` (at least 1). Means over such blocks keep a sinusoid of the band
    (``f_max``'s amplitude by 0.83 at most) and cancel what lies far above it: white noise on a
    measured velocity, differenced by the residual of eq. 10, largely cancels in a block's sum,
    and the gait's stride harmonics are attenuated; the residual's variance then no longer hides an
    in-band sinusoid the way the samples' own variance does."""
    if not (f_max > 0 and dt > 0):
        return 1
    return max(1, int(math.floor(1.0 / (3.0 * f_max * dt) + 1e-9)))


def fit_sinusoid(times: np.ndarray, samples: np.ndarray, f_min: float, f_max: float,
                 min_f_statistic: float = 25.0, zero_padding: int = 4) -> SinusoidFit:
    """Fits offset plus one sinusoid to uniformly sampled `samples` at `times` (s).

    Always returns finite numbers: an offset-only fit (the mean) for short, constant or
    non-periodic windows, and 0 for an empty one. Compiled but for the FFT.
    """
    samples = np.asarray(samples, dtype=float)
    return fit_sinusoids(times, samples.reshape(-1, 1), f_min, f_max, min_f_statistic, zero_padding)[0]


def fit_sinusoids(times: np.ndarray, samples: np.ndarray, f_min: float, f_max: float,
                  min_f_statistic: float | np.ndarray = 25.0, zero_padding: int = 4,
                  significance_block: int | np.ndarray = 1) -> list[SinusoidFit]:
    """`fit_sinusoid` of each column of `samples` (n, k) at the same `times` (n,): the same fits,
    with the checks of the window and the FFT call shared by the columns (the regressor's axes).
    `min_f_statistic`: one threshold, or one per column. A column with a non-finite sample drops
    it, as `fit_sinusoid` does, on its own. `significance_block` (one, or one per column) > 1: the
    F statistic is also taken of the means over blocks of this many samples (`_significance`,
    `in_band_block`); the fit itself is of every sample."""
    times = np.asarray(times, dtype=float)
    samples = np.asarray(samples, dtype=float)
    if samples.ndim != 2 or samples.shape[0] != times.shape[0]:
        raise ValueError(f"samples {samples.shape} must be (n, k) for {times.shape[0]} times")
    columns = np.ascontiguousarray(samples.T)
    thresholds = _per_column(np.asarray(min_f_statistic, dtype=float), columns.shape[0])
    blocks = _per_column(np.asarray(significance_block, dtype=np.int64), columns.shape[0])
    finite_times = np.isfinite(times)
    if finite_times.all() and np.isfinite(columns).all():
        return _finite_fits(times, columns, f_min, f_max, thresholds, zero_padding, blocks)
    fits = []
    for column, threshold, block in zip(columns, thresholds, blocks):
        finite = finite_times & np.isfinite(column)
        fits += _finite_fits(times[finite], column[finite].reshape(1, -1), f_min, f_max, threshold[None],
                             zero_padding, block[None])
    return fits


def _per_column(values: np.ndarray, columns: int) -> np.ndarray:
    """`values` broadcast to one per column (as they are, when they already are one per column)."""
    return values if values.shape == (columns,) else np.broadcast_to(values, (columns,))


def _finite_fits(times: np.ndarray, columns: np.ndarray, f_min: float, f_max: float, thresholds: np.ndarray,
                 zero_padding: int, blocks: np.ndarray) -> list[SinusoidFit]:
    """The fits of the rows of `columns` (k, n), all finite, at `times` (n,); `thresholds` (k,) the
    F statistic each row's sinusoid must reach, on blocks of `blocks` (k,) samples too."""
    n = columns.shape[1]
    if n < MIN_SAMPLES:
        return [offset_only(column) for column in columns]
    fits: list[SinusoidFit | None] = []
    periodic = []  # (row, mean, centred samples, offset-only residual) of the rows that go on to the FFT
    dt = _median_interval(times)
    for row, column in enumerate(columns):
        mean, centred, rss_offset, scale = _window_statistics(column)
        if rss_offset <= (1e-12 * scale) ** 2 * n or not dt > 0:
            fits.append(SinusoidFit(offset=mean))
        else:
            fits.append(None)
            periodic.append((row, mean, centred, rss_offset))
    if not periodic:
        return fits
    # Coarse frequency: the FFT peak in the band, one transform per row in a single call.
    length = zero_padding * n
    spectra = np.abs(np.fft.rfft(np.stack([centred for _, _, centred, _ in periodic]) * _hann(n), length, axis=1))
    for (row, mean, _, rss_offset), spectrum in zip(periodic, spectra):
        peak = _band_peak(spectrum, length, dt, f_min, f_max)
        if peak < 0.0:
            fits[row] = SinusoidFit(offset=mean)
            continue
        offset, amplitude, frequency, phase, f_statistic, significant = _refined_fit(
            times, columns[row], rss_offset, peak, dt, f_min, f_max, float(thresholds[row]), int(blocks[row]))
        if not significant:
            fits[row] = SinusoidFit(offset=mean, f_statistic=float(f_statistic))
        else:
            fits[row] = SinusoidFit(offset=float(offset), amplitude=float(amplitude), frequency=float(frequency),
                                    phase=float(phase), f_statistic=float(f_statistic))
    return fits
