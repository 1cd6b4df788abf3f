"""Figures of an identification: spectra (Figs. I.14-I.15), stabilisation (I.17), MAC (I.18), shapes (I.19)."""

from __future__ import annotations

import numpy as np

from fsikit.oma import polymax, shapes, spectra

__all__ = ["fig_half_full", "identify_figures"]


def fig_half_full(f, half, full, welch_f=None, welch_p=None, fmin=None, fmax=None, title="tip"):
    """Amplitude and phase of the half and full spectra (thesis Figs. I.14 and I.15)."""
    import matplotlib.pyplot as plt

    sel = np.ones(f.size, bool) if fmin is None else (f >= fmin) & (f <= fmax)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True)
    a1.semilogy(f[sel], np.abs(half[sel]), "r", lw=0.8, label="half spectrum S+ (Eq. I.48)")
    a1.semilogy(f[sel], np.abs(full[sel]), "b", lw=0.8, label="full spectrum S (Eq. I.49)")
    if welch_f is not None:
        ws = np.ones(welch_f.size, bool) if fmin is None else (welch_f >= fmin) & (welch_f <= fmax)
        a1.semilogy(welch_f[ws], np.abs(welch_p[ws]), "0.5", lw=0.6, label="Welch (scaled)")
    a1.set_ylabel("amplitude [m²]")
    a1.legend(fontsize=7)
    a1.set_title(f"Displacement spectra at {title} (Figs. I.14-I.15)")
    a2.plot(f[sel], np.degrees(np.angle(half[sel])), "r", lw=0.8, label="half spectrum")
    a2.plot(f[sel], np.degrees(np.angle(full[sel])), "b", lw=0.8, label="full spectrum")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    a2.legend(fontsize=7)
    return fig


def identify_figures(rec, res, opts, model_modes=(), target=None) -> dict:
    """All PNGs of ``fsikit oma identify``: name -> figure."""
    figs = {}
    ref = int(res.spectra.refs[0])
    y = rec.y[ref:ref + 1]
    st = res.settings
    lags, window, band = (opts.lags, opts.window, opts.band) if st is None else (st.lags * st.decimation, st.window,
                                                                                  st.band)    # lags of rec.fs
    f, Sp, S = spectra.correlogram(y, rec.fs, lags, window, [0], band)
    nper = min(lags, y.shape[1])
    fw, Pw = spectra.welch(y, rec.fs, nper, [0], band=band)
    # Welch one-sided density -> correlogram discrete scaling: S = P fs / 2
    lo, hi = band
    if res.modes and target is not None:
        fm = res.modes[target].f_hz
        bw = max(30 * abs(res.modes[target].lam_windowed.real) / np.pi, 20 * rec.fs / lags)
        lo, hi = fm - bw, fm + bw
    figs["spectra_half_full.png"] = fig_half_full(f, Sp[:, 0, 0], S[:, 0, 0], fw, Pw[:, 0, 0] * rec.fs / 2, lo, hi,
                                                  title=f"point {ref + 1}")
    sel = [polymax.Pole(m.orders, m.lam_windowed, m.lam, m.f_hz, m.damping, np.ones(1), "s") for m in res.modes]
    name = "SSI-cov" if getattr(res, "detector", "polymax") == "ssi" else "PolyMAX"
    figs["stabilisation.png"] = polymax.plot_stabilisation(res.stab, res.spectra.f, res.spectra.half[:, ref, 0], sel,
                                                           title=f"Stabilisation diagram ({name})")
    if res.modes:
        V = np.array([m.shape_complex for m in res.modes])
        sc, unit = polymax.frequency_unit(res.stab.band)
        labels = [f"{m.f_hz / sc:.{3 if sc > 1 else 2}f} {unit}" for m in res.modes]
        figs["automac.png"] = shapes.plot_mac(shapes.mac(V), labels, title="autoMAC of identified modes (Fig. I.18)")
        ref_shapes: list[np.ndarray | None] = []
        for m in res.modes:
            t = min(model_modes, key=lambda q: abs(q["f_hz"] - m.f_hz)) if model_modes else None
            ref_shapes.append(np.array(t["shape"]) if t is not None and len(t.get("shape", [])) == m.shape.size
                              else None)
        if model_modes and all(r is not None for r in ref_shapes):
            Mm = shapes.mac(V, np.array(ref_shapes))
            mf = [min(model_modes, key=lambda q: abs(q["f_hz"] - m.f_hz))["f_hz"] for m in res.modes]
            figs["mac_model.png"] = shapes.plot_mac(Mm, labels, [f"model {r:.0f}" for r in mf],
                                                    title="MAC identified vs model")
        x = rec.x * 1e3 if np.ptp(rec.x) < 1 else rec.x
        figs["mode_shapes.png"] = shapes.plot_shapes(x, [m.shape for m in res.modes], labels, ref_shapes,
                                                     title="Identified mode shapes (Fig. I.19)")
    return figs
