"""The RL course kit: four assignments, a sandboxed autograder, a locked evaluation, a leaderboard.

- :mod:`course.grade`: ``python -m course.grade ASSIGNMENT SUBMISSION`` (``--class`` for a
  folder of submissions); the machinery in :mod:`course.grading`, the checks in
  :mod:`course.checks`.
- :mod:`course.sandbox` and :mod:`course.server`: the submission's code runs in a
  bubblewrap sandbox and is called over a pipe with data only.
- :mod:`course.models`: a4's Stable-Baselines3 models read as weights, never unpickled.
- :mod:`course.evaluation`: the locked evaluation env and the grader-held seeds;
  :mod:`course.seeds`: ``python -m course.seeds new|check``.
- :mod:`course.results` and :mod:`course.signing`: the results files and their HMAC
  signature under the teacher's key.
- :mod:`course.leaderboard`: ``python -m course.leaderboard RESULTS_DIR --key-file KEY``;
  :mod:`course.replay`: a GIF of one episode per evaluation.
- :mod:`course.gradescope`: ``python -m course.gradescope ASSIGNMENT --output ZIP``.

Handouts and student templates are in ``course/assignments/a{1..4}/``; the notebook is
``course/intro.ipynb``. The reference solutions are not in this package: they are in
the repository's ``teacher/`` folder (``python -m teacher.bundle`` packs them). See
docs/course/index.md.
"""
