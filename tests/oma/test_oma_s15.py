"""The virtual S15 record of issue 4 through the default estimator with automatic settings (issue 13), slow:
its damping errors at the finite-record limit and its frequency errors within their Fisher errors.
docs/oma.md (S15 seed study) has the 30-seed comparison with the issue-4 estimator."""

import numpy as np
import pytest

from fsikit.examples import example_path
from fsikit.oma.identify import Options, identify
from fsikit.qtf.case import load_qtf_case
from fsikit.qtf.virtual import simulate

pytestmark = pytest.mark.slow

T = 60.0


def test_s15_default_estimator_at_the_finite_record_limit():
    """Seeds 1-5 (60 s, 7 points, 40 dB, the acceptance record of issue 4): both in-band modes by the Whittle
    estimator, RMS damping error over the 10 estimates <= 1.4 x the finite-record limit 1/sqrt(sigma T)
    (issue 13's bound; 6.9-7.1 % here), every |f error| <= 3 x its reported Fisher error."""
    case = load_qtf_case(str(example_path("qtf_s15.toml")))
    dz, lim = [], []
    for seed in range(1, 6):
        v = simulate(case, T, 51200.0, 7, 40.0, seed)
        truth = sorted((m for m in v.modes if 12000.0 <= m["f_hz"] <= 18000.0), key=lambda m: m["f_hz"])
        r = identify(v.y, v.fs, Options(band=(12000.0, 18000.0), lags="auto", window="auto", max_order="auto",
                                        per_point=False, blocks=0))
        modes = sorted(r.modes, key=lambda m: m.f_hz)
        assert len(modes) == len(truth) == 2
        for m, t in zip(modes, truth):
            assert m.estimator == "whittle"
            assert abs(m.f_hz - t["f_hz"]) <= 3 * m.f_std_hz
            dz.append(m.damping / t["damping"] - 1)
            lim.append(1 / np.sqrt(t["damping"] * 2 * np.pi * t["f_hz"] * T))
    assert np.sqrt(np.mean(np.square(dz))) <= 1.4 * np.sqrt(np.mean(np.square(lim)))
