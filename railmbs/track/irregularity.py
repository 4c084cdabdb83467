"""Track irregularities: lateral alignment, vertical level and cross-level of the track centre line
as functions of the route position s (m).

A :class:`TrackIrregularity` holds samples at spacing ``ds`` (m) over one period ``length`` (m)
and repeats; it fades in over ``fade_in`` (m) after ``start`` (m) so that a run starts on the
design track. Alignment and level move both rails together, cross-level rotates the track about
its centre line (rad, positive lifting the left rail); gauge variation is not modelled (a rigid
pair of rails). The wheel-rail elements read it at each wheelset's own position s_ref + x_w, so
the axles see the same irregularity one after the other (time delay (x_1 - x_2) / V).

Generators:

* :func:`sinusoidal`: amplitude (m) and wavelength (m) per direction;
* :func:`from_psd`: a stationary Gaussian sample of a one-sided spectral density S(Omega)
  (m^2 / (rad/m), Omega = 2 pi / wavelength in rad/m, variance = integral of S over Omega > 0)
  by the spectral representation sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k s + phase_k) with
  seeded uniform phases, between ``wavelength_min`` and ``wavelength_max``.

Spectra (one-sided in Omega, as published; constants below):

* :func:`fra_spectrum`: the US FRA track classes 1-6 (Hamid & Yang, as tabulated in Garg &
  Dukkipati, *Dynamics of Railway Vehicle Systems*, 1984, ch. 5):
  alignment S = k A_a Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)), level the same with A_v,
  cross-level S = 4 k A_v Omega_c^2 / ((Omega^2 + Omega_c^2)(Omega^2 + Omega_s^2)) / b^2 (converted
  from the rail-height difference over the cant base b to an angle), k = 0.25, Omega_c =
  0.8245 rad/m; A in cm^2 rad/m (converted to m^2 rad/m here);
* :func:`erri_spectrum`: the ERRI B176 (ORE) low and high disturbance spectra used for European
  high-speed lines: S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2)) for alignment
  (A_a) and level (A_v), cross-level (A_v / b^2) Omega_c^2 Omega^2 / ((Omega^2 + Omega_r^2)
  (Omega^2 + Omega_c^2)(Omega^2 + Omega_s^2)), Omega_c = 0.8246, Omega_r = 0.0206, Omega_s = 0.4380 rad/m,
  b = 0.75 m; low A_a = 2.119e-7, A_v = 4.032e-7; high A_a = 6.125e-7, A_v = 1.080e-6 (m rad).

The constants are those of the cited tables as commonly reproduced; the generator is tested
against the formulas implemented here (the spectrum of a generated sample).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

DIRECTIONS = ("lateral", "vertical", "cross_level")

#: FRA classes: A_v, A_a (cm^2 rad/m), Omega_s (rad/m)
FRA_CLASSES = {1: (1.2107, 3.3634, 0.6046), 2: (1.0181, 1.2107, 0.9308), 3: (0.6816, 0.4128, 0.8520),
               4: (0.5376, 0.3027, 1.1312), 5: (0.2095, 0.0762, 0.8209), 6: (0.0339, 0.0339, 0.4380)}
FRA_OMEGA_C = 0.8245  # rad/m
FRA_K = 0.25
#: ERRI B176 levels: A_a, A_v (m rad)
ERRI_LEVELS = {"low": (2.119e-7, 4.032e-7), "high": (6.125e-7, 1.080e-6)}
ERRI_OMEGA_C, ERRI_OMEGA_R, ERRI_OMEGA_S, ERRI_B = 0.8246, 0.0206, 0.4380, 0.75


class IrregularityError(ValueError):
    """Invalid irregularity input; the message names the parameter and its unit."""


#: the most samples an irregularity may have per direction (8e7 bytes each): beyond, an error
MAX_SAMPLES = 10_000_000


def _samples(n: float, what: str) -> None:
    if not n <= MAX_SAMPLES:
        raise IrregularityError(f"{what} gives {n:.3g} samples, more than {MAX_SAMPLES:.0e}: use a shorter "
                                "length or a larger ds")


def _positive(name: str, value: float, unit: str) -> float:
    if not (math.isfinite(value) and value > 0):
        raise IrregularityError(f"{name} must be positive ({unit}), got {value}")
    return float(value)


@dataclass(frozen=True)
class TrackIrregularity:
    """Samples of ``lateral`` (m), ``vertical`` (m) and ``cross_level`` (rad) at s = i ds over one
    period (``ds`` m); see the module docstring for ``start`` and ``fade_in`` (m)."""

    ds: float
    lateral: tuple
    vertical: tuple
    cross_level: tuple
    start: float = 0.0
    fade_in: float = 10.0
    description: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        _positive("ds", self.ds, "m")
        n = {len(self.lateral), len(self.vertical), len(self.cross_level)}
        if len(n) != 1 or n.pop() < 4:
            raise IrregularityError("lateral, vertical and cross_level need the same number (>= 4) of samples")
        for d in DIRECTIONS:
            a = np.asarray(getattr(self, d), float)
            if not np.all(np.isfinite(a)):
                raise IrregularityError(f"{d} irregularity has non-finite samples")
            object.__setattr__(self, d, tuple(float(x) for x in a))
        if self.fade_in < 0:
            raise IrregularityError(f"fade_in must be zero or positive (m), got {self.fade_in}")

    @property
    def length(self) -> float:
        """Period (m)."""
        return self.ds * len(self.lateral)

    def arrays(self) -> dict:
        return {d: np.asarray(getattr(self, d)) for d in DIRECTIONS}

    def sampler(self) -> IrregularitySampler:
        return IrregularitySampler(self)

    def __call__(self, s) -> dict:
        """Irregularity at positions s (m, array): each direction and its first s-derivative
        (``d_lateral`` etc., 1/m-scaled) and ``dd_lateral`` (1/m, the alignment's curvature)."""
        f = self.sampler()
        rows = [f(float(x)) for x in np.atleast_1d(s)]
        keys = ("lateral", "vertical", "cross_level", "d_lateral", "d_vertical", "d_cross_level", "dd_lateral")
        return {k: np.array([r[i] for r in rows]) for i, k in enumerate(keys)}


class IrregularitySampler:
    """Fast scalar evaluation (pure Python floats; it runs inside contact user functions):
    ``f(s)`` -> (y, z, phi, y', z', phi', y'') at route position s (m), with the fade-in."""

    def __init__(self, irr: TrackIrregularity):
        a = irr.arrays()
        n = len(irr.lateral)
        ds = irr.ds
        roll = {k: (np.roll(v, -1) - np.roll(v, 1)) / (2 * ds) for k, v in a.items()}
        curv = (np.roll(a["lateral"], -1) - 2 * a["lateral"] + np.roll(a["lateral"], 1)) / ds**2
        self._cols = [list(a["lateral"]), list(a["vertical"]), list(a["cross_level"]), list(roll["lateral"]),
                      list(roll["vertical"]), list(roll["cross_level"]), list(curv)]
        self._n, self._inv, self._start, self._fade = n, 1.0 / ds, irr.start, irr.fade_in

    def __call__(self, s: float):
        u = s - self._start
        if u <= 0.0:
            return (0.0,) * 7
        x = u * self._inv
        i = int(x)
        w = x - i
        i %= self._n
        j = (i + 1) % self._n
        vals = [c[i] + w * (c[j] - c[i]) for c in self._cols]
        if u < self._fade:  # smooth fade-in: g = (1 - cos(pi u / L)) / 2
            g = 0.5 * (1.0 - math.cos(math.pi * u / self._fade))
            dg = 0.5 * math.pi / self._fade * math.sin(math.pi * u / self._fade)
            ddg = 0.5 * (math.pi / self._fade) ** 2 * math.cos(math.pi * u / self._fade)
            y, z, p, dy, dz, dp, ddy = vals
            vals = [g * y, g * z, g * p, g * dy + dg * y, g * dz + dg * z, g * dp + dg * p,
                    g * ddy + 2 * dg * dy + ddg * y]
        return tuple(vals)


def sinusoidal(lateral: float = 0.0, vertical: float = 0.0, cross_level: float = 0.0, wavelength: float = 20.0,
               ds: float = 0.05, start: float = 0.0, fade_in: float = 0.0, phase: float = 0.0) -> TrackIrregularity:
    """Sinusoids of amplitudes ``lateral``, ``vertical`` (m) and ``cross_level`` (rad) and one
    ``wavelength`` (m): a sin(2 pi (s - start) / wavelength + phase)."""
    _positive("wavelength", wavelength, "m")
    _positive("ds", ds, "m")
    _samples(wavelength / ds, f"wavelength / ds = {wavelength:g} m / {ds:g} m")
    n = max(8, int(round(wavelength / ds)))
    h = wavelength / n
    s = h * np.arange(n)
    w = np.sin(2 * math.pi * s / wavelength + phase)
    return TrackIrregularity(h, tuple(lateral * w), tuple(vertical * w), tuple(cross_level * w), start, fade_in,
                             f"sinusoid {wavelength:g} m: lateral {lateral:g} m, vertical {vertical:g} m, "
                             f"cross-level {cross_level:g} rad")


def fra_spectrum(track_class: int, direction: str, cant_base: float = 1.5) -> Callable[[np.ndarray], np.ndarray]:
    """One-sided S(Omega) of FRA track class 1-6 (m^2/(rad/m); rad^2/(rad/m) for cross-level,
    the rail-height difference over ``cant_base`` m)."""
    if track_class not in FRA_CLASSES:
        raise IrregularityError(f"FRA track class must be 1-6, got {track_class!r}")
    if direction not in DIRECTIONS:
        raise IrregularityError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    Av, Aa, Os = FRA_CLASSES[track_class]
    Av, Aa, Oc = Av * 1e-4, Aa * 1e-4, FRA_OMEGA_C

    def S(omega):
        o2 = np.asarray(omega, float) ** 2
        if direction == "lateral":
            return FRA_K * Aa * Oc**2 / (o2 * (o2 + Oc**2))
        if direction == "vertical":
            return FRA_K * Av * Oc**2 / (o2 * (o2 + Oc**2))
        return 4 * FRA_K * Av * Oc**2 / ((o2 + Oc**2) * (o2 + Os**2)) / cant_base**2

    return S


def erri_spectrum(level: str, direction: str) -> Callable[[np.ndarray], np.ndarray]:
    """One-sided S(Omega) of the ERRI B176 ``"low"`` or ``"high"`` spectrum (m^2/(rad/m);
    rad^2/(rad/m) for cross-level)."""
    if level not in ERRI_LEVELS:
        raise IrregularityError(f"ERRI level must be 'low' or 'high', got {level!r}")
    if direction not in DIRECTIONS:
        raise IrregularityError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    Aa, Av = ERRI_LEVELS[level]
    Oc, Or, Os, b = ERRI_OMEGA_C, ERRI_OMEGA_R, ERRI_OMEGA_S, ERRI_B

    def S(omega):
        o2 = np.asarray(omega, float) ** 2
        base = Oc**2 / ((o2 + Or**2) * (o2 + Oc**2))
        if direction == "lateral":
            return Aa * base
        if direction == "vertical":
            return Av * base
        return Av / b**2 * base * o2 / (o2 + Os**2)

    return S


def spectral_sample(spectrum: Callable, length: float, ds: float, seed: int, wavelength_min: float,
                    wavelength_max: float) -> np.ndarray:
    """One periodic sample (m or rad) at s = i ds over ``length`` (m) of the one-sided spectrum."""
    n = int(round(length / ds))
    L = n * ds
    k = np.arange(1, n // 2)
    omega = 2 * math.pi * k / L
    band = (omega >= 2 * math.pi / wavelength_max) & (omega <= 2 * math.pi / wavelength_min)
    amp = np.zeros(n // 2 + 1, complex)
    phases = np.random.default_rng(seed).uniform(0.0, 2 * math.pi, k.size)
    a = np.sqrt(2 * spectrum(omega) * (2 * math.pi / L)) * band
    # y(s_j) = sum_k a_k cos(omega_k s_j + phase_k) via the inverse real FFT
    amp[1:n // 2] = 0.5 * n * a * np.exp(1j * phases)
    return np.fft.irfft(amp, n)


def from_psd(lateral: Callable | None = None, vertical: Callable | None = None, cross_level: Callable | None = None,
             length: float = 2000.0, ds: float = 0.1, seed: int = 0, wavelength_min: float = 3.0,
             wavelength_max: float = 150.0, start: float = 0.0, fade_in: float = 10.0,
             description: str = "") -> TrackIrregularity:
    """A reproducible sample of the given one-sided spectra (callables of Omega in rad/m, e.g.
    :func:`fra_spectrum`), over one period ``length`` (m) at spacing ``ds`` (m), between the
    wavelengths ``wavelength_min`` and ``wavelength_max`` (m; default 3-150 m, the D1-D3 bands
    of EN 13848); each direction has its own seed (``seed``, ``seed + 1``, ``seed + 2``)."""
    _positive("length", length, "m")
    _positive("ds", ds, "m")
    _positive("wavelength_min", wavelength_min, "m")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise IrregularityError(f"seed must be a whole number >= 0 (the random generator's seed), got {seed!r}")
    if not wavelength_max > wavelength_min:
        raise IrregularityError(f"wavelength_max = {wavelength_max} m must exceed wavelength_min = {wavelength_min} m")
    if wavelength_min < 4 * ds:
        raise IrregularityError(f"wavelength_min = {wavelength_min} m needs ds <= wavelength_min / 4 = "
                                f"{wavelength_min / 4:g} m (got ds = {ds} m)")
    if wavelength_max > length / 2:
        raise IrregularityError(f"length = {length} m must be at least twice wavelength_max = {wavelength_max} m")
    _samples(length / ds, f"length / ds = {length:g} m / {ds:g} m")
    n = int(round(length / ds))
    cols = []
    for i, spec in enumerate((lateral, vertical, cross_level)):
        cols.append(np.zeros(n) if spec is None else
                    spectral_sample(spec, length, ds, seed + i, wavelength_min, wavelength_max))
    return TrackIrregularity(length / n, *map(tuple, cols), start=start, fade_in=fade_in,
                             description=description or f"PSD sample, seed {seed}, {wavelength_min:g}-"
                                                        f"{wavelength_max:g} m")


def parse_irregularity(text: str) -> TrackIrregularity:
    """An irregularity from a command-line description (lengths in m, angles in rad):

    * ``sin:lateral=0.001,wavelength=20[,vertical=..,cross_level=..,start=..,fade_in=..]``;
    * ``fra:class=5[,seed=0,directions=lateral/vertical/cross_level,length=2000,ds=0.1,
      wavelength_min=3,wavelength_max=150,start=0,fade_in=10]``;
    * ``erri:level=high[, the same options]``.

    ``directions`` (slash-separated) defaults to ``lateral/vertical``."""
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    opts = {}
    for item in filter(None, (q.strip() for q in rest.split(","))):
        key, eq, val = item.partition("=")
        if not eq:
            raise IrregularityError(f"irregularity parameter {item!r} must be KEY=VALUE")
        opts[key.strip()] = val.strip()

    def num(key, default, conv=float):
        try:
            return conv(opts.pop(key)) if key in opts else default
        except ValueError:
            raise IrregularityError(f"irregularity {text!r}: {key} must be a number") from None

    if kind == "sin":
        irr = sinusoidal(num("lateral", 0.0), num("vertical", 0.0), num("cross_level", 0.0), num("wavelength", 20.0),
                         num("ds", 0.05), num("start", 0.0), num("fade_in", 0.0))
    elif kind in ("fra", "erri"):
        if kind == "fra":
            level = num("class", None, int)
            if level is None:
                raise IrregularityError(f"irregularity {text!r}: give the FRA track class, e.g. fra:class=5")
        else:
            level = opts.pop("level", None)
            if level is None:
                raise IrregularityError(f"irregularity {text!r}: give the ERRI level, e.g. erri:level=high")
        dirs = opts.pop("directions", "lateral/vertical").split("/")
        bad = [d for d in dirs if d not in DIRECTIONS]
        if bad:
            raise IrregularityError(f"irregularity {text!r}: directions must be among {DIRECTIONS}, got {bad}")
        make = fra_spectrum if kind == "fra" else erri_spectrum
        spectra = {d: make(level, d) for d in dirs}
        irr = from_psd(**spectra, length=num("length", 2000.0), ds=num("ds", 0.1), seed=num("seed", 0, int),
                       wavelength_min=num("wavelength_min", 3.0), wavelength_max=num("wavelength_max", 150.0),
                       start=num("start", 0.0), fade_in=num("fade_in", 10.0), description=text)
    else:
        raise IrregularityError(f"irregularity {text!r}: kind must be sin, fra or erri")
    if opts:
        raise IrregularityError(f"irregularity {text!r}: unknown parameter(s) {sorted(opts)}")
    return irr
