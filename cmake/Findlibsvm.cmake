# Findlibsvm: libsvm ships no CMake config (Debian's libsvm-dev installs svm.h and libsvm.so only).
# Provides the imported target libsvm::libsvm and libsvm_FOUND.
find_path(libsvm_INCLUDE_DIR NAMES svm.h PATH_SUFFIXES libsvm)
find_library(libsvm_LIBRARY NAMES svm)

if(libsvm_INCLUDE_DIR AND EXISTS "${libsvm_INCLUDE_DIR}/svm.h")
  file(STRINGS "${libsvm_INCLUDE_DIR}/svm.h" _libsvm_version_line REGEX "^#define LIBSVM_VERSION [0-9]+")
  string(REGEX REPLACE "^#define LIBSVM_VERSION ([0-9]+).*" "\\1" _libsvm_v "${_libsvm_version_line}")
  if(_libsvm_v)
    math(EXPR _libsvm_major "${_libsvm_v} / 100")
    math(EXPR _libsvm_minor "${_libsvm_v} % 100")
    set(libsvm_VERSION "${_libsvm_major}.${_libsvm_minor}")
  endif()
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(libsvm
  REQUIRED_VARS libsvm_LIBRARY libsvm_INCLUDE_DIR
  VERSION_VAR libsvm_VERSION)

if(libsvm_FOUND AND NOT TARGET libsvm::libsvm)
  add_library(libsvm::libsvm UNKNOWN IMPORTED)
  set_target_properties(libsvm::libsvm PROPERTIES
    IMPORTED_LOCATION "${libsvm_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${libsvm_INCLUDE_DIR}")
endif()
mark_as_advanced(libsvm_INCLUDE_DIR libsvm_LIBRARY)
