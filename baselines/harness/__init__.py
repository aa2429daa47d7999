"""The experiment harness: jobs on backends, the cache rule, statistics and reports.

- :mod:`baselines.harness.jobs`: the job model, run folders, fingerprints and cache rule;
- :mod:`baselines.harness.run`: running a list of jobs (progress, Ctrl-C, resume);
- :mod:`baselines.harness.local`, :mod:`baselines.harness.ray_backend`,
  :mod:`baselines.harness.tune`: where jobs run (processes here, Ray, Ray Tune with ASHA);
- :mod:`baselines.harness.contract`: what every agent's trainer is asked and writes;
- :mod:`baselines.harness.stats`, :mod:`baselines.harness.report`: intervals and the
  comparison report;
- :mod:`baselines.harness.cli`: the commands' shared parsing.
"""
