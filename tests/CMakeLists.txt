find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module: every .cpp in tests/<module>/ is part of test_<module>.
# DEBIAS_DATA points the tests at ../shared/data (read only); tests write to a temporary folder.
set(DEBIAS_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data (read only)")
function(debias_test module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock debias_warnings)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    DEBIAS_DATA_DIR="${DEBIAS_SHARED_DATA}" DEBIAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

debias_test(base debias::base)
debias_test(geometry debias::geometry)
debias_test(io debias::io)
debias_test(cloud debias::cloud debias::features TBB::tbb)
debias_test(features debias::features)
debias_test(odometry debias::odometry debias::sim TBB::tbb Ceres::ceres)
debias_test(gp debias::gp TBB::tbb)
debias_test(correction debias::correction debias::eval debias::io)
debias_test(eval debias::eval debias::correction debias::io)
debias_test(sim debias::sim debias::eval)
debias_test(map debias::map debias::sim ${DEBIAS_OCTOMAP} TBB::tbb)
debias_test(pipeline debias::pipeline debias::gp)
# Bounded random-mutation fuzzing of every parser (scan, poses, calib, times, PCD/PLY, job YAML).
debias_test(fuzz debias::io debias::pipeline)
# Model selection is a private piece of the pipeline, the Ceres terms one of the odometry (Ceres
# stays out of the public headers); their tests reach into src/.
if(TARGET test_pipeline)
  target_include_directories(test_pipeline PRIVATE ${CMAKE_SOURCE_DIR}/src/pipeline)
endif()
if(TARGET test_odometry)
  target_include_directories(test_odometry PRIVATE ${CMAKE_SOURCE_DIR}/src/odometry)
endif()

# Tests that drive the `debias` command end to end: each script in tests/<folder> becomes
# <label>.<name>, run as `bash script DEBIAS SOURCE_DIR DATA_DIR`. integration: end to end;
# faults: the fault cases of issue #18 (results/reliability.md). A script exits 77 to be skipped
# (integration.slurm without the Slurm binaries).
function(add_script_tests folder label timeout)
  file(GLOB scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.sh)
  foreach(script ${scripts})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME ${label}.${name}
      COMMAND bash ${script} $<TARGET_FILE:debias> ${CMAKE_SOURCE_DIR} ${DEBIAS_SHARED_DATA})
    set_tests_properties(${label}.${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout} SKIP_RETURN_CODE 77)
  endforeach()
endfunction()
add_script_tests(integration integration 900)
add_script_tests(faults faults 600)
# Debian's interpreter: it has numpy, h5py, jsonschema and sklearn (a pyenv python on PATH may not).
find_program(DEBIAS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEBIAS_PYTHON)
  find_program(DEBIAS_PYTHON python3 REQUIRED)
endif()
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
foreach(script ${python_tests})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME python.${name} COMMAND ${DEBIAS_PYTHON} ${script} ${CMAKE_SOURCE_DIR} $<TARGET_FILE:debias>)
  set_tests_properties(python.${name} PROPERTIES LABELS python)
endforeach()
# Modules include only downwards, and link what architecture.md says they depend on.
add_test(NAME style.include_direction
  COMMAND ${DEBIAS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/style/include_direction.py ${CMAKE_SOURCE_DIR})
set_tests_properties(style.include_direction PROPERTIES LABELS style)
# No function over 80 lines (issue #21).
add_test(NAME style.function_length
  COMMAND ${DEBIAS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/style/function_length.py ${CMAKE_SOURCE_DIR})
set_tests_properties(style.function_length PROPERTIES LABELS style)
# The committed .clang-format holds for every C++ source.
find_program(DEBIAS_CLANG_FORMAT clang-format)
if(DEBIAS_CLANG_FORMAT)
  add_test(NAME style.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/style/clang_format.sh ${CMAKE_SOURCE_DIR})
  set_tests_properties(style.clang_format PROPERTIES LABELS style)
endif()
