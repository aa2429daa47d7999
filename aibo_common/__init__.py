"""What every package of this project shares: the task contract and the infrastructure.

Imports neither MuJoCo nor Gymnasium, so reading the contract or writing a file costs
nothing, and ``envs``, ``fuzzy_agent``, ``baselines`` and ``course`` all build on it:

- :mod:`aibo_common.spec`: the task's facts (commands, pan limit, image size, episode
  length, discount, episode endings, evaluation seeds);
- :mod:`aibo_common.task`: reward, termination and the absorbing value (one table of
  episode endings);
- :mod:`aibo_common.validation`: the strict argument checks;
- :mod:`aibo_common.files`: atomic file writers; :mod:`aibo_common.locks`: one owner per
  run or results folder; :mod:`aibo_common.processes`: worker processes that end with
  their parent; :mod:`aibo_common.progress`: env steps reported where they happen and a
  progress bar a log can hold; :mod:`aibo_common.ray_cluster`: starting or joining Ray
  (optional extra).
"""
