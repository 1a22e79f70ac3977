gw_add_gtest(test_common LABEL unit SOURCES test_atomic_file.cpp test_log.cpp test_output_lock.cpp LIBS gw_common)
