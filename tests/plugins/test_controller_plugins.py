"""Controller plug-ins: the protocol, the built-in factories, bad strings."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.control import ControlStageConfig, RunConfig
from dualarm_cli.control import BLFController, ComputedTorqueController, PDController
from dualarm_cli.control.blf_pd import paper_gains
from dualarm_cli.plugins import registry
from dualarm_cli.robot.model import Arm
from dualarm_cli.stages.control.run import build_controller, prepare

runner = CliRunner()
TINY = [
    "simulation.duration_s=0.05",
    "robustness.enabled=false",
    "robustness.runs=[blf]",
    "model_based_run=null",
]


def _setup():
    cfg = ControlStageConfig.model_validate({"simulation": {"duration_s": 0.2}})
    return prepare(cfg)


@pytest.mark.parametrize(
    ("name", "kind"),
    [("blf", BLFController), ("pd", PDController), ("computed_torque", ComputedTorqueController)],
)
def test_builtin_names_build_the_builtin_controllers(name, kind):
    ctrl = build_controller(_setup(), RunConfig(name="r", controller=name))
    assert isinstance(ctrl, kind) and ctrl.name == "r"


def test_blf_factory_gives_the_paper_law_torque_for_torque():
    setup = _setup()
    via_factory = build_controller(setup, RunConfig(name="blf", controller="blf"))
    direct = BLFController(paper_gains(), setup.arm, "blf")
    q, dq = setup.reference.q[0] + 0.01, setup.reference.dq[0] - 0.02
    for ctrl in (via_factory, direct):
        ctrl.start(setup.reference, setup.bounds, setup.settings.control_dt_s)
    for k in range(5):
        np.testing.assert_array_equal(via_factory.torque(k, q, dq), direct.torque(k, q, dq))


def test_a_plugin_gets_the_context_and_its_settings():
    seen = {}

    def factory(context, settings):
        seen.update(context=context, settings=settings)
        return PDController(context.pd_gains, context.gravity, context.run_name)

    registry.register_controller("recording_test_plugin", factory)
    setup = _setup()
    run = RunConfig(name="mine", controller="recording_test_plugin", settings={"kv": 3})
    build_controller(setup, run)
    ctx = seen["context"]
    assert seen["settings"] == {"kv": 3}
    assert ctx.run_name == "mine" and ctx.dof == 7 and ctx.gravity is setup.arm
    assert ctx.control_dt_s == setup.settings.control_dt_s
    np.testing.assert_array_equal(ctx.pd_gains.kp, setup.pd_gains.kp)
    np.testing.assert_array_equal(ctx.blf_gains.kf, paper_gains().kf)
    q = setup.reference.q[0]
    np.testing.assert_allclose(ctx.gravity_torque(q), setup.arm.gravity(q))


def test_settings_on_a_builtin_are_rejected():
    with pytest.raises(ValueError, match="settings apply to plug-in controllers only"):
        RunConfig(name="b", controller="blf", settings={"k1": 1})


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("no_such_module_xyz:make", "module 'no_such_module_xyz' not found"),
        ("plugin_support:missing", "has no attribute 'missing'"),
        ("plugin_support:NOT_CALLABLE", "not callable"),
        ("plugin_support:wrong_signature", "wrong signature"),
        ("plugin_support:no_methods", "expected an object with start"),
        ("plugin_support:wrong_shape", "returned shape (3,); expected 7 finite torques"),
        ("plugin_support:raises", "the factory raised RuntimeError: cannot build"),
        ("Not A Name", "unknown controller"),
    ],
)
def test_a_bad_controller_string_is_one_line_and_exit_2_before_any_simulation(
    tmp_path, spec, expected
):
    runs = (
        "runs=[{name: blf, controller: blf}, {name: pd, controller: pd}, "
        f'{{name: x, controller: "{spec}"}}]'
    )
    args = ["control", "--out", str(tmp_path / "out"), "--quiet", "--no-cache"]
    for item in [*TINY, runs]:
        args += ["--set", item]
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1 and spec in lines[0] and expected in lines[0], res.output
    assert not (tmp_path / "out").exists()


def test_a_good_plugin_runs_in_the_control_stage(tmp_path, draft_figures):
    """The plugin's run is simulated under the plug-in's own law (``zero_torque`` commands
    g(q) and nothing else: the logged torques are the gravity of the logged states) and
    gets its table row and its error figure (drafted: the stage must save one for it; its
    pixels are the control stage's figure test's)."""
    runs = (
        "runs=[{name: blf, controller: blf}, {name: pd, controller: pd}, "
        '{name: hold, controller: "plugin_support:zero_torque", required: false}]'
    )
    out = tmp_path / "control"
    args = ["control", "--out", str(out), "--quiet", "--no-cache"]
    for item in [*TINY, runs]:
        args += ["--set", item]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    tracking = pd.read_csv(out / "tracking.csv").set_index("run")
    assert list(tracking.index) == ["blf", "pd", "hold"]
    hold = tracking.loc["hold"]
    assert hold["status"] == "ok" and hold["simulated_s"] == pytest.approx(0.05, abs=0.002)
    arm = Arm()
    logs = {}
    for name in ("hold", "blf"):
        log = pd.read_csv(out / "timeseries" / "nominal" / f"{name}.csv")
        q = log[[f"q_j{j}" for j in range(1, 8)]].to_numpy()
        tau = log[[f"tau_j{j}" for j in range(1, 8)]].to_numpy()
        logs[name] = tau, np.array([arm.gravity(x) for x in q])
    tau, gravity = logs["hold"]
    assert len(tau) >= 5
    np.testing.assert_allclose(tau, gravity, rtol=1e-8, atol=1e-8)  # the CSV's 10 digits
    assert hold["peak_torque_nm"] >= np.abs(tau).max() - 1e-8
    assert hold["peak_torque_nm"] == pytest.approx(np.abs(gravity).max(), rel=0.05)
    tau, gravity = logs["blf"]  # the check tells the laws apart: the barrier law's differ
    assert np.abs(tau - gravity).max() > 0.1
    check_output(out / "figure_errors_hold.png", drafted=True)


def test_the_cache_key_of_a_plugin_run_follows_the_plugin_module(tmp_path, monkeypatch):
    from dualarm_cli.runtime import cache
    from dualarm_cli.stages.control.run import Case, run_key

    (tmp_path / "keyed_plugin.py").write_text("from plugin_support import zero_torque as make\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = ControlStageConfig()
    run = RunConfig(name="mine", controller="keyed_plugin:make")
    before = run_key(cfg, run, Case("nominal"))
    (tmp_path / "keyed_plugin.py").write_text("from plugin_support import zero_torque as make  #\n")
    cache.code_fingerprint.cache_clear()
    assert run_key(cfg, run, Case("nominal")) != before
