# Warnings and sanitizers for our own targets only (never for third-party code).
function(mdqn_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wno-unused-parameter>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  if(MDQN_SANITIZE)
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${MDQN_SANITIZE} -fno-omit-frame-pointer>)
    target_link_options(${target} PUBLIC -fsanitize=${MDQN_SANITIZE})
    if(MDQN_SANITIZE MATCHES "undefined")
      # Undefined behaviour aborts the test (a report that only prints is easy to miss in CI logs).
      target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=undefined>)
      target_link_options(${target} PUBLIC -fno-sanitize-recover=undefined)
    endif()
  endif()
endfunction()
