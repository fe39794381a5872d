rsslam_module(sim SOURCES scene.cc texture.cc photos.cc trajectory.cc recorded_trajectory.cc render.cc
  PUBLIC_DEPS rsslam_camera rsslam_image rsslam_geometry rsslam_util)
rsslam_test(sim_test SOURCES scene_test.cc trajectory_test.cc recorded_trajectory_test.cc render_test.cc LIBS rsslam_sim)
