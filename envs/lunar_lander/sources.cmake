# LunarLander-v3 on Box2D 2.4.1 (Debian libbox2d); registered in envs/registry.cpp.
set(_mdqn_lunar_sources
  ${CMAKE_CURRENT_LIST_DIR}/lunar_world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lunar_lander.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lunar_heuristic.cpp
)
target_sources(mdqn_envs PRIVATE ${_mdqn_lunar_sources})
# The env mirrors upstream's double arithmetic operation by operation: no FMA contraction.
set_source_files_properties(${_mdqn_lunar_sources} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
target_link_libraries(mdqn_envs PUBLIC box2d::box2d)
# Optional RGB render for videos (lunar_render.h, added by the export/eval work); OpenCV only if found.
target_sources(mdqn_envs PRIVATE ${CMAKE_CURRENT_LIST_DIR}/lunar_render.cpp)
if(MDQN_HAVE_OPENCV)
  set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/lunar_render.cpp APPEND PROPERTY COMPILE_DEFINITIONS MDQN_HAVE_OPENCV=1)
  target_include_directories(mdqn_envs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(mdqn_envs PRIVATE opencv_core opencv_imgproc)
endif()
