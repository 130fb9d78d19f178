# A tiny optimiser's project that embeds the installed model alone: it asks for the component
# `model`, links dockmpc::model and nothing else (no Ipopt, UMFPACK, PROJ or nlohmann_json).
cmake_minimum_required(VERSION 3.25)
project(dockmpc_model_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dockmpc CONFIG REQUIRED COMPONENTS model)
if(TARGET dockmpc::dockmpc)
  message(FATAL_ERROR "asked for the model alone, but the library's target was imported too")
endif()
add_executable(model_consumer model_consumer.cpp)
target_link_libraries(model_consumer PRIVATE dockmpc::model)
