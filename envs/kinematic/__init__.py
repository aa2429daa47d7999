"""A kinematic twin of ``AiboApproachBall-v0``, fitted to it and batched in NumPy.

``gym.make("AiboApproachBallKinematic-v0")`` is the single env,
``gym.make_vec("AiboApproachBallKinematic-v0", num_envs=n,
vectorization_mode="vector_entry_point")`` the native batch; both step the same
:class:`envs.kinematic.simulator.TwinBatch`. The model is in :mod:`envs.kinematic.model`,
its fit in :mod:`envs.kinematic.calibrate` (which writes ``calibration_v2.json``,
shipped here). See ``docs/twin.md``.
"""
