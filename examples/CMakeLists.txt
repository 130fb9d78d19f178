add_executable(dock_harbour dock_harbour.cpp)
target_link_libraries(dock_harbour PRIVATE dockmpc::dockmpc)
