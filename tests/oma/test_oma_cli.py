"""End to end: `fsikit oma identify` on CSV and UFF58 records, `fsikit oma simulate` synthesis checks."""

import json

import numpy as np
import pytest

from fsikit.cli import main
from fsikit.examples import example_path
from fsikit.oma.records import Record, write_uff58

FN, ZETA = np.array([1500.0, 1800.0]), np.array([2e-3, 1e-3])
PHI = np.array([[1.0, 0.7, 0.3], [1.0, -0.5, -0.9]])


def _record(fs=8192.0, T=30.0, seed=3):
    rng = np.random.default_rng(seed)
    n = int(fs * T)
    f = np.fft.rfftfreq(n, 1 / fs)
    w = 2 * np.pi * f
    wn = 2 * np.pi * FN[:, None]
    F = rng.standard_normal((2, f.size)) + 1j * rng.standard_normal((2, f.size))
    return np.fft.irfft(PHI.T @ (F / (wn ** 2 - w ** 2 + 2j * ZETA[:, None] * wn * w)), n, axis=1), fs


def _identify(path, capsys):
    code = main(["oma", "identify", str(path), "--band", "1200", "2100", "--lags", "8192", "--window", "exp:0.01",
                 "--max-order", "24", "--blocks", "2", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    return json.loads(out)


@pytest.mark.parametrize("fmt", ["csv", "uff"])
def test_identify_reads_csv_and_uff(tmp_path, capsys, fmt):
    y, fs = _record()
    if fmt == "csv":
        p = tmp_path / "rec.csv"
        t = np.arange(y.shape[1]) / fs
        np.savetxt(p, np.column_stack([t, y.T]), delimiter=",", header="t,1,2,3", comments="", fmt="%.12g")
    else:
        p = write_uff58(tmp_path / "rec.uff", Record(y, fs, np.array([1.0, 2.0, 3.0])))
    d = _identify(p, capsys)
    assert len(d["modes"]) == 2
    for m, fn in zip(d["modes"], FN):
        assert abs(m["f_hz"] / fn - 1) < 1e-4
        assert set(m) >= {"f_hz", "damping", "q", "shape"}
        assert m["q"] == pytest.approx(1 / (2 * m["damping"]))
    assert {p["point"] for p in d["points"]} == {1, 2, 3}


def test_virtual_split_synthesis_equals_exact():
    """Exact Green's functions near the poles + splined elsewhere == exact everywhere."""
    from fsikit.qtf.case import load_qtf_case
    from fsikit.qtf.virtual import simulate

    case = load_qtf_case(str(example_path("qtf_s15.toml")))
    a = simulate(case, 1.0, snr_db=None, seed=3)
    b = simulate(case, 1.0, snr_db=None, seed=3, exact_halfwidth_hz=1e5)
    A, B = np.fft.rfft(a.y), np.fft.rfft(b.y)
    f = np.fft.rfftfreq(a.y.shape[1], 1 / a.fs)
    band = (f >= 12000) & (f <= 18000)
    assert np.max(np.abs(A - B)[:, band] / np.abs(B[:, band])) < 1e-4
    assert np.max(np.abs(A[:, ~band])) < 1e-12 * np.max(np.abs(A))     # white only in the band
    assert a.x[0] == pytest.approx(case.length)                            # point 1 at the tip
    # SNR: noise std = rms(tip) / 10^(SNR/20)
    c = simulate(case, 1.0, snr_db=20.0, seed=3)
    assert c.noise_std == pytest.approx(np.std(a.y[0]) / 10.0, rel=1e-9)


def test_identify_polymax_reports_block_uncertainty(tmp_path, capsys):
    """`--estimator polymax` fills the uncertainty fields of the JSON and modes.csv like the other estimators."""
    y, fs = _record()
    p = tmp_path / "rec.npz"
    np.savez(p, y=y, fs=fs)
    code = main(["oma", "identify", str(p), "--band", "1200", "2100", "--lags", "8192", "--window", "exp:0.01",
                 "--max-order", "24", "--blocks", "4", "--estimator", "polymax", "--json",
                 "--out", str(tmp_path / "o")])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["estimator"] == "polymax" and len(d["modes"]) == 2
    for m in d["modes"]:
        for k in ("damping_std", "damping_std_blocks", "f_std_hz", "q_std"):
            assert np.isfinite(m[k]) and m[k] > 0, k
    rows = np.genfromtxt(tmp_path / "o" / "modes.csv", delimiter=",", names=True)
    assert np.all(np.isfinite(rows["damping_std"]))


@pytest.mark.parametrize("rows", ["200", None])
def test_ssi_more_block_rows_than_the_record_allows(tmp_path, capsys, rows):
    """Issue 13: `--estimator ssi` with more block rows than the record allows (given, or chosen from the
    lowest frequency): one line naming --block-rows and the samples needed, exit 2, nothing on stdout."""
    y, fs = _record(fs=8192.0, T=0.2)                      # 1638 samples: 200 rows need 3200
    p = tmp_path / "rec.npz"
    np.savez(p, y=y, fs=fs)
    args = ["oma", "identify", str(p), "--estimator", "ssi", "--band", "20", "2100", "--lags", "256",
            "--window", "exp:0.01", "--max-order", "8", "--json"] + (["--block-rows", rows] if rows else [])
    code = main(args)
    cap = capsys.readouterr()
    assert code == 2 and cap.out == ""
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and "--block-rows" in err[0] and "samples" in err[0], err


def test_identify_without_modes_warns(tmp_path, capsys):
    """A record with no resonance in the band (white noise) under given settings: exit 0, no mode, and one
    warning line on stderr (also in the JSON ``warnings``) naming the settings and what to try."""
    y = np.random.default_rng(1).standard_normal((3, 40960))
    p = tmp_path / "rec.npz"
    np.savez(p, y=y, fs=8192.0)
    code = main(["oma", "identify", str(p), "--band", "1200", "2100", "--lags", "2048", "--window", "exp:0.01",
                 "--max-order", "16", "--blocks", "0", "--json"])
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert code == 0 and d["modes"] == [] and len(d["warnings"]) == 1
    assert "no mode found in 1200-2100 Hz with 2048 lags" in d["warnings"][0] and "--lags auto" in d["warnings"][0]
    assert cap.err.count("fsikit: warning:") == 1
