# highway-fast-v0 (envs/highway/). Bit parity with upstream needs IEEE arithmetic exactly as
# written: no FMA contraction, no fast-math.
set(_mdqn_highway_sources
  ${CMAKE_CURRENT_LIST_DIR}/highway_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_road.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_collision.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_env.cpp
)
target_sources(mdqn_envs PRIVATE ${_mdqn_highway_sources})
set_source_files_properties(${_mdqn_highway_sources} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")

# Optional top-view rendering (highway_render.h): drawn with OpenCV when it was found; without it
# render_rgb() throws and can_render() is false, so the env itself never needs OpenCV.
target_sources(mdqn_envs PRIVATE ${CMAKE_CURRENT_LIST_DIR}/highway_render.cpp)
if(MDQN_HAVE_OPENCV)
  set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/highway_render.cpp APPEND PROPERTY COMPILE_DEFINITIONS MDQN_HAVE_OPENCV=1)
  target_include_directories(mdqn_envs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(mdqn_envs PRIVATE opencv_core opencv_imgproc)
endif()
