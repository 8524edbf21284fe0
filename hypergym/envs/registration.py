"""Registration of the hypergym environments with Gymnasium (imported by ``import hypergym``).

Only Gymnasium is imported here: the environments are registered by string entry points and
built on :func:`gymnasium.make`, so ``import hypergym`` stays light.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__all__ = [
    "ENV_IDS",
    "MINOR_CIRCLE_ID",
    "MINOR_CIRCLE_LATERAL_ID",
    "MINOR_CIRCLE_LONGITUDINAL_ID",
    "REENTRY_ID",
    "REENTRY_LATERAL_ID",
    "REENTRY_PITCH_ID",
    "REENTRY_PITCH_MAX_EPISODE_STEPS",
    "register_envs",
]

REENTRY_PITCH_ID = "hypergym/ReentryPitch-v0"
"""Id of :class:`~hypergym.envs.reentry_pitch.ReentryPitchEnv`."""
REENTRY_PITCH_MAX_EPISODE_STEPS = 11100
"""Steps of the default ``dt = 0.1 s`` from the default start (20 lbf/ft^2, t = 220.8 s) to the
end of :func:`~hypergym.trajectories.shuttle_entry` (t = 1330.8 s); checked against the env in
``tests/test_envs_registration.py``."""
MINOR_CIRCLE_LONGITUDINAL_ID = "hypergym/MinorCircleLongitudinal-v0"
"""Id of :class:`~hypergym.envs.minor_circle.MinorCircleLongitudinalEnv`."""
MINOR_CIRCLE_LATERAL_ID = "hypergym/MinorCircleLateral-v0"
"""Id of :class:`~hypergym.envs.minor_circle.MinorCircleLateralEnv`."""
MINOR_CIRCLE_ID = "hypergym/MinorCircle-v0"
"""Id of the coupled :class:`~hypergym.envs.minor_circle.MinorCircleEnv`."""
_MINOR_CIRCLE = {
    MINOR_CIRCLE_LONGITUDINAL_ID: "hypergym.envs.minor_circle:MinorCircleLongitudinalEnv",
    MINOR_CIRCLE_LATERAL_ID: "hypergym.envs.minor_circle:MinorCircleLateralEnv",
    MINOR_CIRCLE_ID: "hypergym.envs.minor_circle:MinorCircleEnv",
}
_MINOR_CIRCLE_VECTOR = {
    MINOR_CIRCLE_LONGITUDINAL_ID: "hypergym.envs.minor_circle:MinorCircleLongitudinalVectorEnv",
    MINOR_CIRCLE_LATERAL_ID: "hypergym.envs.minor_circle:MinorCircleLateralVectorEnv",
    MINOR_CIRCLE_ID: "hypergym.envs.minor_circle:MinorCircleVectorEnv",
}
REENTRY_LATERAL_ID = "hypergym/ReentryLateral-v0"
"""Id of :class:`~hypergym.envs.reentry_lateral.ReentryLateralEnv`."""
REENTRY_ID = "hypergym/Reentry-v0"
"""Id of the coupled :class:`~hypergym.envs.reentry_lateral.ReentryEnv`."""
_ENTRY = {REENTRY_LATERAL_ID: "ReentryLateral", REENTRY_ID: "Reentry"}
ENV_IDS = (REENTRY_PITCH_ID, *_MINOR_CIRCLE, *_ENTRY)
"""Every registered id."""


def register_envs() -> None:
    """Register every hypergym environment (idempotent)."""
    if REENTRY_PITCH_ID not in registry:
        register(
            id=REENTRY_PITCH_ID,
            entry_point="hypergym.envs.reentry_pitch:ReentryPitchEnv",
            vector_entry_point="hypergym.envs.reentry_pitch:ReentryPitchVectorEnv",
            max_episode_steps=REENTRY_PITCH_MAX_EPISODE_STEPS,
        )
    # the minor-circle envs end their episodes themselves at the end of the speed program,
    # whose length depends on eps and dt (see MinorCircleEnv, ``## Episode End``)
    for env_id, entry in _MINOR_CIRCLE.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry,
                     vector_entry_point=_MINOR_CIRCLE_VECTOR[env_id])
    # the generic entry's envs end their episodes themselves at Mach 5 (the length depends
    # on dt)
    for env_id, cls in _ENTRY.items():
        if env_id not in registry:
            register(id=env_id, entry_point=f"hypergym.envs.reentry_lateral:{cls}Env",
                     vector_entry_point=f"hypergym.envs.reentry_lateral:{cls}VectorEnv")
