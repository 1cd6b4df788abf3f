"""Close modes by default: every mode of a pair 1 % or 1.5 % apart (half-power bandwidths 2-4 x the spacing) with
its own frequency, damping and shape, and no spurious mode on a frame's record (covariance-SSI clusters grouped
by frequency and shape, :mod:`fsikit.oma.clusters`, then the Whittle fit of every pole).

The records are written as an outside program would (:mod:`exact_records`: every mode's state space discretised
exactly with the matrix exponential, white forces, 10 % output noise), not by fsikit's own FFT-grid synthesis."""

import numpy as np
import pytest
from exact_records import exact_record, frame_3d

from fsikit.oma.clusters import ssi_clusters
from fsikit.oma.identify import Options, identify

FS = 100.0
X = np.linspace(0.0, 1.0, 6)
SHAPES = np.array([np.sin(0.9 * np.pi * X + 0.2), np.cos(0.9 * np.pi * X), np.sin(2 * np.pi * X + 0.3),
                   np.cos(3 * np.pi * X)])
F_PAIRS = np.array([10.0, 10.1, 20.0, 20.3])           # 1 % and 1.5 % apart
Z_PAIRS = np.array([0.01, 0.02, 0.015, 0.03])          # half-power bandwidths 2-4 x the spacing
FAST = dict(band=None, lags="auto", window="auto", max_order="auto", per_point=False, blocks=0)


def _mac(a, b):
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def _match(modes, f_true, shapes):
    """For every true mode the identified mode nearest in frequency: ``(f error, MAC, damping)``, and the number of
    identified modes no true mode is within 2 % of (spurious)."""
    f = np.array([m.f_hz for m in modes])
    out = []
    for k, ft in enumerate(f_true):
        i = int(np.argmin(np.abs(f - ft)))
        out.append((f[i] / ft - 1, _mac(modes[i].shape_complex, shapes[k]), modes[i].damping))
    spurious = sum(np.min(np.abs(f_true - fi) / f_true) > 0.02 for fi in f)
    return out, spurious


def _pairs(kind, seed, duration=1200.0):
    y = exact_record(F_PAIRS, Z_PAIRS, SHAPES, FS, duration, 0.1, kind, seed)
    return _match(identify(y, FS, Options(**FAST)).modes, F_PAIRS, SHAPES)


def _check_pairs(runs):
    errs = []
    for found, spurious in runs:
        assert spurious == 0
        for (df, mac, z), zt in zip(found, Z_PAIRS):
            assert abs(df) < 0.005 and mac >= 0.95
            errs.append(z / zt - 1)
    return float(np.sqrt(np.mean(np.square(errs))))


def test_close_pairs_found_on_displacement_velocity_and_acceleration_records():
    """Pairs 1 % and 1.5 % apart at 1-3 % damping, 10 % noise, 1200 s: all four modes within 0.5 % in f with MAC >=
    0.95 on a displacement, a velocity and an acceleration record, and the damping RMS error over the 12 modes
    within 8 % (the Whittle bound of these modes is 4-8 %)."""
    rms = _check_pairs([_pairs(k, s) for s, k in enumerate(("displacement", "velocity", "acceleration"), start=1)])
    assert rms <= 0.08


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["displacement", "velocity", "acceleration"])
def test_close_pairs_damping_rms_over_seeds(kind):
    """Five seeds of each response: every mode found, damping RMS error <= 8 % over the 20 modes."""
    assert _check_pairs([_pairs(kind, s) for s in range(10, 15)]) <= 0.08


def test_clusters_separate_two_shapes_a_percent_apart():
    """The SSI clusters alone: two poles 1 % apart with distinct shapes are two modes (never merged on frequency),
    each with its own shape (MAC >= 0.95 to the true one)."""
    y = exact_record(F_PAIRS, Z_PAIRS, SHAPES, FS, 600.0, 0.1, "displacement", 4)
    cl = ssi_clusters(y, FS, (0.0, FS / 2), 5.0)
    f = np.array([c.f_hz for c in cl])
    assert f.size == 4
    for k, ft in enumerate(F_PAIRS):
        i = int(np.argmin(np.abs(f - ft)))
        assert abs(f[i] / ft - 1) < 0.005 and _mac(cl[i].shape, SHAPES[k]) >= 0.95


def _frame(fs, kind, seed, duration=600.0):
    f, phi = frame_3d(2.6, [0.015, 0.01, 0.012])
    y = exact_record(f, np.full(f.size, 0.015), phi, fs, duration, 0.1, kind, seed)
    return f, phi, identify(y, fs, Options(**FAST))


@pytest.mark.parametrize("fs", [50.0, 100.0])
def test_frame_close_pairs_all_modes_no_spurious(fs):
    """A 3-storey frame (6 channels) whose two bending directions make pairs 1-1.5 % apart (1.5 % damping, 10 %
    noise, acceleration), sampled at 50 Hz and at 100 Hz: all nine modes within 0.5 % in f with MAC >= 0.9, and no
    identified mode more than 2 % from a true one."""
    f, phi, res = _frame(fs, "acceleration", 2)
    found, spurious = _match(res.modes, f, phi)
    assert spurious == 0 and len(res.modes) == f.size
    for df, mac, _ in found:
        assert abs(df) < 0.005 and mac >= 0.9


def _pole(f, z, status="s"):
    from fsikit.oma.polymax import Pole
    from fsikit.oma.simulate import true_poles
    lam = complex(true_poles([f], [z])[0])
    return Pole(10, lam, lam, f, z, np.ones(1), status)


def _cluster(f, z, shape):
    from fsikit.oma.clusters import Cluster
    from fsikit.oma.simulate import true_poles
    return Cluster(complex(true_poles([f], [z])[0]), f, z, np.asarray(shape, complex), 30, 1.0)


def test_reconcile_two_shapes_are_two_modes_one_shape_is_one():
    """Peak by peak: a merged pair (one detector pole, two clusters of distinct shapes) becomes the two clusters; two
    detector poles in a peak of one shape become one; a pole no cluster confirms is kept as unconfirmed (the
    identification keeps it only if the likelihood needs it); an isolated mode seen by both keeps the detector's
    pole unchanged."""
    from fsikit.oma.closemodes import SPLIT, UNCONFIRMED, reconcile
    a, b, c = np.eye(3)
    sel = [_pole(5.0, 0.01), _pole(10.05, 0.015), _pole(15.0, 0.01), _pole(15.2, 0.01), _pole(22.0, 0.01)]
    cl = [_cluster(5.001, 0.011, a), _cluster(10.0, 0.01, b), _cluster(10.1, 0.02, c), _cluster(15.01, 0.01, a)]
    notes: list[str] = []
    out = reconcile(sel, cl, notes)
    assert [round(p.f_hz, 3) for p in out] == [5.0, 10.0, 10.1, 15.0, 22.0]
    assert out[0] is sel[0] and out[1].status == out[2].status == SPLIT and out[4].status == UNCONFIRMED
    assert any("15.2 Hz" in n for n in notes) and not any("22 Hz" in n for n in notes)


def test_reconcile_keeps_the_detector_where_the_clusters_see_too_little():
    from fsikit.oma.closemodes import reconcile
    sel = [_pole(5.0, 0.01), _pole(8.0, 0.01), _pole(12.0, 0.01)]
    notes: list[str] = []
    assert reconcile(sel, [_cluster(5.0, 0.01, [1.0, 0.0])], notes) == sel and "confirm 1 of" in notes[0]


def test_second_shape_of_identified_neighbours_is_no_hidden_pair():
    """A 10-storey frame's 12.06 Hz mode (2 %) has a rank-two peak from its neighbours' tails: with the identified
    shapes it is no "two close modes" warning, while a merged pair still is (its second shape is no neighbour's)."""
    from fsikit.oma.closemodes import unresolved_pairs
    from fsikit.oma.simulate import modal_record, shear_frame, true_poles
    f10, p10 = shear_frame(10, 1.0)
    y = modal_record(f10, np.full(10, 0.02), p10, 100.0, 1200.0, 0.1, "acceleration", 1)
    lam = true_poles(f10, np.full(10, 0.02))
    assert unresolved_pairs(y, 100.0, lam, 25.0, (0.0, 50.0), p10) == []
    y2 = exact_record(F_PAIRS, Z_PAIRS, SHAPES, FS, 1200.0, 0.1, "displacement", 0)
    merged = np.array([SHAPES[0] + SHAPES[1], SHAPES[2] + SHAPES[3]])
    flagged = unresolved_pairs(y2, FS, true_poles([10.05, 20.15], [0.017, 0.022]), 25.0, (0.0, 50.0), merged)
    assert [r for r, _ in flagged] == [0, 1]
