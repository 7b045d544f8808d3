"""MuJoCo, imported on demand: grasp-opt runs without it; the replay needs it
(``pip install 'grasp-opt[validate]'``)."""

from __future__ import annotations

from types import ModuleType

from ..errors import GraspOptError

INSTALL_HINT = "pip install 'grasp-opt[validate]'"


class MujocoMissingError(GraspOptError):
    """The replay was asked for but MuJoCo is not installed."""


def require_mujoco() -> ModuleType:
    """The ``mujoco`` module, or a :class:`MujocoMissingError` saying how to install it."""
    try:
        import mujoco
    except ImportError as exc:
        raise MujocoMissingError(f"replaying a plan needs MuJoCo ({exc}): {INSTALL_HINT}") from exc
    return mujoco


def mujoco_version() -> str | None:
    """The installed MuJoCo's version, or None when it is not installed."""
    try:
        import mujoco
    except ImportError:
        return None
    return str(mujoco.__version__)
