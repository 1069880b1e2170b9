# Layer 2: the geometry the synthetic camera, calibration and the tracker share (Eigen only): the
# camera model, the image of a sphere, ray-sphere and the mirror point, the sphere kinds, the board
# grid.
pif_add_library(pif_geometry
  SRCS
    board_grid.cc
    camera.cc
    mirror_sphere.cc
    sphere_image.cc
    sphere_kind.cc
  DEPS Eigen3::Eigen)
