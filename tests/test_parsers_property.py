"""Property tests: arbitrary input to the URDF-loop parser and the scenario parser
never raises anything but a CcrobotError subclass."""

from __future__ import annotations

import re

import hypothesis.strategies as st
from hypothesis import HealthCheck, given, settings

from ccrobot.errors import CcrobotError
from ccrobot.experiments.config import SCHEMA, load_scenario_text, parse_set_options
from ccrobot.model.loader import robot_directory
from ccrobot.model.robot import RobotModel
from ccrobot.model.urdf import parse_robot_description

SRC = (robot_directory() / "planar_4rrr.urdf").read_text()
ATTR = re.compile(r'(\w+)="([^"]*)"')
ATTRS = list(ATTR.finditer(SRC))

values = st.one_of(
    st.text(max_size=12),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(
        [
            "",
            "0",
            "-1",
            "1e400",
            "nan",
            "1 2",
            "a b c",
            "0 0 0",
            "revolute",
            "fixed",
            "prismatic",
            "base",
        ]
    ),
)


@settings(
    max_examples=150, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(st.lists(st.tuples(st.integers(0, len(ATTRS) - 1), values), min_size=1, max_size=4))
def test_mutated_urdf_attributes_raise_only_ccrobot_errors(mutations):
    text = SRC
    for idx, val in sorted(mutations, key=lambda m: -ATTRS[m[0]].start()):
        m = ATTRS[idx]
        text = (
            text[: m.start(2)]
            + val.replace('"', "").replace("<", "").replace("&", "")
            + text[m.end(2) :]
        )
    try:
        RobotModel(parse_robot_description(text, "mutated.urdf"))
    except CcrobotError:
        pass


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.text(max_size=300))
def test_arbitrary_text_urdf_raises_only_ccrobot_errors(text):
    try:
        parse_robot_description(text, "fuzz.urdf")
    except CcrobotError:
        pass


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.integers(10, len(SRC)))
def test_truncated_urdf_raises_only_ccrobot_errors(n):
    try:
        RobotModel(parse_robot_description(SRC[:n], "truncated.urdf"))
    except CcrobotError:
        pass


toml_scalars = st.one_of(
    st.integers(-(10**6), 10**6).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(
        lambda f: repr(f).replace("inf", "inf").replace("nan", "nan")
    ),
    st.booleans().map(lambda b: "true" if b else "false"),
    st.text(alphabet="abcxyz_ ", max_size=8).map(lambda s: f'"{s}"'),
    st.lists(st.floats(-1e3, 1e3, allow_nan=False), max_size=4).map(str),
    st.lists(
        st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=3), max_size=3
    ).map(str),
)
keys = st.one_of(
    st.sampled_from(sorted(SCHEMA)), st.text(alphabet="abcdefghijklmnop._", min_size=1, max_size=20)
)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.dictionaries(keys, toml_scalars, max_size=5))
def test_scenario_parser_raises_only_ccrobot_errors(entries):
    try:
        parse_set_options([f"{k}={v}" for k, v in entries.items()])
    except CcrobotError:
        pass
    lines = []
    for k, v in entries.items():
        if all(part.isidentifier() for part in k.split(".")):
            lines.append(f"{k} = {v}")
    try:
        load_scenario_text("\n".join(lines), "fuzz.toml")
    except CcrobotError:
        pass


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.text(max_size=200))
def test_arbitrary_toml_text_raises_only_ccrobot_errors(text):
    try:
        load_scenario_text(text, "fuzz.toml")
    except CcrobotError:
        pass
