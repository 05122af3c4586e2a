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
# # Fig. 2 (stairs): ground truth vs T265 vs MUSE (+ iSAM2)
#
# Runs `experiments.paper_fig2_stairs` on the simulated stairs crawl (`configs/stairs.yaml`)
# and shows its table and figure: x, y and z against time with the ATE/RPE tables beside them.
# Height is the hard part on stairs; compare the `ATE z` column.

# %% tags=["parameters"]
DURATION = None  # seconds of the recording; None = the scenario's own length
OUT = None  # study folder; None: $MUSE_GRAPH_NOTEBOOK_OUT/<name> or results/notebooks/<name>

# %%
from IPython.display import Image, Markdown, display

from muse_graph.studies import load_study, study_out

paper_fig2_stairs = load_study("paper_fig2_stairs")

result = paper_fig2_stairs.run(study_out("paper_fig2_stairs", OUT), duration=DURATION, force=True)

# %% [markdown]
# ## Table: every estimator on the stairs

# %%
display(Markdown(result.markdown))

# %% [markdown]
# ## Figure

# %%
display(Image(filename=str(result.out_dir / "figure.png")))
