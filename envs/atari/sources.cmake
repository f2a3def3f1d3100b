# Atari envs (ALE/Pong-v5, PongNoFrameskip-v4) over the ALE backend chosen in cmake/Ale.cmake.
# Without a backend nothing is built and the ids stay unregistered (the configure summary says why).
if(MDQN_HAVE_ALE)
  target_sources(mdqn_envs PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/atari_env.cpp
    ${CMAKE_CURRENT_LIST_DIR}/atari_options.cpp
    ${CMAKE_CURRENT_LIST_DIR}/atari_preprocessing.cpp
    ${CMAKE_CURRENT_LIST_DIR}/frame_ops.cpp
    ${CMAKE_CURRENT_LIST_DIR}/md5.cpp
  )
  # PUBLIC: registry.cpp and the tests compile the Atari parts only when a backend exists.
  target_compile_definitions(mdqn_envs PUBLIC MDQN_HAVE_ALE=1)
  if(MDQN_HAVE_OPENCV)
    set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/atari_preprocessing.cpp APPEND PROPERTY COMPILE_DEFINITIONS MDQN_HAVE_OPENCV=1)
    target_include_directories(mdqn_envs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(mdqn_envs PRIVATE opencv_core opencv_imgproc)
  endif()

  # The backend lives in its own small library so that only it sees Python (or ALE) headers.
  if(MDQN_ALE_KIND STREQUAL "python")
    add_library(mdqn_envs_ale STATIC ${CMAKE_CURRENT_LIST_DIR}/ale_python_backend.cpp)
    target_link_libraries(mdqn_envs_ale PRIVATE pybind11::embed)
    # Detailed cast errors name the Python type, which makes an ale-py API change readable.
    target_compile_definitions(mdqn_envs_ale PRIVATE MDQN_ALE_PY_SITE_PACKAGES="${MDQN_ALE_PY_SITE_PACKAGES}"
                                                     PYBIND11_DETAILED_ERROR_MESSAGES)
  else()
    add_library(mdqn_envs_ale STATIC ${CMAKE_CURRENT_LIST_DIR}/ale_native_backend.cpp)
    target_link_libraries(mdqn_envs_ale PRIVATE ale::ale-lib)
    target_compile_definitions(mdqn_envs_ale PRIVATE MDQN_ALE_ROM_DIR="${MDQN_ALE_ROM_DIR}")
    # ALE's exported target adds only <prefix>/include/ale, but its headers include "ale/...".
    get_target_property(_mdqn_ale_inc ale::ale-lib INTERFACE_INCLUDE_DIRECTORIES)
    foreach(_dir IN LISTS _mdqn_ale_inc)
      get_filename_component(_parent "${_dir}" DIRECTORY)
      target_include_directories(mdqn_envs_ale SYSTEM PRIVATE "${_parent}")
    endforeach()
  endif()
  target_include_directories(mdqn_envs_ale PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(mdqn_envs_ale PROPERTIES POSITION_INDEPENDENT_CODE ON)
  mdqn_set_warnings(mdqn_envs_ale)
  target_link_libraries(mdqn_envs PRIVATE mdqn_envs_ale)
endif()
