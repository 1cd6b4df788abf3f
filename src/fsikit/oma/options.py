"""Options of an identification, their checks, and what the detectors and estimators share (§I.4.2).

:class:`Options` are the user's settings (``"auto"`` where chosen by rule, :mod:`fsikit.oma.auto`);
:func:`check_options` refuses bad ones before any work; :class:`Work` carries the record, the resolved settings,
spectra and the detector's poles to the estimators (:mod:`fsikit.oma.estimators`,
:mod:`fsikit.oma.whittle_estimator`), which return an :class:`Estimate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from fsikit.errors import InputError
from fsikit.oma import auto, polymax, spectra, ssi

__all__ = ["Options", "Response", "RESPONSES", "ESTIMATORS", "MIN_SAMPLES", "Work", "Estimate", "check_options",
           "check_lines", "response_of_units"]


class Response(StrEnum):
    """What the channels measure: the response's time-derivative order ``p`` is :attr:`order`."""

    DISPLACEMENT = "displacement"
    VELOCITY = "velocity"
    ACCELERATION = "acceleration"

    @property
    def order(self) -> int:
        return ("displacement", "velocity", "acceleration").index(self.value)

    @classmethod
    def of_order(cls, p: int) -> Response:
        return list(cls)[int(p)]


RESPONSES = {r.value: r.order for r in Response}     # name -> time-derivative order p
_UNIT_RESPONSE = {"m": "displacement", "mm": "displacement", "um": "displacement", "µm": "displacement",
                  "nm": "displacement", "in": "displacement",
                  "m/s": "velocity", "mm/s": "velocity", "um/s": "velocity", "µm/s": "velocity", "in/s": "velocity",
                  "m/s^2": "acceleration", "m/s2": "acceleration", "m/s**2": "acceleration", "m/s²": "acceleration",
                  "mm/s^2": "acceleration", "mm/s2": "acceleration", "g": "acceleration", "in/s^2": "acceleration"}


def response_of_units(units: str) -> Response | None:
    """The response a record's declared unit names (``"m/s^2"`` -> acceleration, ``"mm/s"`` -> velocity,
    ``"m"`` -> displacement), or None for a unit that names none (V, counts, ...)."""
    u = str(units).strip().lower().replace(" ", "").replace("sec", "s")
    name = _UNIT_RESPONSE.get(u)
    return Response(name) if name else None
ESTIMATORS = ("whittle", "halfspectrum", "polymax", "ssi")
MIN_SAMPLES = 64          # 4 x the fewest lags (16) of any identification


@dataclass(frozen=True)
class Options:
    """Identification settings (units: Hz, lags as counts). ``"auto"`` / ``None`` where noted: chosen by rule."""

    band: tuple[float, float] | None = (12000.0, 18000.0)    # None: 0 .. fs/2
    lags: int | str = 102400                                  # or "auto"
    window: spectra.LagWindow | str = spectra.LagWindow("exp", 0.01)   # or "auto"
    max_order: int | str = 64                                 # or "auto"
    min_order: int = 1
    refs: tuple[int, ...] = (0,)
    refine: bool = True
    estimator: str = "whittle"     # "whittle", "halfspectrum", "polymax" or "ssi"
    blocks: int = 4
    per_point: bool = True
    unbiased: bool = True
    block_rows: int | None = None  # SSI block rows (None: automatic)
    halfwidth: float = 25.0        # fitted window of the refinements, in half-power bandwidths
    statuses: tuple[str, ...] = ("s",)       # stabilisation labels of the candidate poles (polymax.select_physical)
    workers: int | None = None     # FFT threads (scipy.fft)
    criteria: polymax.StabCriteria = polymax.StabCriteria()
    response: str = "auto"         # Whittle residue phases: "auto", "free", or tied for one of RESPONSES
    matrix: bool = True            # Whittle: refine on all channels' periodogram matrix (tied phases, <= 12 ch)
    response_source: str = ""      # where ``response`` came from (e.g. the record's declared units), for settings
    clusters: bool = True          # check the detector's modes against covariance-SSI clusters (fsikit.oma.clusters)
    decimate: bool = True          # with automatic lags and block rows: analyse an oversampled record at fs / q (auto)



@dataclass(frozen=True)
class Work:
    """What the estimators share: the record, settings, spectra and the detector's poles."""

    y: np.ndarray
    fs: float
    opts: Options
    st: auto.Settings
    sp: spectra.OutputSpectra
    stab: polymax.Stabilisation
    sel: list
    detector: str


@dataclass
class Estimate:
    lam: np.ndarray                       # final corrected poles (n,)
    s_std: np.ndarray                     # Fisher std of the decay rate [1/s] (NaN: none)
    w_std: np.ndarray                     # Fisher std of the frequency [rad/s]
    ok: np.ndarray                        # the estimator's own value (else the detector's)
    blocks: np.ndarray                    # (K, n) corrected block poles (NaN: not found)
    lr: np.ndarray | None = None          # likelihood-ratio statistic of each pole (whittle.significance)
    response: str = ""                    # the Whittle residue phases: free or tied, and why (_response)
    matrix: np.ndarray | None = None      # the modes from all channels' periodogram matrix (joint.refine)
    pair: np.ndarray | None = None        # the close pairs' modes from their joint fit (pairfit; else the clusters')
    pair_notes: tuple = ()                # why a close pair's joint fit did not hold (for the warnings)
    astray: np.ndarray | None = None      # detector poles near Nyquist the likelihood puts elsewhere (estimators)
    fit: tuple | None = field(default=None, repr=False, compare=False)   # whole-record fit blocks are added to



# ----------------------------------------------------------------------------------------- checks

def check_options(channels: int, samples: int | None, fs: float | None, opts: Options) -> None:
    """Bad options, before any work (``samples``/``fs`` may be unknown: ``None``). Fields are parameter names."""
    if opts.response not in ("auto", "free", *RESPONSES):
        raise InputError(f"unknown response {opts.response!r} (auto, free, {', '.join(RESPONSES)})", field="response")
    if opts.estimator not in ESTIMATORS:
        raise InputError(f"unknown estimator {opts.estimator!r} ({', '.join(ESTIMATORS)})", field="estimator")
    for name in ("lags", "max_order"):
        v = getattr(opts, name)
        if isinstance(v, str) and v != "auto":
            raise InputError(f"expected an integer or 'auto', got {v!r}", field=name)
    if isinstance(opts.window, str) and opts.window != "auto":
        raise InputError(f"expected exp:P, hann, rect or 'auto', got {opts.window!r}", field="window")
    if opts.band is not None and not (0 <= opts.band[0] < opts.band[1]):
        raise InputError(f"band must be 0 <= f_lo < f_hi, got {opts.band[0]:g} {opts.band[1]:g}", field="band")
    if isinstance(opts.lags, int) and opts.lags < 16:
        raise InputError(f"need at least 16 lags, got {opts.lags}", field="lags")
    if isinstance(opts.max_order, int) and opts.max_order < 1:
        raise InputError(f"must be >= 1, got {opts.max_order}", field="max_order")
    if opts.blocks < 0 or opts.blocks == 1:
        raise InputError(f"must be 0 (none) or >= 2, got {opts.blocks}", field="blocks")
    if opts.block_rows is not None and opts.block_rows < 2:
        raise InputError(f"must be >= 2, got {opts.block_rows}", field="block_rows")
    bad = [r for r in opts.refs if not 0 <= r < channels]
    if bad or not opts.refs:
        raise InputError(f"reference channel {bad[0] + 1 if bad else '(none)'} does not exist "
                         f"(record has {channels})", field="refs")
    if fs is not None and opts.band is not None and opts.band[1] > fs / 2:
        raise InputError(f"band upper edge {opts.band[1]:g} Hz is above the Nyquist frequency {fs / 2:g} Hz",
                         field="band")
    if samples is not None and samples < MIN_SAMPLES:
        raise InputError(f"the record has {samples} samples, too few for any correlation lag (an identification "
                         f"needs at least {MIN_SAMPLES}: 4 x the 16 fewest lags)", field="y")
    if samples is not None:
        if isinstance(opts.lags, int) and samples < opts.lags:
            raise InputError(f"record has {samples} samples, fewer than the {opts.lags} lags", field="lags")
        if opts.block_rows is not None and samples < ssi.min_samples(opts.block_rows):
            raise InputError(f"{opts.block_rows} block rows need a record of at least "
                             f"{ssi.min_samples(opts.block_rows)} samples (8 x the 2 x rows lags), "
                             f"it has {samples}", field="block_rows")


def check_lines(band, lags, fs, max_order) -> None:
    if (band[1] - band[0]) * lags / fs < 2 * (max_order + 1):
        raise InputError(f"band holds {(band[1] - band[0]) * lags / fs:.0f} spectral lines, too few for order "
                         f"{max_order}: widen the band or use more lags", field="band")

