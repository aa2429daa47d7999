"""The teacher's side of the course kit: reference solutions, kept out of what students install.

Not a package of the distribution (``pyproject.toml`` lists ``envs``, ``fuzzy_agent``,
``baselines``, ``assets`` and ``course`` only): ``pip install aibo-approach-ball`` and its
wheel carry no solution. ``python -m teacher.bundle OUT.zip`` packs ``teacher/solutions/``
(with a4's models and answer) and ``teacher/README.md`` for a teacher who has no checkout.
"""
