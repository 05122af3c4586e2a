"""Named studies: each runs several configs and writes one table plus one figure.

- :mod:`experiments.paper_fig2_stairs`: ground truth vs camera (T265) vs MUSE (+ smoother).
- :mod:`experiments.paper_fig2_slippery`: the same on slippery rocks, plus the proprioceptive
  table with slip detection off and on.
- :mod:`experiments.filter_vs_smoother`: every scenario x {filter, isam2, batch, fixed_lag}.

Run one from the repository root: ``python -m experiments.paper_fig2_stairs --out DIR``.
"""
