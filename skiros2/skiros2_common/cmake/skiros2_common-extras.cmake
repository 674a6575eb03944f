# skiros2_add_pytests(<folder>)
# Registers the pytest tests below <folder> with catkin: `catkin_make run_tests` runs them and
# `catkin_test_results` reads their JUnit results (catkin itself has no catkin_add_pytests).
# pytest runs with the repository's pytest.ini (found above the folder) and the build's python.
function(skiros2_add_pytests folder)
  get_filename_component(_skiros2_tests "${folder}" ABSOLUTE)
  set(_skiros2_xml "${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-${PROJECT_NAME}.xml")
  catkin_run_tests_target("pytest" "${PROJECT_NAME}" "pytest-${PROJECT_NAME}.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest ${_skiros2_tests} --junitxml=${_skiros2_xml}"
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
endfunction()
