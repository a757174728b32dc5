"""FMRLC flies the paper's scenarios in process (plant core + controller core, no DDS).

The bounds are what this FMRLC measured on our plant with the default
parameter set of config/fmrlc.yaml (`retuned`: Table II except the inverse
models of Z, theta1 and theta2, see the notes there), with margins; they are not the paper's figures
(measured values in the comments). Each scenario is flown once per module:
payload for its 60 s, operating_region for 80 of its 90 s (the manoeuvre ends
at 60 s; 65-80 s is the hold at 60 m / pi rad): about 55 s of wall time
together here, up to 90 s when the machine is shared.
"""

import numpy as np
import pytest

from quadmanip_bringup.runner import run_in_process
from quadmanip_control.laws.fmrlc import FMRLCController
from quadmanip_control.reference.scenario import load_scenario

CHANNELS = ("X", "Y", "Z", "psi", "theta1", "theta2")


def window_max(result, t0, t1):
    """max |reference - measurement| per channel over t0 <= t < t1, as a dict."""
    series = result.series
    inside = (series.t >= t0) & (series.t < t1)
    return dict(zip(CHANNELS, np.abs(series.tracking_error()[inside]).max(axis=0)))


def saturated_fraction(result, t0, t1):
    series = result.series
    inside = (series.t >= t0) & (series.t < t1)
    return float(np.nanmean(series.mixer_saturated[inside]))


@pytest.fixture(scope="module")
def payload_run():
    return run_in_process(load_scenario("payload"), FMRLCController.from_config())


@pytest.fixture(scope="module")
def region_run():
    return run_in_process(load_scenario("operating_region"), FMRLCController.from_config(), duration_s=80.0)


def report(result, windows):
    for t0, t1 in windows:
        errors = window_max(result, t0, t1)
        print(f"{result.scenario} {t0:4.0f}-{t1:4.0f} s max|e|: "
              + ", ".join(f"{k} {v:.4f}" for k, v in errors.items())
              + f"; mixer saturated {saturated_fraction(result, t0, t1):.2f}")


def test_payload_is_flown_stably_and_the_weight_is_learned(payload_run):
    report(payload_run, [(0, 10), (10, 20), (15, 20), (20, 30), (30, 40), (40, 50), (50, 60)])
    assert payload_run.stable and payload_run.sim_time_s == pytest.approx(60.0)
    # No weight offset: the zero rule base starts at zero thrust and the vehicle falls
    # (measured 1.05 m below the reference; 4.79 m with Table II's Z g_ye) until the
    # learning has found the weight.
    fall = window_max(payload_run, 0.0, 10.0)["Z"]
    assert 0.5 < fall < 2.0
    assert window_max(payload_run, 9.0, 10.0)["Z"] < 0.15  # at the end of the manoeuvre


def test_payload_tracking_after_the_manoeuvre(payload_run):
    settled = window_max(payload_run, 12.0, 20.0)  # what the graph test asks of every channel: < 0.1
    # measured: theta1 0.021 rad (0.385 with Table II's theta1 inverse model), Z 0.046 m
    assert max(settled.values()) < 0.08, settled
    errors = window_max(payload_run, 15.0, 20.0)
    # measured: X 0.0026, Y 0.0057, Z 0.044, psi 0.0006, theta1 0.012, theta2 0.0020
    bounds = {"X": 0.02, "Y": 0.03, "Z": 0.1, "psi": 0.01, "theta1": 0.04, "theta2": 0.01}
    for channel, bound in bounds.items():
        assert errors[channel] < bound, (channel, errors[channel])


def test_payload_error_while_holding(payload_run):
    transient = window_max(payload_run, 20.0, 30.0)  # the pick: measured theta2 0.29, theta1 0.20, Y 0.13
    assert max(transient.values()) < 0.45, transient
    errors = window_max(payload_run, 30.0, 40.0)  # holding the 100 g payload, after the pick transient
    # measured: X 0.0042, Y 0.026, Z 0.045, psi 0.0099, theta1 0.011, theta2 0.0033; mixer saturated 25 %
    bounds = {"X": 0.015, "Y": 0.045, "Z": 0.08, "psi": 0.02, "theta1": 0.03, "theta2": 0.015}
    for channel, bound in bounds.items():
        assert errors[channel] < bound, (channel, errors[channel])
    assert saturated_fraction(payload_run, 30.0, 40.0) < 0.5
    placed = window_max(payload_run, 45.0, 60.0)  # after placing the payload at 40 s
    # measured: X 0.0025, Y 0.15, Z 0.038, psi 0.010, theta1 0.0056, theta2 0.014; mixer saturated 57 %.
    # Y is a regression of the theta1/theta2 retune (Table II's joint models: Y 0.007, saturated 20 %):
    # Y oscillates after the place with the mixer saturating more and more (37 % in 40-50 s, 61 % in
    # 50-60 s); measured, not tuned away (this window is not tuning data), see config/fmrlc.yaml.
    bounds = {"X": 0.01, "Y": 0.25, "Z": 0.08, "psi": 0.02, "theta1": 0.02, "theta2": 0.03}
    for channel, bound in bounds.items():
        assert placed[channel] < bound, (channel, placed[channel])
    assert saturated_fraction(payload_run, 45.0, 60.0) < 0.8


def test_operating_region_60_m_and_pi_rad(region_run):
    report(region_run, [(0, 10), (10, 60), (60, 65), (65, 80)])
    assert region_run.stable and region_run.sim_time_s == pytest.approx(80.0)
    # measured: X 0.046, Y 0.049, psi 0.0008, Z 2.84 (climbing at up to 1.9 m/s; the
    # reference model alone lags tau_c * v = 2.8 m), theta1 0.25, theta2 0.19
    moving = window_max(region_run, 10.0, 60.0)
    assert moving["X"] < 0.08 and moving["Y"] < 0.08 and moving["psi"] < 0.005, moving
    assert moving["Z"] < 4.0 and moving["theta1"] < 0.4 and moving["theta2"] < 0.3, moving
    held = window_max(region_run, 65.0, 80.0)  # at 60 m, 60 m, 60 m and pi, pi rad
    # measured: X 0.0064, Y 0.0061, Z 0.046, psi 0.0005, theta1 0.0015, theta2 0.0033; saturated 4 %
    # (90 s flight: 80-90 s X 0.0084, final errors all < 0.04, Z the largest)
    bounds = {"X": 0.02, "Y": 0.015, "Z": 0.08, "psi": 0.005, "theta1": 0.01, "theta2": 0.01}
    for channel, bound in bounds.items():
        assert held[channel] < bound, (channel, held[channel])
    assert saturated_fraction(region_run, 65.0, 80.0) < 0.4  # measured 0.03-0.14 (plant revisions)
