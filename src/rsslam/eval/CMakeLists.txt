# eval/: trajectory comparison (thesis §3.2): association, PCHIP resampling, Horn alignment,
# ATE / RPE as the TUM tools and evo define them, Hedborg's triangle error, stability statistics.
rsslam_module(eval
  SOURCES association.cc pchip.cc resample.cc alignment.cc hedborg.cc error_stats.cc rpe.cc
          stability.cc evaluate.cc plot_svg.cc
  PUBLIC_DEPS rsslam_geometry rsslam_util)
rsslam_test(eval_test
  SOURCES association_test.cc pchip_test.cc alignment_test.cc hedborg_test.cc error_stats_test.cc
          rpe_test.cc stability_test.cc evaluate_test.cc
  LIBS rsslam_eval)
