# ctest driver: builds and runs consumer projects against se3ba.
#   -DMODE=install           cmake --install BUILD_DIR into WORK_DIR/prefix, then find_package(se3ba)
#                            (all components) with nlohmann_json unavailable, Release
#   -DMODE=subdirectory      add_subdirectory(SOURCE_DIR) inside the consumer, whose build type
#                            Debug must survive, with nlohmann_json unavailable
#   -DMODE=ceres_only        install, then find_package(se3ba COMPONENTS ceres) with BZip2
#                            unavailable (ceres_only/); COMPONENTS io must then fail on BZip2
#   -DMODE=configure_checks  configure only: a parent without a build type keeps none; se3ba on
#                            its own configures without nlohmann_json when the apps are off (and
#                            defaults to Release); an SE3BA_MARCH_NATIVE=ON build refuses to install
# Other inputs: -DBUILD_DIR -DSOURCE_DIR -DWORK_DIR -DCONSUMER_DIR
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
unset(ENV{CMAKE_BUILD_TYPE})  # CMake >= 3.22 would take it as the default build type

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

# run_fails(<regex> <command...>): the command must fail and print <regex>.
function(run_fails regex)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "command succeeded, expected a failure: ${ARGN}\n${out}\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${regex}")
    message(FATAL_ERROR "command failed without '${regex}': ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "failed as expected (${regex}): ${ARGN}")
endfunction()

set(_no_json -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=TRUE)

macro(install_se3ba)
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
  set(_pkg lib/cmake/se3ba)
  foreach(f include/se3ba/core/lie.h include/se3ba/io/bal_io.h include/se3ba/ceres/manifolds.h
            include/se3ba/problems/costs.h ${_pkg}/se3baConfig.cmake
            ${_pkg}/se3baConfigVersion.cmake ${_pkg}/se3ba_core-targets.cmake
            ${_pkg}/se3ba_io-targets.cmake ${_pkg}/se3ba_ceres-targets.cmake
            ${_pkg}/se3ba_problems-targets.cmake bin/ba_solve)
    if(NOT EXISTS ${WORK_DIR}/prefix/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
  # Only the apps use gflags and nlohmann_json; only se3ba::io uses libbz2.
  file(GLOB _cmake_files ${WORK_DIR}/prefix/${_pkg}/*.cmake)
  foreach(f ${_cmake_files})
    file(READ ${f} _text)
    if(_text MATCHES "nlohmann|gflags")
      message(FATAL_ERROR "${f} refers to an apps-only dependency (nlohmann_json or gflags)")
    endif()
    if(f MATCHES "se3ba_(core|ceres)-targets" AND _text MATCHES "BZip2")
      message(FATAL_ERROR "${f} refers to BZip2")
    endif()
  endforeach()
endmacro()

if(MODE STREQUAL "install")
  install_se3ba()
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix ${_no_json})
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
  run(${WORK_DIR}/build/consumer)
elseif(MODE STREQUAL "subdirectory")
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Debug
      -DSE3BA_CONSUMER_EXPECT_BUILD_TYPE=Debug -DSE3BA_SOURCE_DIR=${SOURCE_DIR} ${_no_json})
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
  run(${WORK_DIR}/build/consumer)
elseif(MODE STREQUAL "ceres_only")
  install_se3ba()
  set(_ceres_consumer ${CONSUMER_DIR}/ceres_only)
  run(${CMAKE_COMMAND} -S ${_ceres_consumer} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_DISABLE_FIND_PACKAGE_BZip2=TRUE ${_no_json})
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
  run(${WORK_DIR}/build/ceres_consumer)
  # The same without BZip2 but asking for se3ba::io: the io component's dependency is real.
  run_fails("BZip2" ${CMAKE_COMMAND} -S ${_ceres_consumer} -B ${WORK_DIR}/build-io
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_DISABLE_FIND_PACKAGE_BZip2=TRUE
      -DSE3BA_CONSUMER_COMPONENTS=io)
elseif(MODE STREQUAL "configure_checks")
  # A parent with no build type: se3ba must not set one for it.
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/parent -DSE3BA_SOURCE_DIR=${SOURCE_DIR}
      -DSE3BA_CONSUMER_EXPECT_BUILD_TYPE= -DSE3BA_CONSUMER_CONFIGURE_ONLY=ON ${_no_json})
  # se3ba as the top project with the tests on and the apps off needs no nlohmann_json, and
  # defaults to Release.
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/top -DSE3BA_BUILD_APPS=OFF
      -DSE3BA_BUILD_BENCH=OFF ${_no_json})
  file(STRINGS ${WORK_DIR}/top/CMakeCache.txt _type REGEX "^CMAKE_BUILD_TYPE:")
  if(NOT _type MATCHES "=Release$")
    message(FATAL_ERROR "se3ba as the top project: ${_type}, expected Release")
  endif()
  # SE3BA_MARCH_NATIVE=ON: `cmake --install` refuses before copying anything.
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/top -DSE3BA_MARCH_NATIVE=ON
      -DSE3BA_BUILD_TESTS=OFF)
  run_fails("SE3BA_MARCH_NATIVE=ON"
      ${CMAKE_COMMAND} --install ${WORK_DIR}/top --prefix ${WORK_DIR}/prefix)
  file(GLOB_RECURSE _installed ${WORK_DIR}/prefix/*)
  if(_installed)
    message(FATAL_ERROR "the refused install copied files: ${_installed}")
  endif()
else()
  message(FATAL_ERROR "unknown MODE '${MODE}'")
endif()
