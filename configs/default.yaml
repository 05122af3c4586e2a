# The demo (`make demo`): a 20 s simulated trot on flat ground, made on the fly (no files
# needed), with the camera baseline, the MUSE filter and two smoothers. Every key not listed
# here keeps its default; see configs/README.md or `muse-graph run --help-config`.
dataset:
  simulate:
    scenario: flat_trot
    seed: 0
    duration: 20.0
estimators: [camera, filter, isam2, isam2_online, batch]
