"""``fsikit oma simulate`` (virtual vibrometer experiment) and ``fsikit oma identify`` (OMA of a record)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fsikit.cli.common import Context, LazyModule, add_case_args, add_output_args, area, examples_epilog, load
from fsikit.errors import InputError
from fsikit.io.budget import plan

np = LazyModule("numpy")

TRUTH = "true_poles.json"   # written by simulate; read by identify only with --truth


def register(sub) -> None:
    s2 = area(sub, "oma", "operational modal analysis (thesis §I.4.2)",
              description="Operational modal analysis (§I.4.2): `simulate` writes a virtual vibrometer "
                          "record of the tuning fork under a random load; `identify` estimates the modes "
                          "(frequency, damping, shape) of a record: PolyMAX on its correlation half-spectra or "
                          "covariance-driven SSI, refined by a Whittle fit of the modal spectrum or a "
                          "half-spectrum fit, with block uncertainties.")

    sim = s2.add_parser("simulate", help="virtual vibrometer record of the tuning fork under random load",
                        description="Virtual vibrometer record of the tuning fork under random load\n"
                                    "(record.h5 or .npz and true_poles.json under --out).\n\n"
                                    "Load scale: white in --excitation-band with the case's one-sided PSD\n"
                                    "excitation.c0 per load point [N^2/Hz]. qtf_s15 sets 1 N^2/Hz, a unit scale\n"
                                    "under which the tip displacement has a standard deviation of about 1.7 m;\n"
                                    "displacements scale with sqrt(c0) (--set excitation.c0=1e-18: about 1.7 nm).\n"
                                    "Identified frequencies, damping and shapes do not depend on this scale.",
                        epilog=examples_epilog(["fsikit oma simulate qtf_s15 --duration 10 --out out/rec",
                                                "fsikit oma simulate qtf_s15 --points 3 --snr-db 30 --seed 2 "
                                                "--format npz --out out/rec3"]))
    add_case_args(sim)
    add_output_args(sim, out_help="write record.h5 (or .npz), true_poles.json and result.json here "
                                   "(no default: required)")
    sim.add_argument("--duration", type=float, default=60.0, help="record length [s]")
    sim.add_argument("--fs", type=float, default=51200.0, help="sampling frequency [Hz]")
    sim.add_argument("--points", type=int, default=7, help="vibrometer points on prong 1, point 1 at the tip")
    sim.add_argument("--snr-db", type=float, default=40.0, help="SNR at the tip [dB] (sensor noise floor)")
    sim.add_argument("--seed", type=int, default=1, help="random seed")
    sim.add_argument("--excitation-band", type=float, nargs=2, default=(12000.0, 18000.0), metavar=("LO", "HI"),
                     help="band of the white load [Hz], the speakers' band")
    sim.add_argument("--format", choices=("h5", "npz"), default="h5", help="record file format")
    sim.set_defaults(_fn=_simulate)

    idf = s2.add_parser("identify", help="identify modes of a record (.h5/.npz/.csv/.uff)",
                        description="Identify the modes (frequency, damping, shape) of a record (.h5/.npz/.csv/.uff).",
                        epilog=examples_epilog(["fsikit oma identify out/rec/record.h5 --out out/oma",
                                                "fsikit oma identify out/rec/record.h5 --band 15000 16500 "
                                                "--estimator polymax --json"]))
    idf.add_argument("record", type=Path, help="record file")
    add_output_args(idf)
    idf.add_argument("--band", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                     help="fitted band [Hz] (default: 0 .. fs/2, the whole record)")
    idf.add_argument("--lags", default="auto", help="positive correlation lags L (Eq. I.47), or auto (default)")
    idf.add_argument("--window", default="auto", help="lag window: exp:P (ends at P), hann, rect, or auto (default)")
    idf.add_argument("--max-order", default="auto", help="highest model order, or auto (default)")
    idf.add_argument("--min-order", type=int, default=1, help="lowest model order")
    idf.add_argument("--refs", default="1", help="reference channels, 1-based, comma separated, or 'all'")
    idf.add_argument("--blocks", type=int, default=4, help="independent blocks for the damping uncertainty")
    idf.add_argument("--block-rows", type=int, default=None, help="SSI block rows (default: automatic)")
    idf.add_argument("--no-refine", action="store_true", help="report the PolyMAX poles without refinement")
    idf.add_argument("--no-decimate", action="store_true",
                     help="analyse the record at its own fs (default, with automatic lags: a record sampled far "
                          "above its content is analysed at fs / q, its Fourier lines below the new Nyquist "
                          "frequency kept exactly)")
    idf.add_argument("--estimator", choices=("whittle", "halfspectrum", "polymax", "ssi"), default="whittle",
                     help="final f/damping: Whittle ML of the modal spectrum on the periodogram, "
                          "half-spectrum fit, PolyMAX with the window correction, or covariance-driven SSI")
    idf.add_argument("--response", choices=("auto", "free", "displacement", "velocity", "acceleration"),
                     default="auto",
                     help="what the channels measure, for the Whittle estimator's modal model (residue phases tied "
                          "to the poles; all channels' periodogram matrix): auto = the likeliest, free = untied, "
                          "projections only (mixed units)")
    idf.add_argument("--fs", type=float, default=None,
                     help="sampling frequency [Hz] of a CSV without time column (default: from the time column)")
    idf.add_argument("--truth", type=Path, default=None, metavar="FILE",
                     help="true_poles.json of oma simulate: adds the errors to the model to the output (default: none)")
    idf.add_argument("--point-mode", type=float, default=None, metavar="F_HZ",
                     help="mode of the per-point table (default: the mode with the largest peak)")
    idf.set_defaults(_fn=_identify)


def _simulate(args: argparse.Namespace, ctx: Context) -> dict:
    from fsikit.oma.records import Record, write_record
    from fsikit.qtf.case import QtfCase
    from fsikit.qtf.virtual import simulate

    case = load(args, QtfCase)
    if ctx.out is None:
        raise InputError("simulate writes a record: give --out DIR", field="--out")
    if args.points < 1:
        raise InputError(f"must be >= 1, got {args.points}", field="--points")
    if not 0 <= args.seed < 2**63:
        raise InputError(f"must be an integer from 0 to 2^63 - 1, got {args.seed}", field="--seed")
    if not (args.duration > 0):
        raise InputError(f"must be > 0, got {args.duration:g}", field="--duration")
    if not (args.fs > 0):
        raise InputError(f"must be > 0, got {args.fs:g}", field="--fs")
    # peak memory ~ 32 B per point and sample + 8 B per sample (207 B/sample measured at 7 points),
    # time ~ 5e-7 s per point and sample on the loaded 2-core machine (docs/io.md)
    ns = args.duration * args.fs
    plan(f"simulating {args.duration:g} s at {args.fs:g} Hz on {args.points} points",
         nbytes=ns * (32 * args.points + 8), seconds=10 + 5e-7 * ns * args.points, field="--duration",
         change="a shorter --duration, a lower --fs or fewer --points")
    v = simulate(case, args.duration, args.fs, args.points, args.snr_db, args.seed, tuple(args.excitation_band),
                 progress=lambda it: ctx.progress(it, desc="synthesis"))
    rec = Record(v.y, v.fs, v.x, "m")
    name = f"record.{args.format}"
    with ctx.atomic(name) as tmp:
        write_record(tmp, rec, attrs={"seed": args.seed, "snr_db": args.snr_db})
    truth = {"fs": v.fs, "x_m": v.x, "points": list(range(1, v.x.size + 1)), "noise_std_m": v.noise_std,
             "seed": v.seed, "excitation_band_hz": list(v.band), "duration_s": args.duration,
             "modes": [m for m in v.modes if v.band[0] <= m["f_hz"] <= v.band[1]], "all_modes": v.modes}
    ctx.json_file(TRUTH, truth)
    ctx.log(f"record {ctx.out / name}: {v.y.shape[0]} points x {v.y.shape[1]} samples at {v.fs:g} Hz")
    for m in truth["modes"]:
        ctx.log(f"  model pole {m['family']} {m['index']}: f = {m['f_hz']:.4f} Hz, zeta = {m['damping']:.4e}, "
                f"Q = {m['q']:.1f}")
    return {"record": str(ctx.out / name), "truth": str(ctx.out / TRUTH), "modes": truth["modes"],
            "noise_std_m": v.noise_std}


# library parameter -> command-line flag, for the one-line error message
FLAGS = {"band": "--band", "lags": "--lags", "window": "--window", "max_order": "--max-order", "refs": "--refs",
         "estimator": "--estimator", "blocks": "--blocks", "block_rows": "--block-rows", "y": "record"}


def _refs(text: str, n: int) -> tuple[int, ...]:
    if text.strip().lower() == "all":
        return tuple(range(n))
    try:
        r = tuple(int(v) - 1 for v in text.split(",") if v.strip())
    except ValueError:
        raise InputError(f"expected channel numbers like 1,2 or 'all', got {text!r}", field="--refs") from None
    if not r:
        raise InputError("empty reference list", field="--refs")
    return tuple(sorted(set(r)))


def _int_or_auto(text: str, flag: str) -> int | str:
    if str(text).strip().lower() == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise InputError(f"expected an integer or auto, got {text!r}", field=flag) from None


def _options(args: argparse.Namespace, channels: int):
    from fsikit.oma.identify import Options
    from fsikit.oma.spectra import parse_window

    window = "auto" if args.window.strip().lower() == "auto" else parse_window(args.window)
    if args.truth is not None and not args.truth.is_file():
        raise InputError("no such file", field="--truth")
    if args.fs is not None and not (args.fs > 0 and np.isfinite(args.fs)):
        raise InputError(f"must be > 0, got {args.fs:g}", field="--fs")
    return Options(band=None if args.band is None else (args.band[0], args.band[1]),
                   lags=_int_or_auto(args.lags, "--lags"), window=window,
                   max_order=_int_or_auto(args.max_order, "--max-order"), min_order=args.min_order,
                   refs=_refs(args.refs, channels), refine=not args.no_refine, blocks=args.blocks,
                   estimator=args.estimator, block_rows=args.block_rows, response=args.response,
                   decimate=not args.no_decimate)


def _flagged(exc: InputError) -> InputError:
    return InputError(exc.message, field=None if exc.field is None else FLAGS.get(exc.field, exc.field))


def _num(v) -> float | None:
    """A number for JSON: None (null) where it is not finite."""
    return float(v) if v is not None and np.isfinite(v) else None


def _mode_json(m, model_modes) -> dict:
    std = _num(m.damping_std)
    d = {"f_hz": m.f_hz, "damping": m.damping, "q": m.q, "shape": m.shape.tolist(),
         "damping_std": std, "f_std_hz": _num(m.f_std_hz),
         "q_std": _num(m.damping_std / (2 * m.damping ** 2)) if std is not None else None,
         "estimator": m.estimator, "note": m.note, "std_note": m.std_note,
         "detector": m.detector, "damping_detector": m.damping_detector, "f_detector_hz": m.f_detector_hz,
         "damping_polymax": _num(m.damping_polymax), "f_polymax_hz": _num(m.f_polymax_hz), "stable_orders": m.orders,
         "damping_halfspectrum": _num(m.damping_halfspectrum),
         "damping_std_blocks": _num(m.damping_std_blocks),
         "mpc": m.mpc, "pole_re": m.lam.real, "pole_im": m.lam.imag}
    if d["damping_halfspectrum"] is None:
        d["damping_halfspectrum_note"] = "only with --estimator halfspectrum (the half-spectrum fit did not run)"
    if d["damping_std_blocks"] is None:
        d["damping_std_blocks_note"] = "fewer than 2 blocks found the mode (or --blocks 0, or a record too short)"
    if model_modes and len(model_modes[0].get("shape", [])) == m.shape.size:
        from fsikit.oma.shapes import mac

        t = min(model_modes, key=lambda q: abs(q["f_hz"] - m.f_hz))
        d["mac_to_model"] = float(mac(m.shape, np.array(t["shape"]))[0, 0])
        d["model"] = {k: t[k] for k in ("family", "index", "f_hz", "damping", "q")}
        d["f_rel_error"] = m.f_hz / t["f_hz"] - 1
        d["damping_rel_error"] = m.damping / t["damping"] - 1
    return d


def _truth(path: Path | None) -> list:
    if path is None:
        return []
    try:
        truth = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"cannot read the truth file: {exc}", field="--truth") from None
    if not isinstance(truth, dict):
        return []
    modes = truth.get("all_modes", truth.get("modes", []))
    if not (isinstance(modes, list) and all(isinstance(m, dict) for m in modes)):
        raise InputError('"modes" (or "all_modes") must be a list of mode tables', field="--truth")
    return modes


def _no_mode_warning(st, fs: float, auto_lags: bool) -> str:
    """Why an identification can come back empty, and what to try."""
    secs = st.lags * st.decimation / fs          # lags of the analysed record (fs / decimation)
    where = (f"no mode found in {st.band[0]:g}-{st.band[1]:g} Hz with {st.lags} lags ({secs:.3g} s), "
             f"window {st.window}, orders up to {st.max_order}")
    if auto_lags:
        return where + ": no pole stabilised; widen --band or raise --max-order"
    return (where + ": lags far longer than a mode's decay time 4/sigma leave only noise in its half spectrum, "
            "and much shorter ones smear it; try --lags auto --window auto --max-order auto")


def _declared_response(opts, rec):
    """``--response auto`` on a record that declares its unit: the response that unit names (settings say so)."""
    from dataclasses import replace

    from fsikit.oma.options import response_of_units

    if opts.response != "auto" or not rec.units_declared:
        return opts
    r = response_of_units(rec.units)
    if r is None:
        return replace(opts, response_source=f"the likeliest of the three (the declared unit {rec.units!r} names "
                                             "no response)")
    return replace(opts, response=r.value, response_source=f"the record's declared unit {rec.units!r}")


def _identify(args: argparse.Namespace, ctx: Context) -> dict:
    from fsikit.oma import figures as rf
    from fsikit.oma.identify import check_options, identify
    from fsikit.oma.records import read_record, record_info

    info = record_info(args.record)
    try:
        if info is not None:              # every option checked before a (big) record is read
            check_options(info[0], info[1], info[2], _options(args, info[0]))
        rec = read_record(args.record, fs=args.fs)
        opts = _declared_response(_options(args, rec.y.shape[0]), rec)
        model_modes = _truth(args.truth)
        res = identify(rec.y, rec.fs, opts, progress=lambda it: ctx.progress(it, desc="oma identify"))
    except InputError as exc:
        raise _flagged(exc) from None
    st = res.settings
    assert st is not None, "identify() always reports its settings"
    modes = [_mode_json(m, model_modes) for m in res.modes]
    # per-point table (Table I.4): every mode, or only the one nearest --point-mode
    target = None
    if res.modes:
        if args.point_mode is not None:
            target = int(np.argmin([abs(m.f_hz - args.point_mode) for m in res.modes]))
        else:
            amp = [float(np.abs(res.fit[np.argmin(np.abs(res.spectra.f - m.f_hz)), 0, 0])) for m in res.modes]
            target = int(np.argmax(amp))
    all_points = [{"point": p.point, "mode": p.mode, "mode_f_hz": res.modes[p.mode].f_hz, "f_hz": p.f_hz,
                   "damping": p.damping, "q": p.q, "damping_std": p.damping_std, "damping_detector": p.damping_detector,
                   "x_m": float(rec.x[p.point - 1])} for p in res.points]
    points = [{k: (_num(v) if k in ("damping_std", "damping_detector") else v) for k, v in p.items()}
              for p in all_points if args.point_mode is None or p["mode"] == target]
    if ctx.out is not None:
        ctx.csv("modes.csv", {"f_hz": [m["f_hz"] for m in modes], "damping": [m["damping"] for m in modes],
                              "damping_std": [m["damping_std"] if m["damping_std"] is not None else float("nan")
                                              for m in modes], "q": [m["q"] for m in modes],
                              "mac_to_model": [m.get("mac_to_model", float("nan")) for m in modes]})
        ctx.csv("points.csv", {k: [p[k] for p in all_points]
                               for k in ("point", "x_m", "mode", "mode_f_hz", "f_hz", "damping", "damping_std", "q",
                                         "damping_detector")})
        ctx.json_file("modes.json", {"modes": modes, "points": points})
        ctx.json_file("settings.json", st.as_dict())
        for name, fig in rf.identify_figures(rec, res, opts, model_modes, target).items():
            ctx.figure(name, fig)
    for m in modes:
        extra = f", MAC to model {m['mac_to_model']:.5f}" if "mac_to_model" in m else ""
        std = "n/a" if m["damping_std"] is None else f"{m['damping_std']:.1e}"
        ctx.log(f"mode f = {m['f_hz']:.4f} Hz, zeta = {m['damping']:.4e} +- {std}, "
                f"Q = {m['q']:.0f} ({m['estimator']}){extra}" + (f" -- {m['note']}" if m["note"] else ""))
    for p in points:
        ctx.log(f"  point {p['point']} (mode {p['mode_f_hz']:.1f} Hz): f = {p['f_hz']:.4f} Hz, "
                f"zeta = {p['damping']:.4e}, Q = {p['q']:.0f}")
    ctx.log("settings: " + ", ".join(f"{k} {v}" for k, v in st.as_dict().items() if k != "automatic"))
    for k, rule in st.chosen.items():
        ctx.log(f"  {k} (automatic): {rule}")
    warnings = list(res.warnings) + ([] if modes else [_no_mode_warning(st, rec.fs, "lags" in st.chosen)])
    for w in warnings:
        sys.stderr.write(f"fsikit: warning: {w}\n")
    return {"modes": modes, "points": points, "largest_peak_mode": target, "settings": st.as_dict(),
            "warnings": warnings,
            "record": str(args.record), "fs": rec.fs, "lags": st.lags, "window": str(st.window),
            "window_decay_rate": st.beta, "band": list(st.band), "max_order": st.max_order,
            "estimator": opts.estimator if opts.refine or opts.estimator == "ssi" else "polymax",
            "detector": res.detector}
