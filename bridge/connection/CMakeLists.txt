# sblimp_connection: what cflib's Crazyflie class does once a link is open
# (protocol probe, TOCs with an on-disk cache, param writes, log blocks,
# telemetry decode, setpoint re-send, keepalive, reconnect), over
# sblimp::link's CrtpLink. No DDS, no logging library, no clock.
# connection.cpp keeps the lifecycle (open, probe, connect sequence, loss and
# reopen, setpoints, stops, keepalive); each concern it drives is a room of
# its own under src/, as cflib splits toc.py, param.py and log.py:
# toc_fetcher (a TOC, with the cache), param_writer, log_blocks (create,
# start, decode into samples) and link_quality (ack/echo measures).
add_library(sblimp_connection STATIC src/connection.cpp src/toc.cpp src/toc_fetcher.cpp
            src/param_writer.cpp src/log_blocks.cpp src/link_quality.cpp)
add_library(sblimp::connection ALIAS sblimp_connection)
target_include_directories(sblimp_connection PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_connection PUBLIC sblimp::crtp sblimp::link PRIVATE sblimp_warnings)
