find_package(GTest REQUIRED)
include(GoogleTest)

# Test-only independent references (oracles).
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
find_library(ALGLIB_LIBRARY alglib)
find_path(ALGLIB_INCLUDE_DIR ap.h PATH_SUFFIXES libalglib)
find_package(VISP QUIET)
# VISPConfig.cmake sets CMAKE_CXX_STANDARD 17 (and appends -std=c++17 to CMAKE_CXX_FLAGS): back to the
# project's C++20, so tests see the headers exactly as the libraries do; only test_ibvs, which includes ViSP 3.5's
# headers (not valid C++20), stays at 17.
set(CMAKE_CXX_STANDARD 20)
string(REPLACE "-std=c++17" "" CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS}")

# One executable per tests/test_*.cpp; "scenario" tests (long physical runs) get their own label.
file(GLOB SAG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The robot's computer's own tests link sag_robot alone: they build only while it needs nothing of sim/ or app/.
set(SAG_ROBOT_ONLY_TESTS test_robot test_behavior test_behavior_v4 test_gait test_qp test_sag_motion test_target_estimator
    test_target_selection)
foreach(src ${SAG_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name IN_LIST SAG_ROBOT_ONLY_TESTS)
    target_link_libraries(${name} PRIVATE sag_robot GTest::gtest GTest::gtest_main GTest::gmock)
  else()
    target_link_libraries(${name} PRIVATE sag_app GTest::gtest GTest::gtest_main GTest::gmock)
  endif()
  target_compile_definitions(${name} PRIVATE SAG_BINARY="$<TARGET_FILE:sag>" SAG_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} sag)
  if(name MATCHES "^test_scenario")
    gtest_discover_tests(${name} PROPERTIES LABELS scenario DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The paper robot's scenario tests once more on every other robot under robots/ (issue 28): the same tests with
# SAG_TEST_ROBOT set (support/test_robot.h), named <robot>.<test>. test_scenario_rooms (4-5 minutes more) is
# scripts/robot-tests.sh's, for CI's time.
set(SAG_EVERY_ROBOT_TESTS test_scenario_stand test_scenario_locomotion test_scenario_vision test_scenario_grasp
    test_scenario_experiments test_scenario_sag test_scenario_faults test_scenario_mcap)
file(GLOB SAG_ROBOTS RELATIVE ${PROJECT_SOURCE_DIR}/robots CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/robots/*/robot.yaml)
foreach(robot_yaml ${SAG_ROBOTS})
  get_filename_component(robot ${robot_yaml} DIRECTORY)
  if(robot STREQUAL "hyqreal_gen3")  # the default robot: the tests above
    continue()
  endif()
  foreach(name ${SAG_EVERY_ROBOT_TESTS})
    gtest_discover_tests(${name} TEST_PREFIX "${robot}." DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS scenario_robot ENVIRONMENT "SAG_TEST_ROBOT=${robot}")
  endforeach()
endforeach()

if(TARGET test_qp)
  target_include_directories(test_qp PRIVATE ${ALGLIB_INCLUDE_DIR})
  target_link_libraries(test_qp PRIVATE ${ALGLIB_LIBRARY} PkgConfig::IPOPT)
endif()
if(TARGET test_ibvs AND VISP_FOUND)
  set_target_properties(test_ibvs PROPERTIES CXX_STANDARD 17)
  target_include_directories(test_ibvs PRIVATE ${VISP_INCLUDE_DIRS})
  target_link_libraries(test_ibvs PRIVATE ${VISP_LIBRARIES})
  target_compile_definitions(test_ibvs PRIVATE SAG_HAVE_VISP=1)
endif()

# The boundary of the robot's computer (docs/architecture.md): no file under src/robot/ or src/common/ includes
# sim/ or app/, and the sag_robot library refers to no symbol of sag::sim or sag::app.
add_test(NAME RobotLibrary.IncludesNothingOfSimOrApp
         COMMAND sh -c "! grep -rnE '#include [<\"](sim|app)/' '${PROJECT_SOURCE_DIR}/src/robot' '${PROJECT_SOURCE_DIR}/src/common'")
add_test(NAME RobotLibrary.LinksNothingOfSimOrApp
         COMMAND sh -c "nm -C '$<TARGET_FILE:sag_robot>' > /dev/null && ! nm -C '$<TARGET_FILE:sag_robot>' | grep -E ' U sag::(sim|app)::'")
set_tests_properties(RobotLibrary.IncludesNothingOfSimOrApp RobotLibrary.LinksNothingOfSimOrApp PROPERTIES LABELS unit)

# The shipped trees are well-formed XML for a strict parser (Python's expat), as Groot2's Qt reader needs.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  file(GLOB SAG_TREE_FILES ${PROJECT_SOURCE_DIR}/config/trees/*.xml)
  add_test(NAME TreeXml.WellFormedForAStrictParser
           COMMAND ${Python3_EXECUTABLE} -c "import sys, xml.etree.ElementTree as E; [E.parse(f) for f in sys.argv[1:]]"
                   ${SAG_TREE_FILES})
  set_tests_properties(TreeXml.WellFormedForAStrictParser PROPERTIES LABELS unit)
endif()

# The Slurm path of `sag campaign` for real (a private one-node Slurm, a 2-task job array, merged, compared
# with the local run). Exit code 77, shown as skipped with the reason, where Slurm cannot start (not root,
# slurm-wlm/munge missing, a daemon that does not come up).
add_test(NAME SlurmCampaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign.sh $<TARGET_FILE:sag>)
set_tests_properties(SlurmCampaign PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)

# `sag view` on a virtual X server, driven by xdotool (keys, a mouse push), checked from its --state-file and
# screenshots. Exit code 77, shown as skipped with the reason, where Xvfb, xdotool, xwd or convert is missing.
add_test(NAME ViewerXvfb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_xvfb.sh $<TARGET_FILE:sag>)
# RUN_SERIAL: a CPU-rendered window and camera next to other tests would run in deep slow motion.
set_tests_properties(ViewerXvfb PROPERTIES LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 420 RUN_SERIAL TRUE)

# The fuzz targets' corpus replays (FuzzReplay.*; the libFuzzer build: scripts/fuzz.sh).
if(NOT SAG_FUZZ)
  add_subdirectory(fuzz)
endif()
