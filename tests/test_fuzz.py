"""Fuzz tests of the input parsers (issue 31): random track strings, option values and study / UQ
specs give either a valid object or the parser's own one-line error, never another exception."""

from __future__ import annotations

import math
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from railmbs.stability import CriticalSpeedOptions
from railmbs.study import StudyError, study_from_dict
from railmbs.track import parse_track
from railmbs.track.route import RouteError
from railmbs.uq import UncertaintyError, uq_from_dict

# derandomize: the same examples on every run and machine, so CI cannot fail on a new draw (a search
# with fresh draws: HYPOTHESIS_RANDOM=1 python -m pytest tests/test_fuzz.py)
SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                    derandomize=not os.environ.get("HYPOTHESIS_RANDOM"))

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                    st.sampled_from([0.0, -1.0, 1e-9, 0.0015, 0.15, 600.0, 1e5]))
words = st.text(alphabet="abcdefghijklmnopqrstuvwxyzRhSTCdir_=:,+/.-0123456789 ", max_size=12)
value_text = st.one_of(numbers.map(repr), numbers.map(str), words, st.sampled_from(["left", "right", "", "nan"]))


@st.composite
def track_strings(draw):
    kind = draw(st.sampled_from(["straight", "curve", "entry", "Curve", "bend", ""]))
    keys = draw(st.lists(st.sampled_from(["R", "h", "dir", "ST", "TC", "CC", "x"]), max_size=5))
    text = kind + (":" + ",".join(f"{k}={draw(value_text)}" for k in keys) if keys or draw(st.booleans()) else "")
    if draw(st.booleans()):
        irr = draw(st.sampled_from(["sin", "fra", "erri", "noise"]))
        ikeys = draw(st.lists(st.sampled_from(["lateral", "vertical", "wavelength", "class", "level", "seed",
                                               "directions", "length", "ds", "start", "fade_in", "wavelength_min",
                                               "wavelength_max", "cross_level", "q"]), max_size=4))
        vals = {"class": st.sampled_from(["1", "5", "6", "9", "x"]), "level": st.sampled_from(["low", "high", "m"]),
                "directions": st.sampled_from(["lateral", "lateral/vertical", "cross_level", "up"]),
                # lengths and steps within what a run can hold: sizes are checked separately below
                "length": st.sampled_from(["100", "2000", "-5", "0", "x"]), "ds": st.sampled_from(["0.1", "0.5",
                                                                                                   "-1", "0", "y"])}
        text += "+" + irr + ":" + ",".join(f"{k}={draw(vals.get(k, value_text))}" for k in ikeys)
    return text


@SETTINGS
@given(st.one_of(track_strings(), st.text(max_size=40)))
def test_track_strings_parse_or_raise_route_error(text):
    try:
        route = parse_track(text)
    except RouteError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert route.sections


option_values = st.one_of(numbers, st.booleans(), st.text(max_size=6), st.none(),
                          st.lists(numbers, max_size=3), st.sampled_from(["auto", "implicit", "dopri5", "hold"]))
OPTION_NAMES = ["resolution", "speed_step", "t_run", "decay_threshold", "steady_tolerance", "confirm_runs", "t_sustain",
                "rtol", "atol", "ramp_rates", "ramp_refine", "ramp_record", "disturbance", "max_extensions", "v_min",
                "extended", "solver", "step", "step_tolerance"]


@SETTINGS
@given(st.dictionaries(st.sampled_from(OPTION_NAMES), option_values, max_size=4))
def test_critical_speed_options_are_valid_or_a_value_error_naming_the_option(kw):
    try:
        opt = CriticalSpeedOptions(**kw)
    except ValueError as exc:
        msg = str(exc)
        assert any(name in msg for name in kw), msg
        return
    assert opt.resolution > 0 and opt.t_run > 0 and opt.v_min > 0 and math.isfinite(opt.disturbance)


toml_scalars = st.one_of(numbers.filter(lambda v: not (isinstance(v, float) and math.isnan(v))), st.booleans(),
                         st.text(max_size=8))
toml_values = st.recursive(toml_scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                                   st.dictionaries(st.text(max_size=6), inner,
                                                                                   max_size=3)), max_leaves=6)


@st.composite
def study_specs(draw):
    spec = {}
    if draw(st.booleans()) or True:
        spec["study"] = draw(st.one_of(
            st.fixed_dictionaries({"tracks": st.one_of(st.lists(track_strings(), max_size=2), toml_values)},
                                  optional={"methods": st.one_of(st.lists(st.sampled_from(
                                      ["continuation", "orbit", "linear", "shooting"]), max_size=2), toml_values),
                                      "name": toml_values, "five_objects": toml_values}),
            toml_values))
    spec["vehicles"] = draw(st.one_of(
        st.lists(st.fixed_dictionaries({"target": st.sampled_from(["cooperrider:wickens_a_flanged", "cooperrider:x",
                                                                   "nofamily:x", "", "missing.py"])},
                                       optional={"params": st.one_of(st.dictionaries(
                                           st.sampled_from(["clearance", "ky", "mu", "zz"]), toml_values, max_size=2),
                                           toml_values), "label": toml_values, "options": toml_values}),
                 max_size=2),
        toml_values))
    if draw(st.booleans()):
        spec["options"] = draw(st.one_of(st.dictionaries(st.sampled_from(OPTION_NAMES + ["v_max", "v_start", "zz"]),
                                                         option_values, max_size=3), toml_values))
    if draw(st.booleans()):
        spec["grid"] = draw(st.one_of(st.dictionaries(st.sampled_from(["clearance", "ky", "zz"]), toml_values,
                                                      max_size=2), toml_values))
    return spec


@SETTINGS
@given(study_specs())
def test_study_specs_parse_or_raise_study_error(data):
    try:
        spec = study_from_dict(data)
    except StudyError as exc:
        assert str(exc)
        return
    assert spec.points()


@st.composite
def uq_specs(draw):
    return {
        "uq": draw(st.one_of(st.fixed_dictionaries({}, optional={
            "method": st.sampled_from(["chaos", "monte_carlo", "lhs", "saltelli", "x"]),
            "quantity": st.sampled_from(["v_linear", "v_nonlinear", "x"]), "samples": toml_values,
            "orders": toml_values, "tol": toml_values, "seed": toml_values, "name": toml_values}), toml_values)),
        "model": draw(st.one_of(st.fixed_dictionaries({"target": st.sampled_from(
            ["cooperrider:wickens_a_flanged", "cooperrider:x", "uq_wheelset:x"])}, optional={
            "track": st.one_of(track_strings(), toml_values), "search": st.sampled_from(["linear", "orbit", "x"]),
            "options": toml_values, "params": toml_values}), toml_values)),
        "uncertain": draw(st.one_of(st.dictionaries(st.sampled_from(["ky", "kpsi", "zz"]), st.one_of(
            st.fixed_dictionaries({"dist": st.sampled_from(["uniform", "normal", "relative", "x"])}, optional={
                "low": toml_values, "high": toml_values, "mean": toml_values, "std": toml_values,
                "nominal": toml_values, "fraction": toml_values, "unit": toml_values}), toml_values), max_size=2),
            toml_values)),
    }


@SETTINGS
@given(uq_specs())
def test_uq_specs_parse_or_raise_uncertainty_error(data):
    try:
        spec = uq_from_dict(data)
    except UncertaintyError as exc:
        assert str(exc)
        return
    assert spec.parameters


@pytest.mark.parametrize("text", ["straight+fra:class=5,length=1e9", "straight+sin:lateral=0.001,ds=1e-9",
                                  "straight+erri:level=high,length=1e7,ds=1e-4"])
def test_an_irregularity_too_large_to_sample_is_an_error(text):
    """Sizes are checked before sampling: a 1e9 m track or a 1e-9 m step would take all memory."""
    with pytest.raises(RouteError, match="samples"):
        parse_track(text)


def test_a_sinusoid_with_a_zero_step_is_an_error():
    """sin:...,ds=0 raised ZeroDivisionError (ds was not checked for sinusoids)."""
    with pytest.raises(RouteError, match=r"ds must be positive \(m\)"):
        parse_track("straight+sin:lateral=0.001,ds=0")
