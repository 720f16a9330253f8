# COIN-OR CBC (Debian: coinor-libcbc-dev) as the imported target PkgConfig::CBC, for the build
# and, installed beside asymtreConfig.cmake, for a project that links the installed package.
#
# Two things in Debian 12's .pc files break a plain `pkg_check_modules(CBC cbc)` link on a bare
# machine, so the target is cleaned here rather than trusted:
# - `-lpthread -lrt`: glibc 2.36 ships only libpthread.a / librt.a (empty stubs, the functions
#   are in libc.so), so find_library picks the static archives; they are replaced by
#   Threads::Threads.
# - coinutils.pc lists `-lz -lbz2` among its shared-link flags, but coinor-libcoinutils-dev does
#   not depend on zlib1g-dev: on a machine without it the bare `-lz` fails at link time. Every
#   library left unresolved is reported at configure time with the Debian package to install.
include_guard(GLOBAL)

find_package(Threads REQUIRED)
find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "asymtre: pkg-config not found: install the Debian 12 package 'pkg-config' "
    "(./run.sh and ./test.sh install it through scripts/setup.sh)")
endif()
if(NOT TARGET PkgConfig::CBC)
  pkg_check_modules(CBC QUIET IMPORTED_TARGET GLOBAL cbc)
  if(NOT CBC_FOUND)
    message(FATAL_ERROR "asymtre: COIN-OR CBC (pkg-config module 'cbc') not found: install the "
      "Debian 12 package 'coinor-libcbc-dev' (./run.sh and ./test.sh install it through scripts/setup.sh)")
  endif()

  # Debian package of each library the .pc files may name; used only for the error message.
  set(_asymtre_cbc_debian_z zlib1g-dev)
  set(_asymtre_cbc_debian_bz2 libbz2-dev)
  set(_asymtre_cbc_debian_lapack liblapack-dev)
  set(_asymtre_cbc_debian_blas libblas-dev)
  get_target_property(_asymtre_cbc_libs PkgConfig::CBC INTERFACE_LINK_LIBRARIES)
  set(_asymtre_cbc_kept)
  set(_asymtre_cbc_missing)
  foreach(_lib IN LISTS _asymtre_cbc_libs)
    if(_lib MATCHES "(^|/)lib(pthread|rt|dl)\\.a$" OR _lib MATCHES "^(pthread|rt|dl)$")
      continue()  # libc's stubs: Threads::Threads below
    endif()
    if(NOT IS_ABSOLUTE "${_lib}" AND NOT _lib MATCHES "^-" AND NOT TARGET "${_lib}")
      # find_library did not find it: pkg-config's module leaves the bare name, i.e. a `-l`
      # that fails only when the first executable links.
      if(DEFINED _asymtre_cbc_debian_${_lib})
        list(APPEND _asymtre_cbc_missing "lib${_lib}.so (Debian package '${_asymtre_cbc_debian_${_lib}}')")
      else()
        list(APPEND _asymtre_cbc_missing "lib${_lib}.so")
      endif()
      continue()
    endif()
    list(APPEND _asymtre_cbc_kept "${_lib}")
  endforeach()
  if(_asymtre_cbc_missing)
    list(JOIN _asymtre_cbc_missing ", " _asymtre_cbc_missing)
    message(FATAL_ERROR "asymtre: COIN-OR CBC's pkg-config flags need libraries that are not "
      "installed: ${_asymtre_cbc_missing} (./run.sh and ./test.sh install them through scripts/setup.sh)")
  endif()
  list(APPEND _asymtre_cbc_kept Threads::Threads)
  set_target_properties(PkgConfig::CBC PROPERTIES INTERFACE_LINK_LIBRARIES "${_asymtre_cbc_kept}")
  unset(_asymtre_cbc_libs)
  unset(_asymtre_cbc_kept)
  unset(_asymtre_cbc_missing)
endif()
