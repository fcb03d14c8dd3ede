"""Tests of ccrobot/laws (a package so that basenames may repeat those of tests/control)."""
