# The ALE backend of the Atari envs (envs/atari): a native ALE C++ library when find_package(ale)
# finds one, else the PyPI ale-py (ALE + bundled ROMs) driven through an embedded CPython (pybind11).
# Sets MDQN_HAVE_ALE, MDQN_ALE_BACKEND (for the summary) and MDQN_ALE_KIND (native | python).
set(MDQN_WITH_ALE AUTO CACHE STRING "ALE backend of ALE/Pong-v5: AUTO (native, else python), NATIVE, PYTHON or OFF")
set(MDQN_PYTHON_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH
    "venv whose site-packages hold ale-py; its path is compiled in (override at run time: MDQN_PYTHON_SITE_PACKAGES)")
if(NOT MDQN_WITH_ALE MATCHES "^(AUTO|NATIVE|PYTHON|OFF)$")
  message(FATAL_ERROR "MDQN_WITH_ALE must be AUTO, NATIVE, PYTHON or OFF, got '${MDQN_WITH_ALE}'")
endif()

set(MDQN_HAVE_ALE OFF)
set(MDQN_ALE_KIND "")
set(MDQN_ALE_BACKEND "off (MDQN_WITH_ALE=OFF): ALE/Pong-v5 not registered")

if(MDQN_WITH_ALE MATCHES "^(AUTO|NATIVE)$")
  # scripts/build-ale.sh (run by setup-deps.sh) installs ALE's C++ library into .deps/ale.
  find_package(ale CONFIG QUIET HINTS "${PROJECT_SOURCE_DIR}/.deps/ale")
  if(TARGET ale::ale-lib)
    set(MDQN_HAVE_ALE ON)
    set(MDQN_ALE_KIND native)
    # The library ships no ROMs: the default folder is the venv's ale-py's (ale_py/roms), compiled
    # in; MDQN_ALE_ROM_DIR overrides it at run time, an env's rom_path option for one env.
    execute_process(
      COMMAND "${MDQN_PYTHON_VENV}/bin/python" -c "import os, ale_py; print(os.path.join(os.path.dirname(ale_py.__file__), 'roms'))"
      OUTPUT_VARIABLE MDQN_ALE_ROM_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc ERROR_QUIET)
    if(NOT _rc EQUAL 0)
      set(MDQN_ALE_ROM_DIR "")
    endif()
    set(_roms "ROMs from ${MDQN_ALE_ROM_DIR}")
    if(MDQN_ALE_ROM_DIR STREQUAL "")
      set(_roms "no ROM folder: set MDQN_ALE_ROM_DIR or rom_path")
    endif()
    set(MDQN_ALE_BACKEND "native ALE ${ale_VERSION} (${ale_DIR}; ${_roms})")
  elseif(MDQN_WITH_ALE STREQUAL "NATIVE")
    message(FATAL_ERROR "MDQN_WITH_ALE=NATIVE but find_package(ale) found no ale::ale-lib "
                        "(install ALE's C++ library and add its prefix to CMAKE_PREFIX_PATH)")
  endif()
endif()

if(NOT MDQN_HAVE_ALE AND MDQN_WITH_ALE MATCHES "^(AUTO|PYTHON)$")
  set(_why "")
  # Embed the CPython the venv was made from (pyvenv.cfg `home`), not whichever python3 is first on
  # PATH (pyenv shims and the like): the venv's compiled wheels were built for that one.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS "${MDQN_PYTHON_VENV}/pyvenv.cfg")
    file(STRINGS "${MDQN_PYTHON_VENV}/pyvenv.cfg" _home REGEX "^home *=")
    string(REGEX REPLACE "^home *= *" "" _home "${_home}")
    if(EXISTS "${_home}/python3")
      set(Python3_EXECUTABLE "${_home}/python3")
    endif()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Embed QUIET)
  if(NOT Python3_Development.Embed_FOUND)
    set(_why "no CPython embedding library (apt install python3-dev)")
  else()
    find_package(pybind11 CONFIG QUIET)
    if(NOT TARGET pybind11::embed)
      set(_why "no pybind11 (apt install pybind11-dev)")
    endif()
  endif()
  if(_why STREQUAL "")
    set(_venv_py "${MDQN_PYTHON_VENV}/bin/python")
    execute_process(
      COMMAND "${_venv_py}" -c "import sys, sysconfig, ale_py; print(sysconfig.get_paths()['purelib']); print('%d.%d' % sys.version_info[:2]); print(ale_py.__version__)"
      OUTPUT_VARIABLE _probe OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc ERROR_QUIET)
    if(NOT _rc EQUAL 0)
      set(_why "ale-py not importable from ${_venv_py} (run scripts/setup-deps.sh)")
    else()
      string(REPLACE "\n" ";" _probe "${_probe}")
      list(GET _probe 0 MDQN_ALE_PY_SITE_PACKAGES)
      list(GET _probe 1 _venv_ver)
      list(GET _probe 2 _ale_py_ver)
      # The embedded interpreter is the libpython we link; the venv's compiled wheels need that version.
      if(NOT _venv_ver STREQUAL "${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}")
        set(_why "venv Python ${_venv_ver} differs from the embeddable libpython ${Python3_VERSION}")
      endif()
    endif()
  endif()
  if(_why STREQUAL "")
    set(MDQN_HAVE_ALE ON)
    set(MDQN_ALE_KIND python)
    set(MDQN_ALE_BACKEND "python: ale-py ${_ale_py_ver} via embedded CPython ${Python3_VERSION} (${MDQN_ALE_PY_SITE_PACKAGES})")
  elseif(MDQN_WITH_ALE STREQUAL "PYTHON")
    message(FATAL_ERROR "MDQN_WITH_ALE=PYTHON but ${_why}")
  else()
    set(MDQN_ALE_BACKEND "off: no native ALE and ${_why}; ALE/Pong-v5 not registered")
  endif()
endif()
