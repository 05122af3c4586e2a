# The paper's stairs sequence (Fig. 2, left): a slow crawl up a flight of stairs. Height (z)
# is the hard part, so ate_z_rmse_m is the number to watch.
dataset:
  simulate:
    scenario: stairs_crawl
    seed: 0
estimators: [camera, filter, isam2, batch]
