"""The RL course kit: four assignments, a locked evaluation, an autograder and a leaderboard.

- :mod:`course.evaluation`: the locked evaluation env and the grader-held seeds.
- :mod:`course.results`: the results files (Hugging Face style) and Gradescope's
  ``results.json``.
- :mod:`course.grade`: ``python -m course.grade ASSIGNMENT SUBMISSION``.
- :mod:`course.leaderboard`: ``python -m course.leaderboard RESULTS_DIR``.

Handouts and student templates are in ``course/assignments/a{1..4}/``, reference
solutions in ``course/solutions/`` (a teacher deletes that folder before handing the
kit out); the notebook is ``course/intro.ipynb``. See docs/course/index.md.
"""
