# common/: the JSON string literal every summary and tool writes.
sblimp_add_gtest(NAME common_json_string_test SOURCES json_string_test.cpp LIBS sblimp::common)
