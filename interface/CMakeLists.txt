# interface: the wire contract (plain C++, no third-party headers). See PROTOCOL.md.
add_library(fsi_interface INTERFACE)
target_include_directories(fsi_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
