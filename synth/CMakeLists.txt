# The synthetic camera: a ray-traced tabletop rig with known ground truth (issue "The synthetic camera").
pif_add_library(pif_synth DEPS pif_core pif_io)
