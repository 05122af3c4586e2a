# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Filter versus smoother across scenarios
#
# Runs `experiments.filter_vs_smoother`: every simulated scenario with the MUSE filter and the
# three smoothers (iSAM2, batch Levenberg-Marquardt, fixed lag) on identical data and shared
# contact/slip decisions. The figure shows the ATE per scenario as grouped bars.

# %% tags=["parameters"]
DURATION = None  # seconds per recording; None = each scenario's own length
SCENARIOS = None  # list of scenario names; None = all five
OUT = None  # study folder; None: $MUSE_GRAPH_NOTEBOOK_OUT/<name> or results/notebooks/<name>

# %%
from IPython.display import Image, Markdown, display

from muse_graph.studies import load_study, study_out

filter_vs_smoother = load_study("filter_vs_smoother")

scenarios = SCENARIOS or filter_vs_smoother.SCENARIOS
result = filter_vs_smoother.run(
    study_out("filter_vs_smoother", OUT), duration=DURATION, force=True, scenarios=scenarios
)

# %% [markdown]
# ## Table

# %%
display(Markdown(result.markdown))

# %% [markdown]
# ## Figure

# %%
display(Image(filename=str(result.out_dir / "figure.png")))
