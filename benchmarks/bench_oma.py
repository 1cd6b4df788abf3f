"""Benchmark of `fsikit oma`: simulate and identify times on the virtual S15 record, and peers.

Run from the project root:  python benchmarks/bench_oma.py [--duration 60] [--seeds N] [--no-peers] [--frames]
[--close]

``--close`` (issue 21): CPU seconds of the whole ``fsikit oma identify RECORD --json`` (defaults and ``--refs all``)
on two close pairs (6 channels x 120,000 samples), a 10-storey frame and an oversampled lightly damped
steel-frame-like record (10 channels x 120,000 samples each), beside
pyOMA-2 SSI-cov (with its automatic pick at the model frequencies) on the same records, and a summary of the CPU
seconds against the speed targets (defaults <= 8 s, ``--refs all`` <= 24 s). ``--no-peers`` skips pyOMA-2.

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
  estimators and the fast peers (sdypy-ema LSCF, pyoma-toolbox SSIcovRef) on the same records, with the
  standard error of each RMS; ``--auto`` uses the automatic settings instead of issue 4's, ``--records DIR``
  caches the simulated records (``seedN.npy``/``.json``: another checkout's interpreter running this file reads
  the same records), ``--errors-out FILE`` writes the default estimator's errors per seed, and
  ``--paired A.json B.json`` compares two such files seed by seed (paired differences with standard errors).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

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


def _close_records():
    """Issue 21: ``(title, y, fs, f_true, zeta_true, units)``: two pairs 1 % and 1.5 % apart (6 channels, 1-3 %,
    10 % noise, 1200 s at 100 Hz = 120,000 samples) and a 10-storey shear frame (10 channels x 120,000 samples,
    2 %, acceleration + 10 % noise) -- the size of the speed criterion."""
    from fsikit.oma.simulate import modal_record, shear_frame

    x = np.linspace(0.0, 1.0, 6)
    phi = np.array([np.sin(0.9 * np.pi * x + 0.2), np.cos(0.9 * np.pi * x), np.sin(2 * np.pi * x + 0.3),
                    np.cos(3 * np.pi * x)])
    fn, z = np.array([10.0, 10.1, 20.0, 20.3]), np.array([0.01, 0.02, 0.015, 0.03])
    out = [("pairs 1 % / 1.5 % apart: 6 ch x 120000 @ 100 Hz, displacement + 10 % noise",
            modal_record(fn, z, phi, 100.0, 1200.0, 0.1, "displacement", 0), 100.0, fn, z, "m")]
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "oma"))
    from exact_records import exact_record, frame_3d  # written as an outside program would (matrix exponential)

    f3, p3 = frame_3d(2.6, [0.015, 0.01, 0.012])
    z3 = np.full(f3.size, 0.015)
    for fs3 in (50.0, 100.0):
        out.append((f"3-storey frame, close pairs 1-1.5 % apart: 6 ch x {int(600 * fs3)} @ {fs3:g} Hz, 1.5 %, "
                    f"acceleration + 10 % noise (exact discretisation)",
                    exact_record(f3, z3, p3, fs3, 600.0, 0.1, "acceleration", 2), fs3, f3, z3, "m/s^2"))
    f10, p10 = shear_frame(10, 1.0)
    z10 = np.full(10, 0.02)
    out.append(("10-storey shear frame: 10 ch x 120000 @ 100 Hz, 2 %, acceleration + 10 % noise",
                modal_record(f10, z10, p10, 100.0, 1200.0, 0.1, "acceleration", 1), 100.0, f10, z10, "m/s^2"))
    f8, p8 = shear_frame(10, 1.6)
    z8 = np.linspace(0.0015, 0.0025, 8)
    out.append(("steel-frame-like, 8 modes 1.6-19.3 Hz at 0.15-0.25 %: 10 ch x 120000 = 240 s @ 500 Hz, acceleration "
                "+ 10 % noise (exact discretisation; analysed at fs / 4)",
                exact_record(f8[:8], z8, p8[:8], 500.0, 240.0, 0.1, "acceleration", 3), 500.0, f8[:8], z8, "m/s^2"))
    return out


def _cli_cpu(args: list[str]) -> tuple[float, dict]:
    """CPU seconds (user + system) of one ``python -m fsikit.cli ...`` run and its JSON output."""
    import json
    import resource
    import subprocess
    import sys

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([sys.executable, "-m", "fsikit.cli", *args], capture_output=True, text=True, timeout=1800)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, (json.loads(out.stdout) if out.returncode == 0 else {"modes": [], "error": out.stderr.strip()})


SPEED_TARGET = 8.0        # issue 21: CPU seconds of `oma identify RECORD` (defaults) up to 10 ch x 120,000 samples
REFS_ALL_FACTOR = 3.0     # `--refs all`: at most this many times that


def close_bench(a) -> None:
    """Issue 21: the whole ``fsikit oma identify RECORD --json`` (defaults, and ``--refs all``) in CPU seconds on
    records of the speed criterion's size, beside pyOMA-2 SSI-cov (CPU seconds in this process) on the same
    records: modes found, spurious, errors, and the warnings fsikit gives; last a summary of the CPU seconds
    against the targets (defaults <= 8 s, ``--refs all`` <= 3 x that)."""
    import tempfile

    summary = []
    with tempfile.TemporaryDirectory() as tmp:
        for title, y, fs, fn, z, units in _close_records():
            print(f"{title}; modes {np.round(fn, 3).tolist()} Hz")
            p = Path(tmp) / "rec.npz"
            np.savez(p, y=y, fs=fs, units=units)
            row = [f"{y.shape[0]} ch x {y.shape[1]}"]
            for extra in ([], ["--refs", "all"]):
                cpu, d = _cli_cpu(["oma", "identify", str(p), "--json", *extra])
                row.append(cpu)
                _frame_line("fsikit oma identify " + (" ".join(extra) or "(defaults)"), cpu,
                            [(m["f_hz"], m["damping"]) for m in d["modes"]], fn, z)
                for w in d.get("warnings", []):
                    print(f"      warning: {w[:150]}")
                if "error" in d:
                    print(f"      error: {d['error'][:150]}")
            peer = float("nan")
            if not a.no_peers:
                truth = [{"f_hz": float(f), "damping": float(d)} for f, d in zip(fn, z)]
                t0 = time.process_time()
                try:
                    found = peer_pyoma2(y, fs, truth, "ssi")[1]
                    peer = time.process_time() - t0
                    _frame_line("pyOMA-2 SSIcov br 30 (picked at f)", peer, found, fn, z)
                except Exception as exc:  # noqa: BLE001 - a peer that fails is reported, not fatal
                    print(f"  pyOMA-2 SSIcov failed: {type(exc).__name__}: {str(exc)[:80]}")
            summary.append(row + [peer])
    print(f"CPU seconds (targets: defaults <= {SPEED_TARGET:g} s, --refs all <= {REFS_ALL_FACTOR * SPEED_TARGET:g} s)")
    print(f"  {'record':<18s} {'fsikit defaults':>16s} {'fsikit --refs all':>18s} {'pyOMA-2 SSI-cov':>16s}")
    for name, d0, d1, pr in summary:
        print(f"  {name:<18s} {d0:14.2f} s {d1:16.2f} s {pr:14.2f} s"
              f"   {'met' if d0 <= SPEED_TARGET and d1 <= REFS_ALL_FACTOR * SPEED_TARGET else 'NOT met'}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", action="store_true", help="issue 13: the 5 x 240 s x 256 Hz frame record")
    ap.add_argument("--close", action="store_true", help="issue 21: close pairs and the 10 x 120000 speed record")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, default=0)
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--peer-timeout", type=float, default=240.0)
    ap.add_argument("--seed-duration", type=float, default=60.0, help="record length of the seed study [s]")
    ap.add_argument("--seeds-only", action="store_true", help="skip the single-seed run")
    ap.add_argument("--first-seed", type=int, default=1, help="seed study: seeds FIRST..FIRST+N-1")
    ap.add_argument("--auto", action="store_true", help="seed study: automatic lags, window and orders")
    ap.add_argument("--records", help="seed study: cache of the simulated records (seedN.npy / .json)")
    ap.add_argument("--errors-out", help="seed study: write the default estimator's errors per seed (JSON)")
    ap.add_argument("--paired", nargs=2, metavar=("A.json", "B.json"), help="compare two --errors-out files")
    ap.add_argument("--peer", help=argparse.SUPPRESS)
    ap.add_argument("--data", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.peer:
        _run_peer(a.peer, a.data)
        return
    if a.paired:
        paired(*a.paired)
        return
    if a.close:
        from fsikit.linalg import blas_threads

        with blas_threads(1):
            close_bench(a)
        return
    if a.frames:
        from fsikit.linalg import blas_threads  # imported here: the seed study also runs on older checkouts

        with blas_threads(1):          # as the command line runs (fsikit.linalg)
            frames_bench(a)
        return
    if a.seeds_only:
        _seed_study(None, a)
        return
    case = load_qtf_case(CASE)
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


def _seed_record(case, T: float, s: int, records: str | None):
    """The virtual S15 record of seed ``s`` (7 points, SNR 40 dB): ``(y, fs, truth)``, cached in ``records``
    (``case`` None: examples/qtf_s15.toml, loaded only when a record is simulated)."""
    import json

    if records:
        base = Path(records) / f"seed{s}"
        if base.with_suffix(".json").exists():
            meta = json.loads(base.with_suffix(".json").read_text())
            if meta["duration"] == T:
                return np.load(base.with_suffix(".npy")), meta["fs"], meta["truth"]
    vs = simulate(case or load_qtf_case(CASE), T, 51200.0, 7, 40.0, s)
    truth = [{"f_hz": float(m["f_hz"]), "damping": float(m["damping"])} for m in vs.modes
             if BAND[0] <= m["f_hz"] <= BAND[1]]
    if records:
        Path(records).mkdir(parents=True, exist_ok=True)
        np.save(base.with_suffix(".npy"), vs.y)
        base.with_suffix(".json").write_text(json.dumps({"fs": vs.fs, "duration": T, "truth": truth}))
    return vs.y, vs.fs, truth


def _rms_se(e: np.ndarray) -> tuple[float, float]:
    """RMS of the errors ``e`` and its standard error (delta method on the mean square)."""
    e = e[np.isfinite(e)]
    r = float(np.sqrt(np.mean(e ** 2)))
    return r, float(np.std(e ** 2, ddof=1) / np.sqrt(e.size) / (2 * r)) if e.size > 1 else np.nan


def _seed_options(a) -> Options:
    """The seed study's settings: issue 4's (102400 lags, exp:0.01, orders 1..64) or the automatic ones."""
    if a.auto:
        return Options(band=BAND, lags="auto", window="auto", max_order="auto", per_point=False, blocks=0)
    return Options(band=BAND, lags=102400, window=spectra.parse_window("exp:0.01"), max_order=64,
                   per_point=False, blocks=0)


def _seed_study(case, a) -> None:
    """RMS damping errors over seeds of fsikit's estimators and the fast peers, same records."""
    import json
    import tempfile

    T = a.seed_duration
    peers = [] if a.no_peers else [("sdypy", "sdypy-ema LSCF"), ("toolbox", "pyoma-toolbox SSIcovRef")]
    names = ["fsikit Whittle", "fsikit PolyMAX+window", "fsikit half-spectrum"] + [n for _, n in peers]
    errs = {n: [] for n in names}
    secs = {n: [] for n in names}
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    per_seed = []
    print(f"seed study: seeds {seeds[0]}..{seeds[-1]} x {T:g} s (7 points, SNR 40 dB, "
          f"{'automatic settings' if a.auto else '102400 lags, exp:0.01, orders 1..64'}; "
          f"fsikit time = identify with spectra, modes only)")
    truth = None
    with tempfile.TemporaryDirectory(prefix="bench_oma_") as tmp:
        for s in seeds:
            y, fs, truth = _seed_record(case, T, s, a.records)
            t0 = time.perf_counter()
            # like the peers: the whole-set modes only (no per-point table, no block uncertainty;
            # the modes' f and damping are the same with them)
            rs = identify(y, fs, _seed_options(a))
            t_id = time.perf_counter() - t0
            for n, key in (("fsikit Whittle", lambda m: (m.f_hz, m.damping)),
                           ("fsikit PolyMAX+window", lambda m: (m.f_polymax_hz, m.damping_polymax)),
                           ("fsikit half-spectrum", lambda m: (m.f_hz, m.damping_halfspectrum))):
                errs[n].append([e[2] for e in _errors([key(m) for m in rs.modes], truth)])
                secs[n].append(t_id)
            fe = [e[1] for e in _errors([(m.f_hz, m.damping) for m in rs.modes], truth)]
            per_seed.append({"seed": s, "f_err": fe, "zeta_err": errs["fsikit Whittle"][-1], "secs": t_id})
            if peers:
                data = Path(tmp) / f"data{s}.npz"
                np.savez(data, y=y, fs=fs, f=rs.spectra.f, half=rs.spectra.half, beta=rs.spectra.beta,
                         truth=json.dumps(truth))
            for peer, n in peers:
                t, found = _peer_result(peer, data, a.peer_timeout)
                errs[n].append([e[2] for e in _errors(found, truth)] if t is not None else [np.nan] * len(truth))
                secs[n].append(np.nan if t is None else t)
            print(f"  seed {s}: " + "; ".join(f"{n} {', '.join(f'{100 * x:+.1f}' for x in errs[n][-1])} %"
                                           for n in names) + f"; Whittle df/f {', '.join(f'{x:+.2e}' for x in fe)}")
    if a.errors_out:
        Path(a.errors_out).write_text(json.dumps({"settings": "auto" if a.auto else "issue4", "truth": truth,
                                                  "duration": T, "seeds": per_seed}, indent=1))
    lim = [100 / np.sqrt(t["damping"] * 2 * np.pi * t["f_hz"] * T) for t in truth]
    print(f"RMS damping error ± its standard error over {a.seeds} seeds of {T:g} s (finite-record limit "
          f"{', '.join(f'{x:.1f}' for x in lim)} %):")
    for n in names:
        e = np.array(errs[n], dtype=float)
        rs_ = [_rms_se(e[:, k]) for k in range(e.shape[1])]
        print(f"  {n:<26s} " + "  ".join(f"{t['f_hz']:.0f} Hz: RMS {100 * r:5.1f} ± {100 * se:3.1f} % "
                                        f"(mean {100 * mu:+5.1f} %)"
                                        for t, (r, se), mu in zip(truth, rs_, np.nanmean(e, axis=0)))
              + f"   missed {int(np.isnan(e).sum())}/{e.size}, median time {np.nanmedian(secs[n]):.2f} s"
              + (" (+ fsikit's half spectra)" if n.startswith("sdypy") else ""))
    fe = np.abs(np.array([p["f_err"] for p in per_seed], dtype=float))
    print("  fsikit Whittle |df/f|: " + "  ".join(f"{t['f_hz']:.0f} Hz: max {np.nanmax(fe[:, k]):.2e}, RMS "
                                                 f"{_rms_se(fe[:, k])[0]:.2e}" for k, t in enumerate(truth)))


def paired(file_a: str, file_b: str) -> None:
    """Seed-by-seed comparison of two ``--errors-out`` files (B − A): per mode the RMS and mean of the damping
    errors and max / RMS |f error| of each, and the paired differences with their standard errors."""
    import json

    A, B = (json.loads(Path(p).read_text()) for p in (file_a, file_b))
    ea, eb = ({p["seed"]: p for p in d["seeds"]} for d in (A, B))
    seeds = sorted(set(ea) & set(eb))
    n = len(seeds)
    print(f"paired: {n} common seeds ({seeds[0]}..{seeds[-1]}); A = {file_a} ({A['settings']}), "
          f"B = {file_b} ({B['settings']})")
    for k, t in enumerate(A["truth"]):
        lim = 1 / np.sqrt(t["damping"] * 2 * np.pi * t["f_hz"] * A["duration"])
        print(f"  {t['f_hz']:.0f} Hz (finite-record limit {100 * lim:.2f} %)")
        for key, name, scale in (("zeta_err", "dzeta/zeta", 100.0), ("f_err", "df/f", 1.0)):
            a = np.array([ea[s][key][k] for s in seeds], dtype=float)
            b = np.array([eb[s][key][k] for s in seeds], dtype=float)
            ok = np.isfinite(a) & np.isfinite(b)
            a, b = a[ok], b[ok]
            (ra, sa), (rb, sb) = _rms_se(a), _rms_se(b)
            dms = b ** 2 - a ** 2                      # paired difference of the squared errors
            d_rms = rb - ra
            se_rms = float(np.std(dms, ddof=1) / np.sqrt(a.size) / (ra + rb))
            dm = b - a
            u = "%" if scale == 100 else ""
            print(f"    {name:<10s} RMS A {scale * ra:.3g} ± {scale * sa:.2g}{u}, "
                  f"B {scale * rb:.3g} ± {scale * sb:.2g}{u}; B − A {scale * d_rms:+.3g} ± {scale * se_rms:.2g}{u}; "
                  f"mean A {scale * a.mean():+.3g}, "
                  f"B {scale * b.mean():+.3g}, B − A {scale * dm.mean():+.3g} ± "
                  f"{scale * dm.std(ddof=1) / np.sqrt(a.size):.2g}{u}; max |A| {scale * np.abs(a).max():.3g}, "
                  f"|B| {scale * np.abs(b).max():.3g}{u}; corr {np.corrcoef(a, b)[0, 1]:.2f}; {a.size} seeds")


if __name__ == "__main__":
    main()
