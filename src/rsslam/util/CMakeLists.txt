rsslam_module(util SOURCES text.cc PUBLIC_DEPS Threads::Threads)
rsslam_test(util_test SOURCES text_test.cc LIBS rsslam_util)
