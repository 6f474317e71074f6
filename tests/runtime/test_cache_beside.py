"""``reproduce --results DIR`` keeps its result cache in ``DIR/.cache``."""

from __future__ import annotations

import os

from dualarm_cli.runtime.cache import CACHE_ENV, ResultCache, cache_beside


def test_the_default_cache_follows_the_results_folder_and_is_restored(tmp_path, monkeypatch):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    with cache_beside(tmp_path / "elsewhere"):
        assert ResultCache.from_env().root == tmp_path / "elsewhere" / ".cache"
    assert CACHE_ENV not in os.environ


def test_a_set_cache_variable_still_decides(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "mine"))
    with cache_beside(tmp_path / "elsewhere"):
        assert ResultCache.from_env().root == tmp_path / "mine"
    monkeypatch.setenv(CACHE_ENV, "off")
    with cache_beside(tmp_path / "elsewhere"):
        assert not ResultCache.from_env().enabled
