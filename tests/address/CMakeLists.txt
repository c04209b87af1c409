# address/: link URIs parse to their parts; every malformed part is named.
sblimp_add_gtest(NAME address_test SOURCES address_test.cpp LIBS sblimp::address)
