"""The run layer: one experiment from a config to a results folder, and what it is made of.

- :mod:`~muse_graph.run.runner`: the one estimator runner (Recording, Config, names ->
  trajectories and timings).
- :mod:`~muse_graph.run.experiment`: ``muse-graph run`` (input, runner, metrics, folder).
- :mod:`~muse_graph.run.evaluation`: the metrics.json values of one estimate.
- :mod:`~muse_graph.run.results`: the results folder (atomic writes, metrics.json/csv).
- :mod:`~muse_graph.run.figures`: the run's figures. :mod:`~muse_graph.run.tables`: its table.
- :mod:`~muse_graph.run.compare`: ``muse-graph compare`` across run folders.
- :mod:`~muse_graph.run.cli`: the ``run`` and ``compare`` commands.
"""
