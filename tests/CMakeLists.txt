find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB DEMIX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(demix_tests ${DEMIX_TEST_SOURCES})
target_link_libraries(demix_tests PRIVATE demix_core GTest::gtest GTest::gtest_main)
target_compile_definitions(demix_tests PRIVATE DEMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               DEMIX_BINARY="$<TARGET_FILE:demix>")
add_dependencies(demix_tests demix)
gtest_discover_tests(demix_tests DISCOVERY_TIMEOUT 60)

# End-to-end: run demix on small scenarios and read every file it writes back
# with VTK's own readers (Debian's python3-vtk9), which is what ParaView uses.
add_test(NAME vtk_readback
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk_readback.py $<TARGET_FILE:demix>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback_out)

# demix analyze, plot and compare from the command line.
add_test(NAME measure_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/measure_cli_test.py $<TARGET_FILE:demix>
                 ${CMAKE_CURRENT_BINARY_DIR}/measure_cli_out)

# Validation runs: minutes each, label `validation` (make validate).
foreach(study 003 004 000 001 002)  # the longest first, so that they run beside the others
  add_test(NAME validation_study${study}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/study${study}_check.py $<TARGET_FILE:demix>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/validation_study${study})
  set_tests_properties(validation_study${study} PROPERTIES LABELS validation TIMEOUT 1200)
endforeach()

# Shape validations: heaps of clumps against spheres (under a minute).
add_test(NAME validation_repose
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/repose_check.py $<TARGET_FILE:demix>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/validation_repose)
set_tests_properties(validation_repose PROPERTIES LABELS validation TIMEOUT 600)
# The same with superquadric heaps (n = 4.55 and 10.05) beside them: label `long` (make validate-long).
add_test(NAME long_repose_superquadrics
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/repose_check.py $<TARGET_FILE:demix>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/long_repose_superquadrics --superquadrics)
set_tests_properties(long_repose_superquadrics PROPERTIES LABELS long TIMEOUT 3600)

# Study 002's shape segregation, on the stored runs of `make study002-shape` (seconds).
add_test(NAME validation_study002_shape
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/study002_shape_check.py $<TARGET_FILE:demix>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/validation_study002_shape)
set_tests_properties(validation_study002_shape PROPERTIES LABELS validation TIMEOUT 60)

# Continuum models fitted to the stored DEM results of studies 001 and 002 (seconds of CPU each).
foreach(study 001 002)
  add_test(NAME validation_study${study}_continuum
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/study${study}_continuum_check.py $<TARGET_FILE:demix>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/validation_study${study}_continuum)
  set_tests_properties(validation_study${study}_continuum PROPERTIES LABELS validation TIMEOUT 300)
endforeach()

# Checkpoints and restarts, end to end (kills, corrupt checkpoints, full disk).
add_test(NAME restart
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.py $<TARGET_FILE:demix>
                 ${CMAKE_CURRENT_BINARY_DIR}/restart_out)
# COST: the longest test starts first, so that the others run beside it.
set_tests_properties(restart PROPERTIES TIMEOUT 600 COST 1000)

# Rigid bodies (clumps, superquadrics) end to end: fill, frames for ParaView, analyze, threads, resume.
add_test(NAME bodies_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bodies_cli_test.py $<TARGET_FILE:demix>
                 ${CMAKE_CURRENT_BINARY_DIR}/bodies_cli_out)
set_tests_properties(bodies_cli PROPERTIES TIMEOUT 600)
# demix design and demix campaign from the command line: runs, stops and
# resumes, failures, analysis (tests/campaign_cli_test.py).
add_test(NAME campaign_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/campaign_cli_test.py $<TARGET_FILE:demix>
                 ${CMAKE_CURRENT_BINARY_DIR}/campaign_cli_out)
set_tests_properties(campaign_cli PROPERTIES TIMEOUT 600)

# Study 003's screening campaign, on its stored result (the campaign takes hours).
add_test(NAME validation_study003_campaign
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/study003_campaign_check.py $<TARGET_FILE:demix>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/validation_study003_campaign)
set_tests_properties(validation_study003_campaign PROPERTIES LABELS validation TIMEOUT 120)

# No merge-conflict markers left in the sources, docs and examples.
add_test(NAME conflict_markers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/conflict_markers_test.py ${PROJECT_SOURCE_DIR})
