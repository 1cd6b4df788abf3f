"""Benchmark of `fsikit oma`: simulate and identify times on the virtual S15 record, and peers.

Run from the project root:  python benchmarks/bench_oma.py [--duration 60] [--seeds N] [--no-peers] [--frames]

``--frames`` (issue 13): the 5 channel x 240 s x 256 Hz speed record (25,600 lags and automatic settings) and
the 5-storey shear frame (0.6-4.5 %, 60 % noise, 1200 s; sampled at 12 Hz, and with modes up to 12 Hz) through
every fsikit estimator, beside KOMA and pyOMA-2 SSI-cov on the same records (modes found, spurious ones, f and
damping errors, times; one BLAS thread, as the command line).

Prints, in one process:
- simulate time (7 points x 60 s at 51.2 kHz), baseline: 20 s (issue 4);
- identify time (102400 lags, exp:0.01, orders 1..64, 12-18 kHz), baseline: 20 s (issue 4);
- f and damping errors against the model's poles;
- the same record through the peers that install (sdypy-ema LSCF, pyOMA-2 pLSCF and SSIcov):
  error and wall time of each. Peers are benchmark-only dependencies, never imported by fsikit;
- with --seeds N [--seed-duration 20] [--seeds-only]: RMS damping errors over seeds 1..N of fsikit's
  estimators and the fast peers (sdypy-ema LSCF, pyoma-toolbox SSIcovRef) on the same records.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fsikit.linalg import blas_threads
from fsikit.oma import polymax, spectra
from fsikit.oma.identify import Options, identify
from fsikit.qtf.case import load_qtf_case
from fsikit.qtf.virtual import simulate

CASE = Path(__file__).resolve().parents[1] / "examples" / "qtf_s15.toml"
BAND = (12000.0, 18000.0)


def _errors(found, truth):
    out = []
    for t in truth:
        if not found:
            out.append((t["f_hz"], np.nan, np.nan))
            continue
        f, z = min(found, key=lambda p: abs(p[0] - t["f_hz"]))
        ok = abs(f / t["f_hz"] - 1) < 2e-3
        out.append((t["f_hz"], f / t["f_hz"] - 1 if ok else np.nan, z / t["damping"] - 1 if ok else np.nan))
    return out


def _line(name, secs, errs, note=""):
    parts = "  ".join(f"{e[0]:.0f} Hz: df/f {e[1]:+.1e}, dzeta/zeta {100 * e[2]:+6.1f} %" for e in errs)
    print(f"{name:<28s} {secs:7.2f} s   {parts} {note}")


def peer_sdypy(sp, truth):
    from sdypy import EMA

    t0 = time.perf_counter()
    frf = sp.half[:, :, 0].T
    m = EMA.Model(frf=frf, freq=sp.f, lower=BAND[0], upper=BAND[1], pol_order_high=64, frf_type="receptance")
    m.get_poles(method="lscf", show_progress=False)
    m.select_closest_poles([t["f_hz"] for t in truth], f_window=20)
    secs = time.perf_counter() - t0
    # sdypy does not know the lag window: apply the exact correction lambda = lambda_w + beta
    lam_w = -np.asarray(m.nat_xi) * 2 * np.pi * np.asarray(m.nat_freq) + 1j * 2 * np.pi * np.asarray(m.nat_freq)
    f, z = polymax.pole_to_modal(lam_w + sp.beta)
    return secs, list(zip(f, z))


def peer_pyoma2(y, fs, truth, kind):
    from pyoma2.algorithms import SSI, pLSCF
    from pyoma2.setup import SingleSetup

    t0 = time.perf_counter()
    ss = SingleSetup(y.T.copy(), fs)
    if kind == "plscf":
        # pyOMA-2 fits the whole 0..fs/2 range; 102400 lags took > 10 s per order here
        alg = pLSCF(name="p", ordmax=32, nxseg=4096, method_SD="cor")
    else:
        alg = SSI(name="p", method="cov", br=30, ordmax=60)
    ss.add_algorithms(alg)
    ss.run_by_name("p")
    sel = [t["f_hz"] for t in truth]
    if kind == "plscf":
        ss.mpe("p", sel_freq=sel, order="find_min")
    else:
        ss.mpe("p", sel_freq=sel, order_in="find_min")
    secs = time.perf_counter() - t0
    r = alg.result
    return secs, list(zip(np.ravel(r.Fn), np.ravel(r.Xi)))


def _run_peer(peer: str, path: str) -> None:
    """Child process: one peer on the saved record; prints one JSON line {secs, found}."""
    import json
    from types import SimpleNamespace

    d = np.load(path)
    truth = json.loads(str(d["truth"]))
    if peer == "sdypy":
        sp = SimpleNamespace(f=d["f"], half=d["half"], beta=float(d["beta"]))
        secs, found = peer_sdypy(sp, truth)
    elif peer == "toolbox":
        secs, found = peer_pyoma_toolbox(d["y"], float(d["fs"]), truth)
    else:
        secs, found = peer_pyoma2(d["y"], float(d["fs"]), truth, peer)
    print(json.dumps({"secs": secs, "found": [[float(a), float(b)] for a, b in found]}))


def peer_pyoma_toolbox(y, fs, truth):
    """pyoma-toolbox (pyOMA) reference-based covariance SSI; its stabilisation GUI is replaced by
    the median over orders of the poles within 0.5 % of each model frequency (damping is in %)."""
    from pyOMA.core.PreProcessingTools import PreProcessSignals
    from pyOMA.core.SSICovRef import BRSSICovRef

    t0 = time.perf_counter()
    prep = PreProcessSignals(y.T.copy(), fs, ref_channels=[0])
    ssi = BRSSICovRef(prep)
    ssi.build_toeplitz_cov(num_block_columns=60)
    ssi.compute_modal_params(max_model_order=60, modal_contrib=False)
    F, D = ssi.modal_frequencies, ssi.modal_damping
    found = []
    for t in truth:
        m = (np.abs(F - t["f_hz"]) < 5e-3 * t["f_hz"]) & (F > 0)
        if m.any():
            found.append((float(np.median(F[m])), float(np.median(D[m])) / 100.0))
    return time.perf_counter() - t0, found


def peer_koma(y, fs, rows=60, nmax=60):
    """KOMA (koma-python): covariance SSI, its stable-pole filter and HDBSCAN pole clustering."""
    import koma.clustering
    import koma.oma

    t0 = time.perf_counter()
    orders = np.arange(2, 2 * nmax + 1, 2)
    lam, phi, order_of_pole = koma.oma.covssi(y.T, fs, rows, orders, showinfo=False)[:3]
    ls, ps, os_, _ = koma.oma.find_stable_poles(lam, phi, order_of_pole, s=3, stabcrit={"freq": 0.05, "damping": 0.1,
                                                                                 "mac": 0.1},
                                                valid_range={"freq": [0, np.inf], "damping": [0, 0.2]},
                                                indicator="freq")
    pc = koma.clustering.PoleClusterer(ls, ps, os_, min_samples=20, min_cluster_size=20)
    xi, wn, *_ = koma.clustering.group_clusters(*pc.postprocess(prob_threshold=0.99, normalize_and_maxreal=True))
    secs = time.perf_counter() - t0
    return secs, [(float(np.median(w)) / (2 * np.pi), float(np.median(x))) for w, x in zip(wn, xi)]


SHEAR_ZETA = (0.006, 0.015, 0.025, 0.035, 0.045)


def _frame_records():
    """The issue-13 records: ``(title, y, fs, f_true, zeta_true, fixed settings or None, refs)``."""
    from fsikit.oma.simulate import modal_record, shear_frame

    fn, Phi = shear_frame(5, 2.0)
    z = np.full(5, 0.02)
    fixed = {"band": (1.0, 20.0), "lags": 25600, "window": spectra.parse_window("exp:0.01"), "max_order": 32}
    out = [("speed record: 5 ch x 240 s @ 256 Hz, 2 %, acceleration + 20 % noise", modal_record(
        fn, z, Phi, 256.0, 240.0, 0.2, "acceleration", 7), 256.0, fn, z, fixed, (0, 4))]
    zs = np.array(SHEAR_ZETA)
    for title, f_top, fs in (("shear frame sampled at 12 Hz (modes 0.75-5.06 Hz)", 5.0565, 12.0),
                             ("shear frame, modes up to 12 Hz, sampled at 50 Hz", 12.0, 50.0)):
        f1, Phi1 = shear_frame(5, 1.0)
        f1 = f1 * f_top / f1[-1]
        out.append((f"{title}: 0.6-4.5 %, acceleration + 60 % noise, 1200 s", modal_record(
            f1, zs, Phi1, fs, 1200.0, 0.6, "acceleration", 1), fs, f1, zs, None, (0,)))
    return out


def _frame_line(name, secs, found, fn, z):
    """One table row: modes found (within 1 % of a true one), spurious, max |f error|, damping errors."""
    f = np.array([p[0] for p in found], dtype=float)
    zf = np.array([p[1] for p in found], dtype=float)
    errs, df = [], []
    for f0, z0 in zip(fn, z):
        k = int(np.argmin(np.abs(f / f0 - 1))) if f.size else -1
        if k >= 0 and abs(f[k] / f0 - 1) < 0.01:
            df.append(abs(f[k] / f0 - 1))
            errs.append(f"{100 * (zf[k] / z0 - 1):+5.0f}")
        else:
            errs.append("    -")
    spur = int(sum(np.min(np.abs(x / fn - 1)) >= 0.01 for x in f)) if f.size else 0
    mx = f"{100 * max(df):.2f}" if df else "  - "
    print(f"  {name:<36s} {secs:6.2f} s  {len(df)}/{len(fn)} found, {spur:2d} spurious, max|df/f| {mx} %, "
          f"dzeta/zeta [%] {' '.join(errs)}")


def frames_bench(a) -> None:
    """Issue 13: every fsikit estimator (blocks and per-point table included; given and automatic settings) beside
    KOMA and pyOMA-2 SSI-cov on the same records: the speed record (5 channels x 240 s x 256 Hz, 25,600 lags)
    and the 5-storey shear frame (damping 0.6-4.5 %, 60 % noise, 1200 s) at fs = 12 Hz and with modes to 12 Hz."""
    automatic = {"band": None, "lags": "auto", "window": "auto", "max_order": "auto"}
    for title, y, fs, fn, z, fixed, refs in _frame_records():
        print(f"{title}; modes {np.round(fn, 3).tolist()} Hz")
        runs = [(est, label, kw, refs) for est in ("whittle", "halfspectrum", "polymax", "ssi")
                for label, kw in ((("25600 lags", fixed),) if fixed else ()) + (("auto", automatic),)]
        runs.append(("ssi", "auto", automatic, tuple(range(y.shape[0]))))
        for est, label, kw, rf in runs:
            t0 = time.perf_counter()
            res = identify(y, fs, Options(estimator=est, refs=rf, **kw))
            name = f"fsikit {est} {label} refs {','.join(str(r + 1) for r in rf)}"
            _frame_line(name, time.perf_counter() - t0, [(m.f_hz, m.damping) for m in res.modes], fn, z)
        if a.no_peers:
            continue
        truth = [{"f_hz": float(f), "damping": float(d)} for f, d in zip(fn, z)]
        for name, run, args in (("KOMA covssi + HDBSCAN (all refs)", peer_koma, (y, fs)),
                                ("pyOMA-2 SSIcov br 30 (picked at f)", peer_pyoma2, (y, fs, truth, "ssi"))):
            try:
                secs, found = run(*args)
                _frame_line(name, secs, found, fn, z)
            except Exception as exc:  # noqa: BLE001 - a peer that fails is reported, not fatal
                print(f"  {name:<36s} failed: {type(exc).__name__}: {str(exc)[:80]}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", action="store_true", help="issue 13: the 5 x 240 s x 256 Hz frame record")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, default=0)
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--peer-timeout", type=float, default=240.0)
    ap.add_argument("--seed-duration", type=float, default=60.0, help="record length of the seed study [s]")
    ap.add_argument("--seeds-only", action="store_true", help="skip the single-seed run")
    ap.add_argument("--peer", help=argparse.SUPPRESS)
    ap.add_argument("--data", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.peer:
        _run_peer(a.peer, a.data)
        return
    if a.frames:
        with blas_threads(1):          # as the command line runs (fsikit.linalg)
            frames_bench(a)
        return
    case = load_qtf_case(CASE)
    if a.seeds_only:
        _seed_study(case, a)
        return
    t0 = time.perf_counter()
    v = simulate(case, a.duration, 51200.0, 7, 40.0, 1)
    t_sim = time.perf_counter() - t0
    truth = [m for m in v.modes if BAND[0] <= m["f_hz"] <= BAND[1]]
    print(f"simulate 7 x {a.duration:g} s @ 51.2 kHz: {t_sim:.2f} s  (baseline 20 s: ratio {t_sim / 20:.2f})")
    opts = Options(band=BAND, lags=102400, window=spectra.parse_window("exp:0.01"), max_order=64)
    t0 = time.perf_counter()
    res = identify(v.y, v.fs, opts)
    t_id = time.perf_counter() - t0
    print(f"identify (102400 lags, orders 1..64, 7 points, per-point, 4 blocks): {t_id:.2f} s  "
          f"(baseline 20 s: ratio {t_id / 20:.2f})")
    _line("fsikit (Whittle ML)", t_id, _errors([(m.f_hz, m.damping) for m in res.modes], truth))
    _line("fsikit (half-spectrum fit)", t_id,
          _errors([(m.f_hz, m.damping_halfspectrum) for m in res.modes], truth))
    _line("fsikit (PolyMAX+window)", t_id, _errors([(m.f_polymax_hz, m.damping_polymax) for m in res.modes], truth))
    for m in res.modes:
        print(f"    {m.f_hz:.3f} Hz: zeta = {m.damping:.4e} +- {m.damping_std:.1e} (Fisher), "
              f"+- {m.damping_std_blocks:.1e} (blocks), Q = {m.q:.0f}")
    t0 = time.perf_counter()
    spectra.output_spectra(v.y, v.fs, 102400, opts.window, BAND, [0])
    t_sp = time.perf_counter() - t0
    print(f"(peers on half spectra get them from fsikit: add {t_sp:.2f} s to their time)")
    if not a.no_peers:
        import json
        import subprocess
        import sys
        import tempfile

        with tempfile.TemporaryDirectory(prefix="bench_oma_") as tmp:
            data = Path(tmp) / "data.npz"
            np.savez(data, y=v.y, fs=v.fs, f=res.spectra.f, half=res.spectra.half, beta=res.spectra.beta,
                     truth=json.dumps(truth))
            for peer, name in (("sdypy", "sdypy-ema LSCF (half spectra)"), ("plscf", "pyOMA-2 pLSCF (cor, 4096)"),
                               ("ssi", "pyOMA-2 SSIcov (br 30)"), ("toolbox", "pyoma-toolbox SSIcovRef (60)")):
                try:
                    r = subprocess.run([sys.executable, __file__, "--peer", peer, "--data", str(data)],
                                       capture_output=True, text=True, timeout=a.peer_timeout)
                    out = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
                    if not out:
                        print(f"{name:<28s} failed: {(r.stderr.strip().splitlines() or ['?'])[-1][:120]}")
                        continue
                    d = json.loads(out[-1])
                    found = [tuple(x) for x in d["found"]]
                    errs = _errors(found, truth)
                    note = "" if all(np.isfinite(e[1]) for e in errs) else f"(found: {found})"
                    _line(name, d["secs"], errs, note)
                except subprocess.TimeoutExpired:
                    print(f"{name:<28s} no result within {a.peer_timeout:g} s")
    if a.seeds:
        _seed_study(case, a)


def _peer_result(peer: str, data: Path, timeout: float):
    """Run one peer in a child process on the saved record; ``(secs, found)`` or ``(None, message)``."""
    import json
    import subprocess
    import sys

    try:
        r = subprocess.run([sys.executable, __file__, "--peer", peer, "--data", str(data)],
                           capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"no result within {timeout:g} s"
    out = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
    if not out:
        return None, "failed: " + (r.stderr.strip().splitlines() or ["?"])[-1][:120]
    d = json.loads(out[-1])
    return d["secs"], [tuple(x) for x in d["found"]]


def _seed_study(case, a) -> None:
    """RMS damping errors over seeds 1..N of fsikit's estimators and the fast peers, same records."""
    import json
    import tempfile

    T = a.seed_duration
    peers = [] if a.no_peers else [("sdypy", "sdypy-ema LSCF"), ("toolbox", "pyoma-toolbox SSIcovRef")]
    names = ["fsikit Whittle", "fsikit PolyMAX+window", "fsikit half-spectrum"] + [n for _, n in peers]
    errs = {n: [] for n in names}
    secs = {n: [] for n in names}
    print(f"seed study: {a.seeds} seeds x {T:g} s (7 points, SNR 40 dB, 102400 lags, exp:0.01, orders 1..64; "
          f"fsikit time = identify with spectra, modes only)")
    truth = None
    with tempfile.TemporaryDirectory(prefix="bench_oma_") as tmp:
        for s in range(1, a.seeds + 1):
            vs = simulate(case, T, 51200.0, 7, 40.0, s)
            truth = [m for m in vs.modes if BAND[0] <= m["f_hz"] <= BAND[1]]
            t0 = time.perf_counter()
            # like the peers: the whole-set modes only (no per-point table, no block uncertainty;
            # the modes' f and damping are the same with them)
            rs = identify(vs.y, vs.fs, Options(band=BAND, per_point=False, blocks=0))
            t_id = time.perf_counter() - t0
            for n, key in (("fsikit Whittle", lambda m: (m.f_hz, m.damping)),
                           ("fsikit PolyMAX+window", lambda m: (m.f_polymax_hz, m.damping_polymax)),
                           ("fsikit half-spectrum", lambda m: (m.f_hz, m.damping_halfspectrum))):
                errs[n].append([e[2] for e in _errors([key(m) for m in rs.modes], truth)])
                secs[n].append(t_id)
            data = Path(tmp) / f"data{s}.npz"
            np.savez(data, y=vs.y, fs=vs.fs, f=rs.spectra.f, half=rs.spectra.half, beta=rs.spectra.beta,
                     truth=json.dumps(truth))
            for peer, n in peers:
                t, found = _peer_result(peer, data, a.peer_timeout)
                errs[n].append([e[2] for e in _errors(found, truth)] if t is not None else [np.nan] * len(truth))
                secs[n].append(np.nan if t is None else t)
            print(f"  seed {s}: " + "; ".join(f"{n} {', '.join(f'{100 * x:+.1f}' for x in errs[n][-1])} %"
                                           for n in names))
    lim = [100 / np.sqrt(t["damping"] * 2 * np.pi * t["f_hz"] * T) for t in truth]
    print(f"RMS damping error over {a.seeds} seeds of {T:g} s (finite-record limit "
          f"{', '.join(f'{x:.1f}' for x in lim)} %; the RMS of {a.seeds} values is itself uncertain by "
          f"~{100 / np.sqrt(2 * a.seeds):.0f} % of its value):")
    for n in names:
        e = np.array(errs[n], dtype=float)
        rms = np.sqrt(np.nanmean(e ** 2, axis=0))
        print(f"  {n:<26s} " + "  ".join(f"{t['f_hz']:.0f} Hz: RMS {100 * r:5.1f} % (mean {100 * mu:+5.1f} %)"
                                        for t, r, mu in zip(truth, rms, np.nanmean(e, axis=0)))
              + f"   missed {int(np.isnan(e).sum())}/{e.size}, median time {np.nanmedian(secs[n]):.2f} s"
              + (" (+ fsikit's half spectra)" if n.startswith("sdypy") else ""))

if __name__ == "__main__":
    main()
