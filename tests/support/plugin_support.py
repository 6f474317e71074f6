"""Controller factories for tests/plugins/test_controller_plugins.py: good ones and broken ones."""

import numpy as np

NOT_CALLABLE = 42


def zero_torque(context, settings):
    """A controller that commands gravity only (a valid plug-in)."""

    class Hold:
        def start(self, reference, bounds, dt):
            pass

        def torque(self, k, q, dq):
            return context.gravity_torque(q)

    return Hold()


def wrong_signature(context):
    return None


def wrong_shape(context, settings):
    class Short:
        def start(self, reference, bounds, dt):
            pass

        def torque(self, k, q, dq):
            return np.zeros(3)

    return Short()


def no_methods(context, settings):
    return object()


def raises(context, settings):
    raise RuntimeError("cannot build")


def nan_from_2s(context, settings):
    """Gravity torque until t = 2 s, then NaN: a run that certainly blows up at 2 s."""

    class NanLater:
        def start(self, reference, bounds, dt):
            self.dt = dt

        def torque(self, k, q, dq):
            if k * self.dt >= 2.0:  # as many torques as joints driven (7, or 14 stacked)
                return np.full(np.shape(q), np.nan)
            return context.gravity_torque(q)

    return NanLater()
