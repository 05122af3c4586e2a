"""Parameter sweeps: many ``muse-graph run`` folders over a grid, recordings and seeds."""
