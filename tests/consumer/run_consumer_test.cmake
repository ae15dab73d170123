# ctest driver: builds and runs the consumer project against se3ba.
#   -DMODE=install       cmake --install BUILD_DIR into WORK_DIR/prefix, then find_package(se3ba)
#   -DMODE=subdirectory  add_subdirectory(SOURCE_DIR) inside the consumer
# Other inputs: -DBUILD_DIR -DSOURCE_DIR -DWORK_DIR -DCONSUMER_DIR
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

if(MODE STREQUAL "install")
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
  foreach(f include/se3ba/core/lie.h include/se3ba/ceres/manifolds.h include/se3ba/problems/costs.h
            lib/cmake/se3ba/se3baConfig.cmake lib/cmake/se3ba/se3baConfigVersion.cmake bin/ba_solve)
    if(NOT EXISTS ${WORK_DIR}/prefix/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
else()
  run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
      -DSE3BA_SOURCE_DIR=${SOURCE_DIR})
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run(${WORK_DIR}/build/consumer)
