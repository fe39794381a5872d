rsslam_module(util SOURCES text.cc progress.cc thread_priority.cc option_spec.cc spill_file.cc key_index.cc PUBLIC_DEPS Threads::Threads)
rsslam_test(util_test SOURCES text_test.cc bounded_queue_test.cc progress_test.cc thread_priority_test.cc spill_file_test.cc key_index_test.cc LIBS rsslam_util)
