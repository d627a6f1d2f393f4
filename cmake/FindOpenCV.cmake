# FindOpenCV: use OpenCV's own config when it is installed (Debian's big libopencv-dev ships it);
# otherwise find the modules of the small libopencv-<module>-dev packages, which ship headers and
# libraries but no CMake config. Either way the targets are named as OpenCV's config names them
# (opencv_core, opencv_imgproc, ...) and OpenCV_LIBS lists the requested ones.
find_package(OpenCV CONFIG QUIET COMPONENTS ${OpenCV_FIND_COMPONENTS})
if(OpenCV_FOUND)
  return()
endif()

find_path(OpenCV_INCLUDE_DIR NAMES opencv2/core.hpp PATH_SUFFIXES opencv4)
if(OpenCV_INCLUDE_DIR AND EXISTS "${OpenCV_INCLUDE_DIR}/opencv2/core/version.hpp")
  file(STRINGS "${OpenCV_INCLUDE_DIR}/opencv2/core/version.hpp" _cv_lines
       REGEX "^#define CV_VERSION_(MAJOR|MINOR|REVISION) ")
  foreach(_part MAJOR MINOR REVISION)
    string(REGEX MATCH "CV_VERSION_${_part} +([0-9]+)" _m "${_cv_lines}")
    set(_cv_${_part} "${CMAKE_MATCH_1}")
  endforeach()
  set(OpenCV_VERSION "${_cv_MAJOR}.${_cv_MINOR}.${_cv_REVISION}")
endif()

set(OpenCV_LIBS "")
set(_cv_required OpenCV_INCLUDE_DIR)
foreach(_mod IN LISTS OpenCV_FIND_COMPONENTS)
  find_library(OpenCV_${_mod}_LIBRARY NAMES opencv_${_mod})
  mark_as_advanced(OpenCV_${_mod}_LIBRARY)
  if(OpenCV_${_mod}_LIBRARY)
    set(OpenCV_${_mod}_FOUND TRUE)
    if(NOT TARGET opencv_${_mod})
      add_library(opencv_${_mod} UNKNOWN IMPORTED)
      set_target_properties(opencv_${_mod} PROPERTIES
        IMPORTED_LOCATION "${OpenCV_${_mod}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIR}")
    endif()
    list(APPEND OpenCV_LIBS opencv_${_mod})
  elseif(OpenCV_FIND_REQUIRED_${_mod})
    list(APPEND _cv_required OpenCV_${_mod}_LIBRARY)
  endif()
endforeach()
set(OpenCV_INCLUDE_DIRS "${OpenCV_INCLUDE_DIR}")

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCV
  REQUIRED_VARS ${_cv_required}
  VERSION_VAR OpenCV_VERSION
  HANDLE_COMPONENTS)
mark_as_advanced(OpenCV_INCLUDE_DIR)
