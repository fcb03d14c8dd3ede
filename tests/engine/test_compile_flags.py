"""``CCROBOT_COMPILE_OPT`` picks the engine library's optimization level (part of the cache key)."""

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
