site_name: AIBO approach-the-ball
site_description: Gu & Hu (IFAC 2002) as a Gymnasium benchmark, a fuzzy actor-critic learner, SB3 baselines and an RL course kit.
docs_dir: docs
site_dir: build/site  # build/ is git-ignored
# The strict build fails on any warning: a link to a missing page or to a missing anchor
# of one is the link check.
validation:
  links:
    anchors: warn
    unrecognized_links: warn
hooks:
  - tools/mkdocs_hooks.py
# Built offline: no web fonts, no external scripts; formulas are typeset by a local KaTeX
# (Debian's libjs-katex, added to the site by tools/mkdocs_hooks.py).
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
extra_javascript:
  - assets/katex/katex.min.js
  - assets/katex/contrib/auto-render.min.js
  - assets/javascripts/katex.js
extra_css:
  - assets/katex/katex.min.css
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - tools/griffe_rst.py:RestructuredTextToMarkdown
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
# The nav is the manual's: tutorials (learn by doing), how-to guides (a task done),
# reference (to look up; the API pages are generated from the docstrings), explanation
# (why), then the dated studies and the changelog (CHANGELOG.md, added by the hooks).
nav:
  - Home: index.md
  - Tutorials:
      - Getting started: tutorials/getting_started.md
      - The RL course:
          - Overview and grading: course/index.md
          - "1: a fuzzy controller by hand": course/a1.md
          - "2: the fuzzy critic": course/a2.md
          - "3: tuning with a GA": course/a3.md
          - "4: the reward-design pitfall": course/a4.md
  - How-to guides:
      - Use the env: env_guide.md
      - Run the comparison and read its report: baselines.md
      - Train the fuzzy learner: learner.md
      - Scale out on Ray: ray.md
      - Run the tests: testing.md
  - Reference:
      - AiboApproachBall-v0: envs/aibo_approach_ball.md
      - The kinematic twin: twin.md
      - The fuzzy core: fuzzy.md
      - Versions: versioning.md
      - Reliability: reliability.md
      - Benchmarks: benchmarks.md
      - Published results:
          - Comparison, full preset: results/full/summary.md
          - Comparison, paired and aggregated: results/full/comparison.md
          - PPO on pixels: results/pixels/summary.md
          - Twin pre-training, PPO: results/twin/summary.md
          - Twin pre-training, fuzzy GA: results/twin_fuzzy/summary.md
          - The task suite: results/suite/comparison.md
          - Comparison, the full_mujoco settings (2026-12-17): results/full_mujoco/summary.md
          - Memory (issue 26): results/memory/summary.md
      - API:
          - envs: api/envs.md
          - fuzzy_agent core: api/fuzzy_core.md
          - fuzzy_agent learner: api/learner.md
          - baselines: api/baselines.md
          - course: api/course.md
  - Explanation:
      - Architecture: architecture.md
      - Episode endings: episode_endings.md
  - Studies:
      - Overview: studies/index.md
      - The fuzzy learner: studies/learner_study.md
      - PPO and DQN revisited: studies/sb3_revisited.md
      - Episode endings: studies/episode_endings.md
      - Mutation testing: studies/mutation_testing.md
      - The twin's transfer: studies/twin_transfer.md
      - The first-sighting change: studies/first_sighting.md
      - The 2026-12-13 report, episode by episode: studies/results_diff_2026-12-13.md
  - Changelog: changelog.md
