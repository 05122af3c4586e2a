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
# # Fig. 2 (slippery rocks) and the slip-detection ablation
#
# Runs `experiments.paper_fig2_slippery`: three configs on one simulated recording of a trot
# over rocks onto a slippery sheet. The figure shows ground truth vs T265 vs MUSE (+ iSAM2) with
# the camera on; the proprioceptive table compares the filter without the camera, with slip
# detection on and off.

# %% tags=["parameters"]
DURATION = None  # seconds of the recording; None = the scenario's own length (60 s)
SLIPPERY_START = None  # x (m) where the slippery sheet begins; None = the scenario's (4.3 m)
OUT = None  # study folder; None: $MUSE_GRAPH_NOTEBOOK_OUT/<name> or results/notebooks/<name>

# %%
from IPython.display import Image, Markdown, display

from muse_graph.run.tables import markdown_table
from muse_graph.studies import load_study, study_out

paper_fig2_slippery = load_study("paper_fig2_slippery")

result = paper_fig2_slippery.run(
    study_out("paper_fig2_slippery", OUT),
    duration=DURATION,
    force=True,
    slippery_start=SLIPPERY_START,
)

# %% [markdown]
# ## Proprioceptive table: filter without camera, slip detection on vs off

# %%
display(Markdown(markdown_table(paper_fig2_slippery.proprioceptive_rows(result))))

# %% [markdown]
# ## All runs

# %%
display(Markdown(result.markdown))

# %% [markdown]
# ## Figure

# %%
display(Image(filename=str(result.out_dir / "figure.png")))
