# The demo (`make demo`): the built-in recording, a 30 s stairs crawl (up five 12 cm steps and
# partly down again). It is simulated on first use and then reused from the user cache
# (dataset.simulate.cache). Runs the camera baseline, the MUSE filter and the smoothers.
# Every key not listed here keeps its default; see configs/README.md or
# `muse-graph run --help-config`.
dataset:
  simulate:
    scenario: stairs_crawl
    seed: 0
    duration: 30.0
estimators: [camera, filter, isam2, isam2_online, batch]
