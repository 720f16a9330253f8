include_guard(GLOBAL)

# find_package that fails at configure time naming the Debian 12 package to install, instead of
# a generic "not found" or, later, a linker error. ARGN: find_package's arguments without
# REQUIRED.
macro(asymtre_find name debian)
  find_package(${name} ${ARGN})
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR "asymtre: find_package(${name} ${ARGN}) found nothing (or too old a version): "
      "install the Debian 12 package '${debian}' (./run.sh and ./test.sh install it through scripts/setup.sh)")
  endif()
endmacro()

# asymtre_find for a dependency of an installed target; also written into asymtreConfig.cmake
# so that find_package(asymtre) finds it for the consumer. Use it instead of asymtre_find for
# any package an asymtre_library links.
macro(asymtre_find_dependency name debian)
  asymtre_find(${name} ${debian} ${ARGN})
  set(_asymtre_dep_args ${ARGN})
  list(JOIN _asymtre_dep_args " " _asymtre_dep_args)
  set_property(GLOBAL APPEND PROPERTY ASYMTRE_CONFIG_DEPENDENCIES
    "find_dependency(${name} ${_asymtre_dep_args})")
endmacro()
