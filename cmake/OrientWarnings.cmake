# Warnings are opt-in per target (never through CMAKE_CXX_FLAGS) so that a project embedding orient
# with add_subdirectory() does not inherit them.
option(ORIENT_WERROR "Treat compiler warnings as errors" OFF)
function(orient_target_warnings target)
  # GCC 12 reports false -Wmaybe-uninitialized on copies of empty std::optional<Eigen::Vector3d>
  # (GCC bug 105562 and relatives) at -O2; clang has no such false positive.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>
    $<$<BOOL:${ORIENT_WERROR}>:-Werror>)
endfunction()

# ORIENT_SANITIZE=address,undefined builds every orient target with those sanitizers.
set(ORIENT_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for orient's own targets")
function(orient_target_sanitize target)
  if(ORIENT_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${ORIENT_SANITIZE} -fno-omit-frame-pointer
      -fno-sanitize-recover=all)
    target_link_options(${target} PUBLIC $<BUILD_INTERFACE:-fsanitize=${ORIENT_SANITIZE}>)
  endif()
endfunction()

function(orient_target_defaults target)
  orient_target_warnings(${target})
  orient_target_sanitize(${target})
endfunction()
