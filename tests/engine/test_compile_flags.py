"""Engine structure checks: ``CCROBOT_COMPILE_OPT`` (part of the cache key) and the controller spec."""

from __future__ import annotations

from ccrobot.engine.loop import ENGINE_FLAGS, OPT_ENV, engine_flags


def test_default_and_chosen_levels(monkeypatch):
    monkeypatch.delenv(OPT_ENV, raising=False)
    assert engine_flags() == ENGINE_FLAGS and ENGINE_FLAGS[0] == "-O2"
    monkeypatch.setenv(OPT_ENV, "-O0")
    assert engine_flags() == ("-O0", *ENGINE_FLAGS[1:])


def test_invalid_level_warns_once_and_keeps_the_default(monkeypatch, capsys):
    monkeypatch.setenv(OPT_ENV, "-Ofast; rm -rf /")
    assert engine_flags() == ENGINE_FLAGS
    assert engine_flags() == ENGINE_FLAGS
    err = capsys.readouterr().err
    assert err.count("CCROBOT_COMPILE_OPT") == 1 and "-O2" in err


def test_controller_spec_rejects_inconsistent_structure():
    """The structural checks run on construction (an unknown NN input mode, force axes without a filter)."""
    import pytest

    from ccrobot.engine.controller import ControllerSpec
    from ccrobot.errors import ConfigError

    with pytest.raises(ConfigError, match="nn_mode"):
        ControllerSpec("nn", nn_mode="bogus")
    with pytest.raises(ConfigError, match="impedance"):
        ControllerSpec("nn", force_axes=(1,))
