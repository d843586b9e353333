# ThreadSanitizer on the real-time hand-off between threads (issue 9): the runtime and CAN
# layers (the sample ring, the paced loop, its status and speed hand-offs, the CAN bridge's
# snapshot) compiled with -fsanitize=thread into the tests that run them on several threads.
# The model, configuration and solver libraries come from the main build uninstrumented: they
# run on the loop's thread alone. Built in build-tsan by `make test` (test_tsan.py runs it).
cmake_minimum_required(VERSION 3.16)
project(valvetrain_hil_tsan LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
if(NOT VT_MAIN_LIB)
  message(FATAL_ERROR "VT_MAIN_LIB: the main build's devel/lib (vt_model, vt_config, vt_solver)")
endif()
add_compile_options(-g -O1 -fsanitize=thread -fno-omit-frame-pointer)
add_link_options(-fsanitize=thread)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

add_library(tsan_runtime STATIC ${ROOT}/src/runtime/can_bridge.cpp ${ROOT}/src/runtime/can_frames.cpp
  ${ROOT}/src/runtime/can_profile.cpp ${ROOT}/src/runtime/paced_simulation.cpp
  ${ROOT}/src/runtime/realtime_setup.cpp ${ROOT}/src/runtime/simulation.cpp
  ${ROOT}/src/runtime/output_faults.cpp ${ROOT}/src/runtime/phase_lock.cpp ${ROOT}/src/runtime/bench_controller_stub.cpp
  ${ROOT}/src/can/in_memory_bus.cpp ${ROOT}/src/can/generated/valvetrain_hil.c)
target_include_directories(tsan_runtime PUBLIC ${ROOT}/include ${ROOT}/src/can/generated ${ROOT}/test)
target_link_libraries(tsan_runtime PUBLIC Eigen3::Eigen Threads::Threads
  ${VT_MAIN_LIB}/libvt_config.so ${VT_MAIN_LIB}/libvt_sensors.so ${VT_MAIN_LIB}/libvt_solver.so ${VT_MAIN_LIB}/libvt_model.so)
foreach(t paced_simulation can_bridge fault_handling)
  add_executable(tsan_${t} ${ROOT}/test/test_${t}.cpp)
  target_link_libraries(tsan_${t} tsan_runtime GTest::gtest_main)
  target_compile_definitions(tsan_${t} PRIVATE VT_CONFIG_DIR="${ROOT}/config")
  set_target_properties(tsan_${t} PROPERTIES BUILD_RPATH ${VT_MAIN_LIB})
endforeach()
add_executable(tsan_selfcheck tsan_selfcheck.cpp)
target_link_libraries(tsan_selfcheck Threads::Threads)
