# ctest driver: configures tests/setup with a dependency made missing and checks that the
# configure step fails naming the Debian package (or library) to install; then with the
# machine's real CBC, that the link interface holds shared libraries only.
# Called with -DSOURCE_DIR= -DWORK_DIR= -DCMAKE_DIR= -DGENERATOR= -DCXX_COMPILER=.
foreach(var SOURCE_DIR WORK_DIR CMAKE_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_setup_test.cmake: ${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/empty-pc ${WORK_DIR}/fake-pc)
# A cbc.pc whose flags name a library nothing installs (as coinutils.pc names -lz).
file(WRITE ${WORK_DIR}/fake-pc/cbc.pc
  "Name: CBC\nDescription: fake\nVersion: 2.10.8\nLibs: -lpthread -lrt -lasymtre_no_such_lib\nCflags:\n")

# configure(name expect_success pkg_config_libdir case) -> ${name}_out
function(configure name expect case libdir)
  set(env ${CMAKE_COMMAND} -E env)
  if(libdir)
    list(APPEND env PKG_CONFIG_LIBDIR=${libdir} PKG_CONFIG_PATH=)
  endif()
  execute_process(COMMAND ${env} ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/${name}
      -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DASYMTRE_CMAKE_DIR=${CMAKE_DIR}
      -DCASE=${case}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(expect STREQUAL "fail" AND rc EQUAL 0)
    message(FATAL_ERROR "setup test ${name}: configure succeeded, expected a failure:\n${out}")
  elseif(expect STREQUAL "pass" AND NOT rc EQUAL 0)
    message(FATAL_ERROR "setup test ${name}: configure failed (${rc}):\n${out}")
  endif()
  string(REGEX REPLACE "[ \t\r\n]+" " " out "${out}")  # CMake wraps long messages
  set(${name}_out "${out}" PARENT_SCOPE)
endfunction()

function(expect_in name text)
  string(FIND "${${name}_out}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "setup test ${name}: output lacks '${text}':\n${${name}_out}")
  endif()
endfunction()

configure(package fail package "")
expect_in(package "install the Debian 12 package 'asymtre-no-such-deb'")

configure(no_cbc fail cbc ${WORK_DIR}/empty-pc)
expect_in(no_cbc "install the Debian 12 package 'coinor-libcbc-dev'")

configure(missing_lib fail cbc ${WORK_DIR}/fake-pc)
expect_in(missing_lib "need libraries that are not installed: libasymtre_no_such_lib.so")

configure(real_cbc pass cbc "")
expect_in(real_cbc "cbc link libraries: ")
string(REGEX MATCH "cbc link libraries: [^ ]*" libs "${real_cbc_out}")
if(libs MATCHES "\\.a(;|$)" OR NOT libs MATCHES "libCbc\\.so" OR NOT libs MATCHES "Threads::Threads")
  message(FATAL_ERROR "setup test real_cbc: expected shared libraries and Threads::Threads only, got ${libs}")
endif()
message(STATUS "setup test: all 4 cases as expected (${libs})")
