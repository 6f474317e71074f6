"""The public API: a cheap, side-effect-free import; a core that never sees the configs."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import dualarm_cli
import dualarm_cli as da

ROOT = Path(__file__).resolve().parents[2]

LIBRARY = ("robot", "planning", "trajectory", "optimize", "control", "sim")


def _fresh(code: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_loads_nothing_heavy_and_changes_nothing():
    res = _fresh(
        "import json, os, sys\n"
        "env, mods = dict(os.environ), set(sys.modules)\n"
        "import dualarm_cli\n"
        "new = sorted(set(sys.modules) - mods)\n"
        "print(json.dumps({'new': new, 'env_same': env == dict(os.environ)}))"
    )
    assert res["new"] == ["dualarm_cli", "dualarm_cli._version"]  # the version: one constant
    assert res["env_same"]


@pytest.mark.parametrize("sub", LIBRARY)
def test_library_subpackages_do_not_import_the_configs(sub):
    res = _fresh(
        "import importlib, json, pkgutil, sys\n"
        f"pkg = importlib.import_module('dualarm_cli.{sub}')\n"
        "for m in pkgutil.iter_modules(pkg.__path__):\n"
        "    importlib.import_module(f'{pkg.__name__}.{m.name}')\n"
        "bad = sorted(n for n in sys.modules\n"
        "             if n == 'pydantic' or n.startswith('dualarm_cli.config'))\n"
        "print(json.dumps(bad))"
    )
    assert res == []


def test_the_import_check_would_see_a_config_import(tmp_path):
    """The check above is not vacuous: a module importing the configs is caught."""
    res = _fresh(
        "import json, sys\n"
        "import dualarm_cli.config.optimize\n"
        "print(json.dumps(sorted(n for n in sys.modules if n == 'pydantic')))"
    )
    assert res == ["pydantic"]


def test_every_public_name_resolves():
    missing = [n for n in dualarm_cli.__all__ if getattr(dualarm_cli, n, None) is None]
    assert missing == []
    assert set(dualarm_cli.__all__) <= set(dir(dualarm_cli))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        dualarm_cli.nope  # noqa: B018


def test_registry_lists_the_builtins():
    assert {"sga", "esga", "improved", "gradient", "cma"} <= set(dualarm_cli.optimizer_names())
    assert {"blf", "pd", "computed_torque"} <= set(dualarm_cli.controller_names())


def _area_table_names(text: str) -> set[str]:
    """The names in docs/api.md's area table (``name`` or ``name(args)`` in backticks)."""
    table = text[text.index("| area | names |") :].split("\n\n")[0]
    cells = [row.split("|")[2] for row in table.splitlines()[2:]]
    return {m for cell in cells for m in re.findall(r"`([A-Za-z_]\w*)(?:\([^`]*\))?`", cell)}


def test_every_public_name_is_in_the_area_table_of_docs_api():
    """docs/api.md lists ``__all__`` by area: no name missing, none that is not public."""
    names = _area_table_names((ROOT / "docs" / "api.md").read_text())
    assert sorted(set(da.__all__) - names) == [], "missing from docs/api.md's table"
    assert sorted(names - set(da.__all__)) == [], "in docs/api.md's table but not public"


def test_the_area_table_check_sees_a_missing_name():
    text = (ROOT / "docs" / "api.md").read_text().replace("`ControllerContext`, ", "", 1)
    assert "ControllerContext" not in _area_table_names(text)
