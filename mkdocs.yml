site_name: AIBO approach-the-ball
site_description: Gu & Hu (IFAC 2002) as a Gymnasium benchmark, a fuzzy actor-critic learner, SB3 baselines and an RL course kit.
docs_dir: docs
site_dir: build/site  # build/ is git-ignored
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
nav:
  - Home: index.md
  - Environments:
      - AiboApproachBall-v0: envs/aibo_approach_ball.md
  - Fuzzy core: fuzzy.md
  - The learner: learner.md
  - Baselines: baselines.md
  - Scaling out on Ray: ray.md
  - Results:
      - Episode endings: episode_endings.md
      - Comparison, full preset: results/full/summary.md
      - Comparison, PPO on pixels: results/pixels/summary.md
      - Twin pre-training, PPO: results/twin/summary.md
      - Twin pre-training, fuzzy GA: results/twin_fuzzy/summary.md
      - Memory (issue 26): results/memory/summary.md
      - Benchmarks: benchmarks.md
      - Reliability: reliability.md
  - Course:
      - Overview: course/index.md
      - "1: a fuzzy controller by hand": course/a1.md
      - "2: the fuzzy critic": course/a2.md
      - "3: tuning with a GA": course/a3.md
      - "4: the reward-design pitfall": course/a4.md
  - API:
      - envs: api/envs.md
      - fuzzy_agent core: api/fuzzy_core.md
      - fuzzy_agent learner: api/learner.md
      - course: api/course.md
