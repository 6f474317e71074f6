"""The project's errors: one root, each kind naming what was wrong and what is allowed.

The CLI turns any :class:`DualarmError` into one line on stderr and exit code 2; anything
else is a bug and keeps its traceback.
"""

from __future__ import annotations


class DualarmError(Exception):
    """Root of every error the tool reports to its user as one line."""


class ConfigError(DualarmError):
    """A config file is missing, unparsable, or has a field outside what is allowed.

    Args:
        file: The config file (or ``--set`` override) the bad value came from.
        field: Dotted path of the offending field, or ``""`` for the whole file.
        message: What is wrong and what is allowed.
    """

    def __init__(self, file: str, field: str, message: str) -> None:
        self.file, self.field, self.message = str(file), field, message
        where = f"{self.file}: {field}: " if field else f"{self.file}: "
        super().__init__(where + message)

    def __reduce__(self):  # rebuilt from its fields when it crosses a process boundary
        return (type(self), (self.file, self.field, self.message))


class ModelError(DualarmError):
    """The robot model cannot be loaded, or a name in it does not exist."""


class IKError(DualarmError):
    """Inverse kinematics did not reach a target to the required tolerance."""


class SimulationError(DualarmError):
    """A simulation blew up: NaN state, a joint past its limit, or the error left the barrier.

    Args:
        message: What happened, with the time [s] and the joint.
        time_s: Simulation time of the failure [s].
        log_path: Where the log recorded so far was kept, if it was.
    """

    def __init__(self, message: str, time_s: float | None = None, log_path: str | None = None):
        self.time_s, self.log_path = time_s, log_path
        super().__init__(message)


class RenderUnavailableError(DualarmError):
    """No OpenGL context could be created for offscreen rendering."""


class PluginError(DualarmError):
    """A plugin string (optimizer or controller) cannot be used, or the plugin failed.

    Args:
        spec: The name or ``module:attribute`` string as the user gave it.
        message: What is wrong and what was expected.
        plugin_traceback: The plugin's own traceback when it raised (shown with
            ``dualarm --debug``), else ``""``.
    """

    def __init__(self, spec: str, message: str, plugin_traceback: str = "") -> None:
        self.spec, self.message, self.plugin_traceback = spec, message, plugin_traceback
        super().__init__(f"{spec}: {message}")

    def __reduce__(self):  # rebuilt from its fields when it crosses a process boundary
        return (type(self), (self.spec, self.message, self.plugin_traceback))


class PluginInterrupt(KeyboardInterrupt):
    """A plugin raised ``KeyboardInterrupt``: the run is interrupted, as by Ctrl-C.

    Args:
        spec: The plugin's name or ``module:attribute`` string.
        call: The call it was in (``solve``, ``torque() at step 5 (t = 0.005 s)``).
    """

    def __init__(self, spec: str, call: str) -> None:
        self.spec, self.call = spec, call
        super().__init__(f"{spec}: {call} raised KeyboardInterrupt")

    def __reduce__(self):  # rebuilt from its fields when it crosses a process boundary
        return (type(self), (self.spec, self.call))
