"""Close modes and short records: never a silent merge, never a refusal.

Records with known poles and shapes, synthesised exactly on the FFT grid (:func:`fsikit.oma.simulate.modal_record`).
"""

import numpy as np
import pytest

from fsikit.oma.closemodes import RANK_RATIO, second_shape
from fsikit.oma.identify import Options, identify
from fsikit.oma.simulate import modal_record, shear_frame, true_poles

FS = 100.0
X = np.linspace(0.0, 1.0, 6)
SHAPES = np.array([np.sin(0.9 * np.pi * X + 0.2), np.cos(0.9 * np.pi * X), np.sin(2 * np.pi * X + 0.3),
                   np.cos(3 * np.pi * X)])


def _record(fn, seed, duration=1200.0, noise=0.1):
    return modal_record(np.asarray(fn), np.array([0.01, 0.02, 0.015, 0.03]), SHAPES, FS, duration, noise=noise,
                        seed=seed)


def test_second_shape_tells_a_pair_from_an_isolated_mode():
    """Pairs 1 % and 1.5 % apart (1-3 % damping, 10 % noise): the periodogram matrix is rank two in the merged
    peak (ratio > RANK_RATIO); isolated modes with the same damping stay near the noise level."""
    pair = _record([10.0, 10.1, 20.0, 20.3], 0)
    for f0, z0 in ((10.05, 0.017), (20.15, 0.022)):
        assert second_shape(pair, FS, true_poles([f0], [z0])[0])[0] > RANK_RATIO
    alone = _record([10.0, 13.0, 20.0, 26.0], 0)
    for f0, z0 in ((10.0, 0.01), (13.0, 0.02), (20.0, 0.015), (26.0, 0.03)):
        assert second_shape(alone, FS, true_poles([f0], [z0])[0])[0] < RANK_RATIO / 2


def test_second_shape_points_at_the_weaker_mode_of_the_pair():
    pair = _record([10.0, 10.1, 20.0, 20.3], 1)
    ratio, f2, u1, u2 = second_shape(pair, FS, true_poles([10.05], [0.017])[0])
    mac = lambda a, b: float(np.dot(a, b) ** 2 / (np.dot(a, a) * np.dot(b, b)))    # noqa: E731
    assert ratio > RANK_RATIO and 9.98 < f2 < 10.15
    assert max(mac(u1, SHAPES[0]), mac(u1, SHAPES[1])) > 0.7 and mac(u1, u2) < 1e-6 + 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_unseparated_pair_is_named_in_a_warning(seed):
    """The default run on a 1 %-apart pair it does not separate says so (never a silent merge)."""
    res = identify(_record([10.0, 10.1, 20.0, 20.3], seed), FS,
                   Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False, blocks=0))
    near = [m for m in res.modes if 9.9 < m.f_hz < 10.2]
    if len(near) == 1:
        assert any("two close modes" in w and f"{near[0].f_hz:.6g} Hz" in w for w in res.warnings)
        assert "two close modes" in near[0].note


def _short(seed):
    fn, phi = shear_frame(3, 1.5)
    y = modal_record(fn, np.full(3, 0.0015), phi, 50.0, 240.0, 0.1, "acceleration", seed)
    return fn, identify(y, 50.0, Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False))


def _check_short(fn, res):
    assert res.modes, "a short record still gets an answer"
    assert any("short for the mode" in w and "at least" in w for w in res.warnings)
    for m in res.modes:
        i = int(np.argmin(np.abs(fn - m.f_hz)))
        assert m.f_hz == pytest.approx(fn[i], rel=0.005)
        assert np.isfinite(m.damping_std) and abs(m.damping - 0.0015) <= 2.5 * m.damping_std


def test_240_s_record_of_lightly_damped_modes_answers_with_a_warning():
    """A 240 s record of 0.15 % modes (decay time of the first 71 s): modes, a warning naming the record length the
    default accuracy needs, and a damping std that covers the error (within 2.5 std)."""
    _check_short(*_short(0))


@pytest.mark.slow
def test_240_s_records_over_seeds_std_covers_the_error():
    """Ten seeds: every record answers with the warning, 2/3 of the 30 modes or more are found within 0.5 % in f,
    and the damping std covers the error: RMS of error / std <= 1.5 (measured: 30 of 30 modes, RMS 1.06 over the 30,
    4 of the 1.5 Hz mode's stds from the uncertainty law where its Whittle fit failed and the record holds no blocks;
    the detector alone, Options(clusters=False), 26 of 30)."""
    z, found = [], 0
    for seed in range(10):
        fn, res = _short(seed)
        assert any("short for the mode" in w for w in res.warnings)
        for m in res.modes:
            i = int(np.argmin(np.abs(fn - m.f_hz)))
            assert m.f_hz == pytest.approx(fn[i], rel=0.005)
            found += 1
            if np.isfinite(m.damping_std):
                z.append((m.damping - 0.0015) / m.damping_std)
    assert found >= 20 and len(z) >= 0.9 * found
    assert np.sqrt(np.mean(np.square(z))) <= 1.5


def test_two_poles_of_one_pass_are_never_merged():
    """merge_passes: poles of one pass within a decay rate are two modes of its model; a pole of another pass at
    the same place is the same mode as one of them."""
    from fsikit.oma import auto, polymax

    def pole(f, z):
        lam = complex(true_poles([f], [z])[0])
        return polymax.Pole(8, lam, lam, f, z, np.ones(1), "s")

    fs = 100.0
    lags = int(4 * fs / (2 * np.pi * 10.0 * 0.02))
    a, b = pole(10.0, 0.02), pole(10.1, 0.02)                 # 0.63 rad/s apart, decay rate 1.26 1/s
    out = auto.merge_passes([lags, lags // 2], [[a, b], [pole(10.05, 0.02)]], fs)
    assert [p.f_hz for p in out] == [10.0, 10.1]


def test_separating_record_grows_as_the_pair_closes_and_with_damping():
    """closemodes.separating_record, T = k^2 (sigma_1 + sigma_2) / (omega_1 - omega_2)^2: half the spacing needs
    four times the record, twice the damping twice; the two modes play the same part; at that T the spacing is k
    standard errors of the frequency difference; modes at one frequency are never separated by a record."""
    from fsikit.oma.closemodes import SEPARATION_STDS, separating_record
    t = separating_record(10.0, 10.1, 0.01, 0.01)
    assert separating_record(10.0, 10.05, 0.01, 0.01) == pytest.approx(4 * t, rel=0.01)
    assert separating_record(10.0, 10.1, 0.02, 0.02) == pytest.approx(2 * t, rel=1e-9)
    assert separating_record(10.1, 10.0, 0.01, 0.01) == t
    assert separating_record(10.0, 10.1, 0.01, 0.03) == separating_record(10.1, 10.0, 0.03, 0.01)
    sig = 2 * np.pi * (10.0 + 10.1) * 0.01
    assert SEPARATION_STDS * np.sqrt(sig / t) == pytest.approx(2 * np.pi * 0.1, rel=1e-12)
    assert separating_record(10.0, 10.0, 0.01, 0.01) == np.inf


@pytest.mark.parametrize("f0, z, T", [(10.0, 0.01, 600.0), (10.0, 0.02, 2400.0), (2.0, 0.005, 1000.0)])
def test_frequency_std_of_one_mode_is_sqrt_of_decay_rate_over_record(f0, z, T):
    """The law separating_record rests on: the Whittle Fisher information of one mode's spectrum (noise-free, lines
    k / T up to twice its frequency; decay rate, frequency and level free) gives std(omega) = sqrt(sigma / T) within
    2 % at 0.5-2 % damping (Au 2014's sqrt(zeta / (2 pi f T)) coefficient of variation with B_f = 1)."""
    wr = 2 * np.pi * f0
    p0 = np.array([z * wr, wr * np.sqrt(1 - z * z), 0.0])
    w = 2 * np.pi * np.arange(1, int(2 * f0 * T)) / T

    def log_s(p):
        lam = -p[0] + 1j * p[1]
        return p[2] - np.log(np.abs((1j * w - lam) * (1j * w - np.conj(lam))) ** 2)

    h = 1e-6 * np.maximum(np.abs(p0), 1.0)
    D = np.array([(log_s(p0 + e * hi) - log_s(p0 - e * hi)) / (2 * hi) for e, hi in zip(np.eye(3), h)])
    var_w = np.linalg.inv(D @ D.T)[1, 1]            # Whittle: Fisher information sum_k (d log S_k)^2
    assert var_w == pytest.approx(p0[0] / T, rel=0.02)


def test_unseparated_pair_warning_gives_a_longer_record_for_a_closer_pair():
    """The "two close modes" warning names the record length that would separate the pair
    (closemodes.separating_record from the peaks of the first and second shapes): a pair 0.5 % apart needs a longer
    record than one 1.5 % apart, the same damping and shapes; 1200 s are more than either needs, and the warning
    says that a longer record is not what would separate them."""
    import re

    from fsikit.oma.closemodes import unresolved_pairs
    need = []
    for df in (0.15, 0.05):
        y = modal_record(np.array([10.0, 10.0 + df, 20.0, 26.0]), np.array([0.01, 0.01, 0.015, 0.03]), SHAPES, FS,
                         1200.0, noise=0.1, seed=3)
        flagged = unresolved_pairs(y, FS, true_poles([10.0 + df / 2], [0.012]), 25.0, (0.0, 50.0))
        assert len(flagged) == 1, df
        need.append(float(re.search(r"longer than the ([0-9.e+]+) s they need", flagged[0][1]).group(1)))
    assert need[1] > need[0] > 0          # measured 30 s and 207 s: 1200 s are enough, the references are not


@pytest.mark.parametrize("seed", [5, 7])
def test_240_s_lightly_damped_frame_keeps_every_mode_the_clusters_miss(seed):
    """A steel-frame-like record (8 modes 1.6-19.3 Hz at 0.15-0.25 %, 240 s at 100 Hz, 10 channels, acceleration,
    exact discretisation, 10 % noise): all 8 modes within 0.2 % in f and none spurious. The covariance-SSI clusters
    miss one lightly damped mode of such a record now and then (seed 7: 15.69 Hz); the detector's pole is then kept
    when the likelihood needs it (closemodes.UNCONFIRMED), where it used to be dropped."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from exact_records import exact_record

    fn, phi = shear_frame(10, 1.6)
    fn, phi = fn[:8], phi[:8]
    y = exact_record(fn, np.linspace(0.0015, 0.0025, 8), phi, 100.0, 240.0, 0.1, "acceleration", seed)
    res = identify(y, 100.0, Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False,
                                     blocks=0, response="acceleration"))
    f = np.sort([m.f_hz for m in res.modes])
    assert f.size == fn.size, f
    assert np.all(np.abs(f / fn - 1) < 2e-3), f
