cmake_minimum_required(VERSION 3.0.2)
project(skiros2_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs actionlib_msgs)

add_message_files(FILES
  Condition.msg
  Param.msg
  Property.msg
  Relation.msg
  ResourceDescription.msg
  SkillProgress.msg
  Statement.msg
  TreeProgress.msg
  WmElement.msg
  WmMonitor.msg
)
add_service_files(FILES
  ResourceGetDescriptions.srv
  SkillCommand.srv
  WmGet.srv
  WmModify.srv
  WmQueryRelations.srv
  WmSetRelation.srv
  WoLoadAndSave.srv
  WoModify.srv
  WoQuery.srv
)
add_action_files(FILES AssignTask.action)

generate_messages(DEPENDENCIES std_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs actionlib_msgs)

if(CATKIN_ENABLE_TESTING)
  # pytest: the generated definitions keep the original md5 sums (skiros2_common's
  # skiros2_add_pytests cannot be used here: skiros2_common depends on this package).
  catkin_run_tests_target("pytest" "${PROJECT_NAME}" "pytest-${PROJECT_NAME}.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-${PROJECT_NAME}.xml"
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
endif()
